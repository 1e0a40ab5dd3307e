#pragma once
// When to use threads: OpenMP regions cost microseconds to start (much more
// when the cores are shared), so loops over fewer particles than this run
// serially. Results never depend on it: every parallel loop writes disjoint
// slots. Tests lower it to exercise the threaded paths on small systems.
#include <cstddef>

namespace dragdem {

inline std::size_t& parallel_min_particles() {
  static std::size_t n = 2048;
  return n;
}

inline bool use_threads(std::size_t n) { return n >= parallel_min_particles(); }

}  // namespace dragdem

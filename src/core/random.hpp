#pragma once
// Counter-based random numbers: each value is a pure function of (seed,
// purpose, index), so a bed comes out the same whatever the thread count or
// the order in which grains are made (HOOMD's RandomNumbers idea, with the
// SplitMix64 finaliser as the mixing function).
#include <cstdint>

namespace dragdem {

enum class Stream : std::uint64_t { Diameter = 1, PourJitterX = 2, PourJitterY = 3, PourVelocity = 4 };

inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// A uniform double in [0, 1) for (seed, stream, index).
inline double uniform01(std::uint64_t seed, Stream s, std::uint64_t index) {
  const std::uint64_t h = mix64(mix64(mix64(seed) ^ static_cast<std::uint64_t>(s)) ^ index);
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

}  // namespace dragdem

#pragma once
// The tiny scene the scene tests share: 300 grains in a 20 d box around a
// 4 d intruder 4 d deep, dragged at v = 2, quiet. Its beds go to the cache
// every test of a ctest run shares (emptied at the run's start), so each bed
// is poured once per run, not once per test process; a test of the pour
// itself calls run::prepare_bed, which never reads a cache.
#include <string>

#include "config/config.hpp"

namespace dragdem::testing {

inline config::Config tiny_bed(const std::string& name) {
  config::Config c;
  c.run.name = name;
  c.bed.width = 20;
  c.bed.grains = 300;
  c.bed.cache = DRAGDEM_TEST_BEDS;
  c.intruder.length_x = 4;
  c.intruder.length_y = 4;
  c.intruder.depth = 4;
  c.intruder.velocity = 2.0;
  c.output.progress_every = 0;
  return c;
}

}  // namespace dragdem::testing

#pragma once
// The tiny scene the scene tests share: 300 grains in a 20 d box around a
// 4 d intruder 4 d deep, dragged at v = 2, quiet, its beds cached under root.
#include <filesystem>
#include <string>

#include "config/config.hpp"

namespace dragdem::testing {

inline config::Config tiny_bed(const std::string& name, const std::filesystem::path& root) {
  config::Config c;
  c.run.name = name;
  c.bed.width = 20;
  c.bed.grains = 300;
  c.bed.cache = (root / "beds").string();
  c.intruder.length_x = 4;
  c.intruder.length_y = 4;
  c.intruder.depth = 4;
  c.intruder.velocity = 2.0;
  c.output.progress_every = 0;
  return c;
}

}  // namespace dragdem::testing

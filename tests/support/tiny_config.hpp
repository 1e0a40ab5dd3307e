#pragma once
// The tiny configuration several command-line tests run: 60 grains in a 12 d
// box, settled for 2 time units (not to rest: allowed), and a 0.2 d drag of a
// disk of diameter 2, well under a second. (tests/python/conftest.py has
// Python's copy.) `extra_output` goes under [output], the last section.
#include <string>

namespace dragdem::testing {

inline std::string tiny_config(const std::string& name, const std::string& extra_output = "") {
  return "[run]\nname = \"" + name + R"("
threads = 1
[bed]
width = 12
grains = 60
settle_max_time = 2
allow_unsettled = true
cache = ""
[intruder]
shape = "S3"
length_x = 2
length_y = 2
depth = 2
travel = 0.2
[output]
progress_every = 0
)" + extra_output;
}

}  // namespace dragdem::testing

// libFuzzer target: the configuration parser, dragdem::config::parse_config.
// What it checks: fuzz/oracles.hpp (check_config).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "oracles.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bug = dragdem::fuzz::check_config(std::string(reinterpret_cast<const char*>(data), size));
  if (!bug.empty()) {
    std::fprintf(stderr, "\n==dragdem-fuzz== BUG: %s\n", bug.c_str());
    std::abort();
  }
  return 0;
}

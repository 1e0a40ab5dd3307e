// libFuzzer target: the command line's number and duration parsing,
// dragdem::config::parse_number_option, parse_integer_option and
// parse_duration_option (--time, --window, --margin, ...). What it checks:
// fuzz/oracles.hpp (check_cli_numbers).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "oracles.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bug = dragdem::fuzz::check_cli_numbers(std::string(reinterpret_cast<const char*>(data), size));
  if (!bug.empty()) {
    std::fprintf(stderr, "\n==dragdem-fuzz== BUG: %s\n", bug.c_str());
    std::abort();
  }
  return 0;
}

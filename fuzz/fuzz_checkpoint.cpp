// libFuzzer target: the checkpoint decoder, dragdem::io::decode_checkpoint.
// Each input is decoded as it is (signature, version, size and checksum
// tests) and resealed with a valid header and CRC-32 (so that mutations reach
// the payload's parser). What it checks: fuzz/oracles.hpp (check_checkpoint).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "oracles.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bug = dragdem::fuzz::check_checkpoint(std::string(reinterpret_cast<const char*>(data), size));
  if (!bug.empty()) {
    std::fprintf(stderr, "\n==dragdem-fuzz== BUG: %s\n", bug.c_str());
    std::abort();
  }
  return 0;
}

// libFuzzer target: the LAMMPS data file reader, dragdem::io::read_lammps_data.
// The reader takes a path, so each input is written to an in-memory file
// (memfd) and read through /proc/self/fd/N: no disk traffic. What it
// checks: fuzz/oracles.hpp (check_lammps_data).
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "oracles.hpp"

namespace {

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "\n==dragdem-fuzz== BUG: %s\n", what.c_str());
  std::abort();
}

int memory_file() {
  static const int fd = [] {
    const int f = memfd_create("dragdem-fuzz-lammps-data", 0);
    if (f < 0) fail("memfd_create failed");
    return f;
  }();
  return fd;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const int fd = memory_file();
  if (ftruncate(fd, 0) != 0) fail("ftruncate failed");
  for (std::size_t done = 0; done < size;) {
    const ssize_t n = pwrite(fd, data + done, size - done, static_cast<off_t>(done));
    if (n <= 0) fail("pwrite failed");
    done += static_cast<std::size_t>(n);
  }
  static const std::filesystem::path path = "/proc/self/fd/" + std::to_string(fd);
  if (const std::string bug = dragdem::fuzz::check_lammps_data(path); !bug.empty()) fail(bug);
  return 0;
}

#pragma once
// The io tests' fixture: a fresh directory per test (tests/support), and
// their reference files.
#include <filesystem>
#include <string>

#include "../support/temp_dir.hpp"
#include "../support/text.hpp"

namespace dragdem::io::iotest {

using dragdem::testing::slurp;
using dragdem::testing::spit;

class TempDirTest : public dragdem::testing::TempDirTest {
 protected:
  TempDirTest() : dragdem::testing::TempDirTest("io") {}
};

inline std::filesystem::path fixture(const std::string& name) {
  return std::filesystem::path(DRAGDEM_FIXTURES) / "io" / name;
}

}  // namespace dragdem::io::iotest

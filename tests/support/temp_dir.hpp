#pragma once
// A fresh directory for each test (or test suite), the one way every test
// makes and cleans one: removed after a test that passed; kept, and named on
// stderr, after one that failed, to look at. DRAGDEM_TEST_KEEP=1 keeps them
// all.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace dragdem::testing {

// <temp>/dragdem-<what>-XXXXXX, created; a failure (and an exception) if it
// cannot be.
inline std::filesystem::path make_temp_dir(const std::string& what) {
  std::string pattern = (std::filesystem::temp_directory_path() / ("dragdem-" + what + "-XXXXXX")).string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    ADD_FAILURE() << "cannot create a temporary directory " << pattern;
    throw std::runtime_error("mkdtemp " + pattern);
  }
  return pattern;
}

inline bool keep_all_temp_dirs() {
  const char* k = std::getenv("DRAGDEM_TEST_KEEP");
  return k != nullptr && *k == '1';
}

// Removes `dir`, giving back write permission below it first (some tests take
// it away), unless `failed` or DRAGDEM_TEST_KEEP=1: then says where it is.
inline void finish_temp_dir(const std::filesystem::path& dir, bool failed) {
  if (dir.empty()) return;
  if (failed || keep_all_temp_dirs()) {
    std::fprintf(stderr, "kept %s for inspection\n", dir.c_str());
    return;
  }
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::permissions(dir, fs::perms::owner_all, fs::perm_options::add, ec);
  for (const auto& e : fs::recursive_directory_iterator(dir, ec))
    if (e.is_directory(ec)) fs::permissions(e.path(), fs::perms::owner_all, fs::perm_options::add, ec);
  fs::remove_all(dir, ec);
}

// For TearDownTestSuite: whether any test of the running suite failed.
inline bool suite_failed() {
  const auto* suite = ::testing::UnitTest::GetInstance()->current_test_suite();
  return suite != nullptr && suite->failed_test_count() > 0;
}

// A fixture whose tests each get `dir`.
class TempDirTest : public ::testing::Test {
 protected:
  explicit TempDirTest(std::string what = "test") : what_(std::move(what)) {}
  void SetUp() override { dir = make_temp_dir(what_); }
  void TearDown() override { finish_temp_dir(dir, HasFailure()); }
  std::filesystem::path dir;

 private:
  std::string what_;
};

}  // namespace dragdem::testing

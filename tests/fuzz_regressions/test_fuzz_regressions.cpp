// Every input the fuzzers kept (fuzz/crashes/<target>/: inputs that once
// crashed, hung, ran out of memory or let another exception than
// dragdem::Error escape) goes through all three fuzzed entry points --
// parse_config, decode_checkpoint (as it is and resealed with a valid
// header and CRC) and read_lammps_data -- and must be handled as the
// fuzzers require (fuzz/oracles.hpp): parsed, or rejected with
// dragdem::Error, and a parsed result must be consistent.
// Run under the asan preset, this also catches the memory errors and
// undefined behaviour the fuzzers found.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "oracles.hpp"
#include "../support/text.hpp"

namespace {

namespace fs = std::filesystem;

std::vector<fs::path> kept_inputs() {
  std::vector<fs::path> out;
  for (const char* target : {"config", "checkpoint", "lammps_data", "cli_numbers"}) {
    const fs::path dir = fs::path(DRAGDEM_FUZZ_CRASHES) / target;
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().filename().string().front() != '.') out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

using dragdem::testing::slurp;

class FuzzRegression : public ::testing::TestWithParam<fs::path> {};

TEST_P(FuzzRegression, ConfigParser) {
  EXPECT_EQ(dragdem::fuzz::check_config(slurp(GetParam())), "") << GetParam();
}

TEST_P(FuzzRegression, CheckpointDecoder) {
  EXPECT_EQ(dragdem::fuzz::check_checkpoint(slurp(GetParam())), "") << GetParam();
}

TEST_P(FuzzRegression, LammpsDataReader) {
  EXPECT_EQ(dragdem::fuzz::check_lammps_data(GetParam()), "") << GetParam();
}

TEST_P(FuzzRegression, CliNumbers) {
  EXPECT_EQ(dragdem::fuzz::check_cli_numbers(slurp(GetParam())), "") << GetParam();
}

std::string test_name(const ::testing::TestParamInfo<fs::path>& info) {
  std::string name = info.param.parent_path().filename().string() + "_" + info.param.filename().string();
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(Kept, FuzzRegression, ::testing::ValuesIn(kept_inputs()), test_name);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(FuzzRegression);

TEST(FuzzRegressions, InputsAreThere) {
  EXPECT_FALSE(kept_inputs().empty()) << "no inputs under " << DRAGDEM_FUZZ_CRASHES;
}

}  // namespace

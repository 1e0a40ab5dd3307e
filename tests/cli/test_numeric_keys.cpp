// Issue 13's property over the whole configuration: every numeric key at 0,
// -1, NaN, inf, 1e-30 and 1e30, alone and in pairs, ends in one of three
// ways, through the real `dragdem run`:
//   exit 0  a run that did real work (summary.json: status ok, steps and
//           samples > 0);
//   exit 1  "dragdem: error: ..." naming one of the keys that were set;
//   exit 2  "dragdem: simulation stopped: ..." from a guard, with its advice.
// Never a crash, another exit code, a hang (60 s, ample under ASan) or an
// "ok" with nothing done. Each case pours its own bed of 60 grains (well
// under a second in a release build).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "nlohmann/json.hpp"

#include "../support/command.hpp"
#include "../support/temp_dir.hpp"
#include "../support/tiny_config.hpp"
#include "../support/text.hpp"

namespace fs = std::filesystem;

namespace {

// Every numeric key of the configuration (TheKeyListIsEveryNumericKey keeps
// it complete), and the optional ones `dragdem config` prints only when set.
const std::vector<std::string> kNumericKeys = {
    "run.seed", "run.threads", "material.kn", "material.kt", "material.gamma_n", "material.gamma_t", "material.mu",
    "material.density", "bed.width", "bed.grains", "bed.diameter_min", "bed.diameter_max", "bed.wall_diameter",
    "bed.packing_fraction", "bed.pour_spacing", "bed.settle_ke", "bed.settle_check", "bed.settle_window", "bed.settle_max_time",
    "bed.settle_damping", "bed.settle_damping_from", "bed.settle_damping_until", "bed.insert_damping",
    "bed.insert_damping_from", "bed.insert_damping_until",
    "intruder.surface_diameter", "intruder.corner_radius", "intruder.length_x", "intruder.length_y", "intruder.depth", "intruder.velocity",
    "intruder.travel", "intruder.target_error", "intruder.min_travel", "intruder.check_travel", "time.dt",
    "time.contact_steps", "time.impact_margin", "time.skin", "time.gravity", "time.max_overlap",
    "output.sample_interval", "output.dump_every", "output.vtk_every", "output.contacts_every",
    "output.checkpoint_every", "output.checkpoint_steps",
    "output.theta_bins", "output.stats_bin", "output.progress_every", "fields.every", "fields.x_min", "fields.x_max",
    "fields.y_min", "fields.y_max", "fields.spacing", "fields.width", "fields.blocks"};
const std::vector<std::string> kOptionalKeys = {"intruder.x", "intruder.y"};
const std::vector<std::string> kExtremes = {"0", "-1", "nan", "inf", "1e-30", "1e30"};

const std::string kBase = dragdem::testing::tiny_config("keys");

using dragdem::testing::quote;
using dragdem::testing::slurp;

struct Outcome {
  int code = -1;  // exit code, or 128 + signal
  std::string output;
  nlohmann::json summary;  // null when there is none
};

class NumericKeys : public ::testing::Test {
 protected:
  void SetUp() override {
    work_ = dragdem::testing::make_temp_dir("keys");
    std::ofstream(work_ / "base.toml") << kBase;
  }
  void TearDown() override { dragdem::testing::finish_temp_dir(work_, HasFailure()); }

  Outcome run(const std::vector<std::pair<std::string, std::string>>& sets, const std::string& command = "run") {
    const fs::path out = work_ / "out";
    std::error_code ec;
    fs::remove_all(out, ec);
    std::string cmd = "cd " + quote(work_.string()) + " && exec timeout -k 5 60 " + quote(DRAGDEM_CLI) + " " +
                      command + " base.toml";
    for (const auto& [k, v] : sets) cmd += " --set " + quote(k + "=" + v);
    if (command == "run") cmd += " -o out -q";
    cmd += " >" + quote((work_ / "output.txt").string()) + " 2>&1 </dev/null";
    const int status = std::system(cmd.c_str());
    Outcome o;
    o.code = dragdem::testing::decode_status(status).code;
    o.output = slurp(work_ / "output.txt");
    if (fs::exists(out / "summary.json")) o.summary = nlohmann::json::parse(slurp(out / "summary.json"));
    return o;
  }

  // `strict`: an exit 1 must name a key that was set; otherwise any key will
  // do (two keys together may break a rule of a third: the depth that no
  // longer fits when the grains are smaller).
  static ::testing::AssertionResult acceptable(const Outcome& o,
                                               const std::vector<std::pair<std::string, std::string>>& sets,
                                               bool strict = true) {
    auto fail = [&](const std::string& why) {
      std::string what;
      for (const auto& [k, v] : sets) what += " --set " + k + "=" + v;
      return ::testing::AssertionFailure() << what << ": " << why << " (exit " << o.code << "), output:\n" << o.output;
    };
    if (o.code == 0) {
      if (o.summary.is_null()) return fail("exit 0 without summary.json");
      if (o.summary.value("status", "") != "ok" || o.summary.value("steps", 0L) <= 0 ||
          o.summary.value("samples", 0L) <= 0)
        return fail("exit 0 with nothing done: " + o.summary.dump());
      return ::testing::AssertionSuccess();
    }
    if (o.code == 1) {
      if (o.output.find("dragdem: error: ") == std::string::npos) return fail("exit 1 without 'dragdem: error:'");
      for (const auto& [k, v] : sets)
        if (o.output.find(k) != std::string::npos) return ::testing::AssertionSuccess();
      static const std::regex any_key(R"(\b(run|material|bed|intruder|time|output)\.[a-z_]+\b)");
      if (!strict && std::regex_search(o.output, any_key)) return ::testing::AssertionSuccess();
      return fail(strict ? "the message names none of the keys set" : "the message names no configuration key");
    }
    if (o.code == 2) {
      if (o.output.find("dragdem: simulation stopped: ") == std::string::npos)
        return fail("exit 2 without 'simulation stopped'");
      if (o.output.find("internal error") != std::string::npos) return fail("an internal error, not a guard");
      return ::testing::AssertionSuccess();
    }
    return fail(o.code == 124 || o.code == 137 ? "a hang (killed after 60 s)" : "a crash or an unexpected exit code");
  }

  fs::path work_;
};

TEST_F(NumericKeys, TheKeyListIsEveryNumericKey) {
  const Outcome o = run({}, "config");
  ASSERT_EQ(o.code, 0) << o.output;
  std::set<std::string> found;
  std::string section;
  std::istringstream lines(o.output);
  const std::regex header(R"(^\[(\w+)\]$)"), number(R"(^(\w+) = -?[0-9][0-9.e+-]*$)");
  std::smatch m;
  for (std::string line; std::getline(lines, line);) {
    if (std::regex_match(line, m, header)) section = m[1];
    else if (std::regex_match(line, m, number)) found.insert(section + "." + m[1].str());
  }
  EXPECT_EQ(found, std::set<std::string>(kNumericKeys.begin(), kNumericKeys.end()));
}

TEST_F(NumericKeys, TheBaseConfigurationRunsAsTheControl) {
  const Outcome o = run({});
  ASSERT_EQ(o.code, 0) << o.output;
  EXPECT_TRUE(acceptable(o, {}));
}

class EachKey : public NumericKeys, public ::testing::WithParamInterface<std::string> {};

TEST_P(EachKey, AloneAtEveryExtreme) {
  for (const auto& v : kExtremes) EXPECT_TRUE(acceptable(run({{GetParam(), v}}), {{GetParam(), v}}));
}

std::vector<std::string> all_keys() {
  auto keys = kNumericKeys;
  keys.insert(keys.end(), kOptionalKeys.begin(), kOptionalKeys.end());
  return keys;
}

std::string test_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string n = info.param;
  for (char& c : n)
    if (c == '.') c = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Config, EachKey, ::testing::ValuesIn(all_keys()), test_name);

// Pairs: 8 shards of 12, drawn from a fixed seed among every key and the
// extremes plus two ordinary values (a pair of extremes alone would mostly be
// refused by its first key).
class KeyPairs : public NumericKeys, public ::testing::WithParamInterface<int> {};

TEST_P(KeyPairs, TwoKeysAtOnce) {
  const auto keys = all_keys();
  auto values = kExtremes;
  values.insert(values.end(), {"0.5", "3"});
  std::mt19937 rng(1000 + GetParam());
  for (int n = 0; n < 12; ++n) {
    const auto a = rng() % keys.size(), b = (a + 1 + rng() % (keys.size() - 1)) % keys.size();
    const std::vector<std::pair<std::string, std::string>> sets = {{keys[a], values[rng() % values.size()]},
                                                                   {keys[b], values[rng() % values.size()]}};
    EXPECT_TRUE(acceptable(run(sets), sets, false));
  }
}

INSTANTIATE_TEST_SUITE_P(Config, KeyPairs, ::testing::Range(0, 8));

}  // namespace

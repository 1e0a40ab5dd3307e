// The command line on bad input: every mistake a user can make in a
// configuration, an override, a bed checkpoint or a LAMMPS data file must
// end with a message that names the key or file and says what was expected,
// the exit code for bad input (1; 2 is reserved for a simulation that
// failed), no crash, and nothing run: no run directory, no bed file.
//
// Each test runs the real `dragdem` binary in a fresh temporary working
// directory, so nothing lands in the repository.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "nlohmann/json.hpp"

#include "../support/command.hpp"
#include "../support/temp_dir.hpp"
#include "../support/text.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

const fs::path kFixtures = DRAGDEM_FIXTURES;
const fs::path kExamples = DRAGDEM_EXAMPLES;

using Result = dragdem::testing::CommandResult;
using dragdem::testing::quote;
using dragdem::testing::slurp;

void spit(const fs::path& p, const std::string& bytes) {
  ASSERT_TRUE(dragdem::testing::spit(p, bytes)) << "cannot write " << p;
}

// Any failing exit code but the simulation's (2), without a crash: for
// errors that the argument parser reports with its own codes.
constexpr int kAnyBadInputCode = -1;

// Exit code `code` (or any bad-input code), no crash, and every needle in the output.
::testing::AssertionResult rejected(const Result& r, const std::vector<std::string>& needles,
                                    int code = 1) {
  if (r.crashed) return ::testing::AssertionFailure() << "the command crashed; " << r;
  if (code == kAnyBadInputCode ? (r.code == 0 || r.code == 2) : r.code != code)
    return ::testing::AssertionFailure() << "expected exit code "
                                         << (code == kAnyBadInputCode ? std::string("!= 0, != 2") : std::to_string(code))
                                         << "; " << r;
  for (const auto& n : needles)
    if (r.output.find(n) == std::string::npos)
      return ::testing::AssertionFailure() << "the message lacks \"" << n << "\"; " << r;
  return ::testing::AssertionSuccess();
}

// A configuration that would be cheap if it ever ran: a narrow box, 20
// grains, a small disk intruder, a short drag. `over` sets "section.key" to a
// TOML value (replacing the default; an empty value removes the key).
std::string tiny(const std::map<std::string, std::string>& over = {}) {
  std::map<std::string, std::string> kv = {
      {"run.name", "\"tiny\""},        {"bed.width", "12"},          {"bed.grains", "20"},
      {"bed.settle_max_time", "2"},    {"bed.allow_unsettled", "true"}, {"intruder.shape", "\"S3\""}, {"intruder.length_x", "2"},
      {"intruder.length_y", "2"},      {"intruder.depth", "2"},      {"intruder.travel", "0.2"},
      {"output.progress_every", "0"}};
  for (const auto& [k, v] : over) kv[k] = v;
  std::map<std::string, std::vector<std::string>> sections;
  for (const auto& [k, v] : kv) {
    if (v.empty()) continue;
    const auto dot = k.find('.');
    sections[k.substr(0, dot)].push_back(k.substr(dot + 1) + " = " + v);
  }
  std::string text = "# a tiny configuration written by test_cli\n";
  for (const auto& [s, lines] : sections) {
    text += "\n[" + s + "]\n";
    for (const auto& l : lines) text += l + "\n";
  }
  return text;
}

// A small LAMMPS data file that imports cleanly: 10 wall disks, an intruder
// ring of 8 disks and 10 grains, none overlapping.
std::string good_data() {
  std::string s = "good bed for test_cli\n\n28 atoms\n3 atom types\n\n0 10 xlo xhi\n0 8 ylo yhi\n-0.5 0.5 zlo zhi\n\n"
                  "Atoms # sphere\n\n";
  int id = 0;
  char line[200];
  for (int i = 0; i < 10; ++i) {
    std::snprintf(line, sizeof line, "%d 2 1 1.5 %.17g 0.5 0 0 0 0\n", ++id, i + 0.5);
    s += line;
  }
  for (int k = 0; k < 8; ++k) {
    const double a = 2 * 3.14159265358979323846 * k / 8;
    std::snprintf(line, sizeof line, "%d 3 0.4 3.75 %.17g %.17g 0 0 0 0\n", ++id, 5 + std::cos(a), 4 + std::sin(a));
    s += line;
  }
  for (int i = 0; i < 10; ++i) {
    std::snprintf(line, sizeof line, "%d 1 0.9 1.5 %.17g 1.6 0 0 0 0\n", ++id, i + 0.5);
    s += line;
  }
  return s;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = dragdem::testing::make_temp_dir("cli");
    work = root_ / "work";
    fs::create_directory(work);
  }
  void TearDown() override { dragdem::testing::finish_temp_dir(root_, HasFailure()); }

  // Runs dragdem with `args` in `work`; stdout and stderr go to a file
  // outside `work` so that they do not count as litter.
  Result cli(const std::vector<std::string>& args) const {
    return dragdem::testing::run_in(work, DRAGDEM_CLI, args, root_ / "output.txt", 300);
  }

  fs::path put(const std::string& name, const std::string& bytes) const {
    spit(work / name, bytes);
    return work / name;
  }

  // Every path under `work`, to check that a rejected command created nothing.
  std::set<std::string> tree() const {
    std::set<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(work)) names.insert(fs::relative(e.path(), work).string());
    return names;
  }

  // Imports good_data() as bed.ckpt (a valid bed checkpoint) and returns its bytes.
  std::string good_bed() {
    put("good.data", good_data());
    const auto r = cli({"import", "good.data", "--grain-types", "1", "--wall-types", "2", "--intruder-types", "3",
                        "-o", "bed.ckpt", "-q"});
    EXPECT_EQ(r.code, 0) << r;
    EXPECT_TRUE(fs::exists(work / "bed.ckpt")) << r;
    return slurp(work / "bed.ckpt");
  }

  fs::path work;

 private:
  fs::path root_;
};

// ------------------------------------------------------------ configuration

TEST_F(Cli, TheTinyConfigurationIsValid) {
  // The control for every test below: each changes one thing of this.
  put("c.toml", tiny());
  const auto r = cli({"config", "c.toml"});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_THAT(r.output, HasSubstr("grains = 20"));
  EXPECT_THAT(r.output, HasSubstr("name = \"tiny\""));
  EXPECT_EQ(tree(), (std::set<std::string>{"c.toml"}));
}

struct ConfigCase {
  std::string what, text;
  std::vector<std::string> needles;
};

std::vector<ConfigCase> config_cases() {
  return {
      {"unknown key", tiny({{"intruder.velocty", "2"}}),
       {"c.toml", "unknown key 'intruder.velocty'", "did you mean 'intruder.velocity'?"}},
      {"unknown section", tiny({{"materail.mu", "0.1"}}),
       {"c.toml", "unknown section 'materail'", "did you mean 'material'?"}},
      {"key in the wrong section", tiny({{"bed.velocity", "2"}}), {"c.toml", "unknown key 'bed.velocity'"}},
      {"string for a number", tiny({{"intruder.velocity", "\"fast\""}}),
       {"c.toml", "intruder.velocity = \"fast\"", "expected a number"}},
      {"array for a number", tiny({{"material.kn", "[1, 2]"}}), {"material.kn", "expected a number"}},
      {"fraction for an integer", tiny({{"bed.grains", "10.5"}}), {"bed.grains = 10.5", "expected an integer"}},
      {"string for an integer", tiny({{"bed.grains", "\"many\""}}), {"bed.grains", "expected an integer"}},
      {"number for a boolean", tiny({{"material.limit_damping", "1"}}),
       {"material.limit_damping = 1", "true or false"}},
      {"number for a string", tiny({{"run.name", "3"}}), {"run.name = 3", "string"}},
      {"negative friction", tiny({{"material.mu", "-0.1"}}), {"c.toml", "material.mu = -0.1", "[0, 100]"}},
      {"no grains", tiny({{"bed.grains", "0"}}), {"c.toml", "bed.grains = 0", "an integer in [1, 100000000]"}},
      {"negative width", tiny({{"bed.width", "-5"}}), {"c.toml", "bed.width = -5", "a number in (0, 1000000]"}},
      // Issue 13, defect 11: a box that would exhaust memory before any geometry check.
      {"enormous width", tiny({{"bed.width", "1e9"}}), {"c.toml", "bed.width = 1000000000.0", "a number in (0, 1000000]"}},
      {"nan", tiny({{"material.mu", "nan"}}), {"material.mu = nan", "[0, 100]"}},
      {"infinite velocity", tiny({{"intruder.velocity", "inf"}}), {"intruder.velocity = inf", "(0, 1000]"}},
      {"zero velocity", tiny({{"intruder.velocity", "0"}}), {"intruder.velocity = 0", "(0, 1000]"}},
      {"negative seed", tiny({{"run.seed", "-1"}}), {"run.seed = -1", "an integer in [0,"}},
      {"too few contact steps", tiny({{"time.contact_steps", "1"}}), {"time.contact_steps = 1", "[5,"}},
      {"unknown shape", tiny({{"intruder.shape", "\"S9\""}}),
       {"c.toml", "intruder.shape = \"S9\"", "one of \"S1\" \"S2\" \"S3\" \"S4\" \"S5\" \"S6\" \"S7\""}},
      {"lower-case shape", tiny({{"intruder.shape", "\"s3\""}}), {"intruder.shape = \"s3\"", "\"S3\""}},
      {"unknown inertia", tiny({{"material.inertia", "\"cube\""}}),
       {"c.toml", "material.inertia = \"cube\"", "\"sphere\"", "\"disc\""}},
      {"unknown gzip mode", tiny({{"output.gzip", "\"maybe\""}}), {"output.gzip = \"maybe\"", "\"auto\" \"yes\" \"no\""}},
      {"empty name", tiny({{"run.name", "\"\""}}), {"run.name = \"\"", "a non-empty string"}},
      {"diameter_min > diameter_max", tiny({{"bed.diameter_min", "1.2"}, {"bed.diameter_max", "1.0"}}),
       {"c.toml", "bed.diameter_min = 1.2", "larger than bed.diameter_max = 1"}},
      {"intruder outside the box", tiny({{"intruder.x", "20"}}), {"intruder.x = 20", "bed.width = 12"}},
      {"sampling faster than dt", tiny({{"time.dt", "0.01"}, {"output.sample_interval", "0.001"}}),
       {"output.sample_interval = 0.001", "time.dt = 0.01"}},
      // Issue 34: accepted, it failed mid-pour with a message about dt.
      {"a needle of an exact ellipse",
       tiny({{"intruder.shape", "\"S5\""}, {"intruder.surface", "\"exact\""}, {"intruder.length_x", "1e-6"}}),
       {"c.toml", "intruder.length_x / intruder.length_y", "the exact S5 (1e-06 x 2) is 1e-06 d thick",
        "make it at least 0.11 d thick"}},
      {"a sliver of an exact rectangle",
       tiny({{"intruder.shape", "\"S2\""}, {"intruder.surface", "\"exact\""}, {"intruder.length_y", "0.05"},
             {"intruder.corner_radius", "0.01"}}),
       {"the exact S2", "thick at its narrowest"}},
      {"section that is a value", "run = 5\n", {"c.toml", "'run' must be a table"}},
      {"key outside any section", "velocity = 2\n" + tiny(), {"c.toml", "'velocity'"}},
      {"invalid TOML: a doubled =", "[run]\nname = \"tiny\"\n\n[intruder]\nvelocity = = 2\n",
       {"c.toml:5:", "invalid TOML"}},
      {"invalid TOML: a key given twice", "[bed]\ngrains = 20\nwidth = 12\ngrains = 30\n", {"c.toml:4:", "invalid TOML"}},
      {"invalid TOML: an unterminated string", "[run]\n\nname = \"tiny\n[bed]\n", {"c.toml:3:", "invalid TOML"}},
      {"invalid TOML: a section given twice", "[bed]\ngrains = 20\n[intruder]\ndepth = 2\n[bed]\nwidth = 12\n",
       {"c.toml:5:", "invalid TOML"}},
      {"invalid TOML: not UTF-8", "[run]\nname = \"t\xff\xfe\"\n", {"c.toml:2:", "invalid TOML"}},
  };
}

TEST_F(Cli, RunRejectsEveryBadConfiguration) {
  for (const auto& c : config_cases()) {
    SCOPED_TRACE(c.what);
    put("c.toml", c.text);
    const auto before = tree();
    EXPECT_TRUE(rejected(cli({"run", "c.toml", "-q"}), c.needles));
    EXPECT_EQ(tree(), before) << "a rejected run created files";
  }
}

TEST_F(Cli, PrepareAndConfigRejectABadConfigurationToo) {
  put("c.toml", tiny({{"intruder.velocty", "2"}}));
  const auto before = tree();
  for (const char* sub : {"prepare", "config"}) {
    SCOPED_TRACE(sub);
    EXPECT_TRUE(rejected(cli({sub, "c.toml", "-q"}), {"unknown key 'intruder.velocty'", "intruder.velocity"}));
  }
  EXPECT_TRUE(rejected(cli({"prepare", "c.toml", "-o", "out.ckpt"}), {"intruder.velocty"}));
  EXPECT_EQ(tree(), before);
}

TEST_F(Cli, RejectsAMissingConfigurationFile) {
  for (const char* sub : {"run", "prepare", "config"}) {
    SCOPED_TRACE(sub);
    EXPECT_TRUE(rejected(cli({sub, "missing.toml"}), {"missing.toml", "does not exist"}, kAnyBadInputCode));
  }
  EXPECT_TRUE(rejected(cli({"run", "."}), {"directory"}, kAnyBadInputCode));
  EXPECT_TRUE(rejected(cli({"run"}), {"config", "required"}, kAnyBadInputCode));
  EXPECT_TRUE(tree().empty());
}

TEST_F(Cli, RejectsBadCommandLines) {
  put("c.toml", tiny());
  const auto before = tree();
  EXPECT_TRUE(rejected(cli({}), {"subcommand"}, kAnyBadInputCode));
  EXPECT_TRUE(rejected(cli({"frobnicate", "c.toml"}), {"unknown subcommand 'frobnicate'", "run, prepare, import"}, 1));
  EXPECT_TRUE(rejected(cli({"run", "c.toml", "--frobnicate"}), {"--frobnicate"}, kAnyBadInputCode));
  EXPECT_TRUE(rejected(cli({"run", "c.toml", "-j", "abc"}), {"--threads", "abc"}, kAnyBadInputCode));
  EXPECT_TRUE(rejected(cli({"run", "c.toml", "--set"}), {"--set"}, kAnyBadInputCode));
  EXPECT_EQ(tree(), before);
}

TEST_F(Cli, ArgumentParserErrorsUseTheBadInputExitCode) {
  // main.cpp documents "1: bad input, 2: the simulation failed"; the errors
  // the argument parser finds are bad input too.
  put("c.toml", tiny());
  EXPECT_TRUE(rejected(cli({"run", "missing.toml"}), {"missing.toml"}, 1));
  EXPECT_TRUE(rejected(cli({"run"}), {"config"}, 1));
  EXPECT_TRUE(rejected(cli({"run", "c.toml", "--frobnicate"}), {"--frobnicate"}, 1));
  EXPECT_TRUE(rejected(cli({"run", "c.toml", "-j", "abc"}), {"abc"}, 1));
}

TEST_F(Cli, ArgumentParserErrorsLookLikeEveryOtherError) {
  // They came without the "dragdem: error:" every other message has.
  put("c.toml", tiny());
  for (const auto& args : std::vector<std::vector<std::string>>{
           {}, {"run", "c.toml", "--frobnicate"}, {"run", "c.toml", "-j", "abc"}, {"snapshot"}}) {
    const auto r = cli(args);
    EXPECT_EQ(r.code, 1) << r;
    EXPECT_EQ(r.output.rfind("dragdem: error: ", 0), 0u) << r;
    EXPECT_THAT(r.output, HasSubstr("Run with --help"));
  }
}

TEST_F(Cli, PrepareIntoAnUnusableCacheFailsBeforeItPours) {
  // It poured and settled, then failed to write, and the bed was lost.
  put("c.toml", tiny());
  put("file", "not a directory");
  for (const char* cache : {"file/beds", "file"}) {
    SCOPED_TRACE(cache);
    const auto r = cli({"prepare", "c.toml", "--set", std::string("bed.cache=\"") + cache + "\""});
    EXPECT_TRUE(rejected(r, {"file"}));
    EXPECT_THAT(r.output, Not(HasSubstr("pouring")));
  }
  const auto r = cli({"run", "c.toml", "--set", "bed.cache=\"file/beds\"", "-o", "out"});
  EXPECT_TRUE(rejected(r, {"file/beds"}));
  EXPECT_THAT(r.output, Not(HasSubstr("pouring")));
}

TEST_F(Cli, RejectsAThreadCountOutsideTheConfigurationsRange) {
  // run.threads must be in [0, 1024]; -j sets the same value.
  put("c.toml", tiny());
  EXPECT_TRUE(rejected(cli({"config", "c.toml", "-j", "5000"}), {"threads", "5000"}));
}

// ---------------------------------------------------------------- --set

TEST_F(Cli, RejectsBadOverrides) {
  put("c.toml", tiny());
  const auto before = tree();
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"intruder.velocty=5", {"--set intruder.velocty=5", "unknown key 'intruder.velocty'", "did you mean 'intruder.velocity'?"}},
      {"materail.mu=0.1", {"--set materail.mu=0.1", "unknown section 'materail'", "did you mean 'material'?"}},
      {"intruder.velocity", {"--set intruder.velocity", "expected section.key=value"}},
      {"velocity=5", {"--set velocity=5", "expected section.key=value"}},
      {"=5", {"--set =5", "expected section.key=value"}},
      {"intruder.velocity=fast", {"--set intruder.velocity=fast", "intruder.velocity = \"fast\"", "expected a number"}},
      {"intruder.velocity=5 6", {"intruder.velocity", "expected a number"}},
      {"bed.grains=0", {"--set bed.grains=0", "bed.grains = 0", "[1, 100000000]"}},
      {"intruder.shape=S9", {"intruder.shape = \"S9\"", "\"S3\""}},
      {"material.inertia=cube", {"material.inertia = \"cube\"", "\"disc\""}},
      {"run.name=", {"run.name = \"\"", "non-empty"}},
      {"run.name=\"../../escape\"", {"run.name = \"../../escape\"", "letters, digits"}},
      {"run.name=\"a/b\"", {"run.name = \"a/b\"", "letters, digits"}},
      {"run.name=..", {"run.name = \"..\"", "letters, digits"}},
      {"bed.diameter_min=2", {"bed.diameter_min = 2", "bed.diameter_max"}},
  };
  for (const auto& [assignment, needles] : cases) {
    SCOPED_TRACE("--set " + assignment);
    EXPECT_TRUE(rejected(cli({"run", "c.toml", "--set", assignment, "-q"}), needles));
  }
  // The first bad one of several is reported.
  EXPECT_TRUE(rejected(cli({"run", "c.toml", "--set", "intruder.velocity=3", "--set", "bed.grains=-1", "-q"}),
                       {"bed.grains = -1"}));
  EXPECT_EQ(tree(), before);
}

// Issue 13, defect 5: overrides are validated together, after all are
// applied, as the same values in a file would be; their order does not matter.
TEST_F(Cli, OverridesAreValidatedTogetherWhateverTheirOrder) {
  put("c.toml", tiny());
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {"time.dt=0.01", "output.sample_interval=0.01"},
      {"bed.diameter_min=1.5", "bed.diameter_max=2"},
  };
  for (const auto& [a, b] : pairs) {
    SCOPED_TRACE(a + " and " + b);
    const auto ab = cli({"config", "c.toml", "--set", a, "--set", b});
    const auto ba = cli({"config", "c.toml", "--set", b, "--set", a});
    ASSERT_EQ(ab.code, 0) << ab;
    ASSERT_EQ(ba.code, 0) << ba;
    EXPECT_EQ(ab.output, ba.output);
  }
  // A pair that is inconsistent together is still refused, naming both keys.
  EXPECT_TRUE(rejected(cli({"config", "c.toml", "--set", "bed.diameter_min=3", "--set", "bed.diameter_max=2"}),
                       {"bed.diameter_min = 3", "bed.diameter_max = 2"}));
}

TEST_F(Cli, RejectsOverridesThatAreNotValidTomlWithAMessageNamingThem) {
  // Assignments whose key or value cannot be parsed: a clear message that
  // names the --set, exit 1, and no crash.
  put("c.toml", tiny());
  const auto before = tree();
  for (const std::string assignment : {"intruder.velocity.x=5", "intruder.=5", ".velocity=5", "intruder.velocity=\"5",
                                       "intruder.velo city=5"}) {
    SCOPED_TRACE("--set " + assignment);
    EXPECT_TRUE(rejected(cli({"run", "c.toml", "--set", assignment, "-q"}), {"--set", assignment}));
  }
  EXPECT_EQ(tree(), before);
}

// ------------------------------------------------------------ bed checkpoints

TEST_F(Cli, RunRejectsDamagedBedCheckpoints) {
  const std::string good = good_bed();
  ASSERT_GT(good.size(), 100u);
  put("c.toml", tiny({{"bed.width", "10"}}));

  std::mt19937 rng(4711);
  std::string noise(4096, '\0');
  for (auto& ch : noise) ch = static_cast<char>(rng() & 0xFFu);
  put("random.ckpt", noise);
  put("empty.ckpt", "");
  put("half.ckpt", good.substr(0, good.size() / 2));
  put("header_only.ckpt", good.substr(0, 24));
  std::string flipped = good;
  flipped[good.size() / 2] = static_cast<char>(flipped[good.size() / 2] ^ 0x20);
  put("flipped.ckpt", flipped);
  std::string version = good;
  const std::uint32_t v2 = dragdem::io::kCheckpointVersion + 1;
  std::memcpy(version.data() + 8, &v2, 4);
  put("version.ckpt", version);
  put("padded.ckpt", good + "trailing garbage");

  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"random.ckpt", {"random.ckpt", "not a dragdem checkpoint", "signature"}},
      {"empty.ckpt", {"empty.ckpt", "signature"}},
      {"c.toml", {"c.toml", "signature"}},
      {"half.ckpt", {"half.ckpt", "truncated"}},
      {"header_only.ckpt", {"header_only.ckpt", "truncated"}},
      {"flipped.ckpt", {"flipped.ckpt", "corrupt", "checksum"}},
      {"version.ckpt", {"version.ckpt", "version " + std::to_string(v2), "reads version 1"}},
      {"padded.ckpt", {"padded.ckpt", "padded"}},
  };
  for (const auto& [file, needles] : cases) {
    SCOPED_TRACE("--bed " + file);
    EXPECT_TRUE(rejected(cli({"run", "c.toml", "--bed", file, "-q"}), needles));
    // The same file named by bed.file in the configuration.
    put("b.toml", tiny({{"bed.width", "10"}, {"bed.file", "\"" + file + "\""}}));
    EXPECT_TRUE(rejected(cli({"run", "b.toml", "-q"}), needles));
  }
}

TEST_F(Cli, ARejectedBedLeavesNoRunDirectory) {
  good_bed();
  put("c.toml", tiny({{"bed.width", "10"}}));
  put("garbage.ckpt", "not a checkpoint at all");
  const auto before = tree();
  EXPECT_TRUE(rejected(cli({"run", "c.toml", "--bed", "garbage.ckpt", "-q"}), {"garbage.ckpt"}));
  EXPECT_EQ(tree(), before) << "a run whose bed was rejected created files (runs/tiny?)";
  EXPECT_TRUE(rejected(cli({"run", "c.toml", "--bed", "garbage.ckpt", "-o", "out", "-q"}), {"garbage.ckpt"}));
  EXPECT_FALSE(fs::exists(work / "out")) << "a run whose bed was rejected created its run directory";
}

// Issue 13, defect 9: a bed that did not settle is not used without a word.
TEST_F(Cli, AnUnsettledBedIsRefusedUnlessAllowedAndRecordedWhenUsed) {
  put("c.toml", tiny({{"bed.allow_unsettled", ""}, {"bed.cache", "\"beds\""}, {"bed.grains", "60"}}));
  const auto p = cli({"prepare", "c.toml", "-o", "bed.ckpt", "-q"});
  EXPECT_EQ(p.code, 2) << p;
  EXPECT_THAT(p.output, HasSubstr("did not settle within bed.settle_max_time = 2"));
  EXPECT_THAT(p.output, HasSubstr("bed.allow_unsettled = true"));
  EXPECT_FALSE(fs::exists(work / "bed.ckpt")) << "an unsettled bed was written as a usable one";
  ASSERT_TRUE(fs::exists(work / "bed.unsettled.ckpt"));
  // A run that would prepare it refuses too, before making its directory, and caches nothing.
  const auto r = cli({"run", "c.toml", "-o", "out", "-q"});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_THAT(r.output, HasSubstr("did not settle"));
  EXPECT_FALSE(fs::exists(work / "out"));
  for (const auto& e : fs::directory_iterator(work / "beds")) {  // the lock the pour held is no bed
    if (e.path().extension() != ".lock") {
      EXPECT_NE(e.path().string().find(".unsettled.ckpt"), std::string::npos) << e.path();
    }
  }
  // Given explicitly, it runs with a warning, and the summary says so.
  const auto u = cli({"run", "c.toml", "--bed", "bed.unsettled.ckpt", "-o", "u"});
  ASSERT_EQ(u.code, 0) << u;
  EXPECT_THAT(u.output, HasSubstr("WARNING: bed 'bed.unsettled.ckpt' did not settle"));
  EXPECT_THAT(slurp(work / "u" / "summary.json"), HasSubstr("\"bed_settled\": false"));
  // Allowed, it is used with a warning.
  put("a.toml", tiny({{"bed.grains", "60"}}));
  const auto a = cli({"prepare", "a.toml", "-o", "allowed.ckpt"});
  EXPECT_EQ(a.code, 0) << a;
  EXPECT_THAT(a.output, HasSubstr("used anyway, as bed.allow_unsettled = true asks"));
}

// Issue 13, defects 1, 2 and 6: step and sample counts derived from the user's
// values are checked before anything runs: never "ok" after doing nothing,
// never an ETA of thousands of hours.
TEST_F(Cli, RunsOfAbsurdLengthAreRefusedBeforeAnythingRuns) {
  put("c.toml", tiny());
  const auto before = tree();
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"time.dt=1e-30", {"steps, more than the 1e+10", "time.dt"}},
      {"time.dt=1e-12", {"steps, more than the 1e+10"}},
      {"material.density=1e-30", {"steps, more than the 1e+10", "material.density"}},
      {"intruder.travel=1e-9", {"less than one: nothing would run", "intruder.travel = 1e-09"}},
      {"output.sample_interval=1e6", {"output.sample_interval = 1000000", "fewer than the 80"}},
      {"material.kn=1e30", {"steps, more than the 1e+10", "material.kn"}},
  };
  for (const auto& [assignment, needles] : cases) {
    SCOPED_TRACE(assignment);
    EXPECT_TRUE(rejected(cli({"run", "c.toml", "--set", assignment, "-q"}), needles));
  }
  // Defect 6: a time step the stiffness cannot support, refused up front
  // (it used to end in "internal error: ... contacts were not found").
  EXPECT_TRUE(rejected(cli({"run", "c.toml", "--set", "time.dt=0.01", "--set", "output.sample_interval=0.01", "-q"}),
                       {"time.dt = 0.01 is longer than 1/5 of the Hertz contact time"}));
  EXPECT_EQ(tree(), before);
}

// Issue 13, defect 15: a failing drag names its own step, not the engine's
// (which counts the bed's settling too).
TEST_F(Cli, AFailedDragNamesTheDragsOwnStep) {
  put("c.toml", tiny({{"bed.grains", "60"}, {"intruder.travel", "2"}, {"output.sample_interval", "0.01"},
                      {"output.stats_bin", "1"}}));
  ASSERT_EQ(cli({"prepare", "c.toml", "-o", "poured.ckpt", "-q"}).code, 0);
  // The tightest overlap guard, which an impact at v = 100 overshoots, stops
  // the drag at one of its first contacts.
  const auto r = cli({"run", "c.toml", "--bed", "poured.ckpt", "--set", "time.max_overlap=0.01", "--set",
                      "intruder.velocity=100", "--set", "output.sample_interval=0.0001", "-o", "out", "-q"});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_THAT(r.output, HasSubstr("at drag step "));
  EXPECT_THAT(r.output, HasSubstr(" into the drag, x = "));
  EXPECT_THAT(r.output, Not(HasSubstr(": step ")));
}

// Issue 13, defects 13 and 14: a run already in the output directory is not
// replaced without --force, and --resume says why there is nothing to resume.
TEST_F(Cli, AFinishedRunIsNotReplacedWithoutForceAndResumeSaysWhatHappened) {
  good_bed();
  put("c.toml", tiny({{"bed.width", "10"}}));
  ASSERT_EQ(cli({"run", "c.toml", "--bed", "bed.ckpt", "-o", "out", "-q"}).code, 0);
  const auto summary = slurp(work / "out" / "summary.json");
  EXPECT_TRUE(rejected(cli({"run", "c.toml", "--bed", "bed.ckpt", "-o", "out", "-q"}),
                       {"out holds a run already", "--force"}));
  EXPECT_EQ(slurp(work / "out" / "summary.json"), summary) << "the refused run touched the finished one";
  EXPECT_TRUE(rejected(cli({"run", "--resume", "out"}), {"no checkpoint.ckpt", "it finished"}));
  // As if killed before its first checkpoint: the configuration is there, no checkpoint.
  fs::remove(work / "out" / "final.ckpt");
  fs::remove(work / "out" / "summary.json");
  EXPECT_TRUE(rejected(cli({"run", "--resume", "out"}),
                       {"the run left no checkpoint: it ended before its first one", "dragdem run out/config.toml -o out --force"}));
  const auto f = cli({"run", "c.toml", "--bed", "bed.ckpt", "-o", "out", "-q", "--force"});
  EXPECT_EQ(f.code, 0) << f;
  EXPECT_THAT(slurp(work / "out" / "summary.json"), HasSubstr("\"status\": \"ok\""));
}

// Issue 13, defect 10: a bed's own size wins over the keys it overrides; the
// run says so and config.toml records what ran.
TEST_F(Cli, ConfigTomlRecordsTheBedThatRanNotTheKeysItOverrides) {
  good_bed();
  put("c.toml", tiny({{"bed.width", "10"}}));
  const auto r = cli({"run", "c.toml", "--bed", "bed.ckpt", "--set", "bed.grains=1000", "-o", "out"});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_THAT(r.output, HasSubstr("bed.grains = 1000 is ignored"));
  const auto toml = slurp(work / "out" / "config.toml");
  EXPECT_THAT(toml, Not(HasSubstr("grains = 1000")));
  EXPECT_THAT(slurp(work / "out" / "summary.json"), HasSubstr("\"grains\": "));
}

// A run says whether the grains above the intruder were carried along (the
// box too narrow for the drag: results/study/README.md); this bed is too
// shallow to have an overburden 10 d above the intruder, so none is carried.
TEST_F(Cli, SummarySaysWhetherTheBedIsCarried) {
  good_bed();
  put("c.toml", tiny({{"bed.width", "10"}}));
  const auto r = cli({"run", "c.toml", "--bed", "bed.ckpt", "-o", "out"});
  ASSERT_EQ(r.code, 0) << r;
  const auto summary = nlohmann::json::parse(slurp(work / "out" / "summary.json"));
  ASSERT_TRUE(summary.contains("bed_drift")) << summary.dump(2);
  EXPECT_EQ(summary["bed_drift"]["overburden_grains"], 0);
  EXPECT_FALSE(summary["bed_drift"]["carried"].get<bool>());
  EXPECT_THAT(r.output, Not(HasSubstr("the bed is carried along")));
}

TEST_F(Cli, RunRejectsAMissingBedFile) {
  put("c.toml", tiny());
  EXPECT_TRUE(rejected(cli({"run", "c.toml", "--bed", "missing.ckpt", "-q"}), {"missing.ckpt", "does not exist"},
                       kAnyBadInputCode));
  put("b.toml", tiny({{"bed.file", "\"missing.ckpt\""}}));
  EXPECT_TRUE(rejected(cli({"run", "b.toml", "-q"}), {"missing.ckpt"}));
  EXPECT_FALSE(fs::exists(work / "beds"));
}

// Checkpoints that are intact (valid checksum) but are not usable beds.
TEST_F(Cli, RunRejectsCheckpointsThatAreNotUsableBeds) {
  const std::string good = good_bed();
  put("c.toml", tiny({{"bed.width", "10"}}));
  const auto bed = dragdem::io::decode_checkpoint(good, "bed.ckpt");
  ASSERT_TRUE(bed.meta.contains("intruder"));

  auto variant = [&](const std::string& name, auto&& edit) {
    auto c = bed;
    edit(c);
    put(name, dragdem::io::encode_checkpoint(c));
  };
  variant("no_intruder.ckpt", [](auto& c) { c.meta.erase("intruder"); });
  variant("bad_intruder.ckpt", [](auto& c) { c.meta["intruder"] = "a disk"; });
  variant("intruder_no_shape.ckpt", [](auto& c) { c.meta["intruder"].erase("shape"); });
  variant("intruder_bad_ids.ckpt", [](auto& c) {
    auto& ids = c.meta["intruder"]["disk_ids"];
    for (auto& id : ids) id = 100000 + id.template get<int>();
  });
  variant("zero_width.ckpt", [](auto& c) { c.box_width = 0; });
  variant("nan_width.ckpt", [](auto& c) { c.box_width = std::nan(""); });

  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"no_intruder.ckpt", {"no_intruder.ckpt", "no intruder"}},
      {"bad_intruder.ckpt", {"bad_intruder.ckpt", "intruder"}},
      {"intruder_no_shape.ckpt", {"intruder_no_shape.ckpt", "shape"}},
      {"intruder_bad_ids.ckpt", {"intruder_bad_ids.ckpt", "intruder"}},
      {"zero_width.ckpt", {"zero_width.ckpt", "box width = 0"}},
      {"nan_width.ckpt", {"nan_width.ckpt", "box width = nan"}},
  };
  for (const auto& [file, needles] : cases) {
    SCOPED_TRACE("--bed " + file);
    EXPECT_TRUE(rejected(cli({"run", "c.toml", "--bed", file, "-o", "out-" + file, "-q"}), needles));
  }
}

// ---------------------------------------------------------------- import

TEST_F(Cli, ImportOfAGoodFileWorks) {
  // The control for the import tests below.
  good_bed();
  const auto bed = dragdem::io::read_checkpoint(work / "bed.ckpt");
  EXPECT_EQ(bed.particles.size(), 28u);
  EXPECT_EQ(bed.meta.at("kind"), "bed");
}

TEST_F(Cli, ImportRejectsAnotherAtomStyle) {
  const auto file = (kFixtures / "io" / "lmp_atomic2d.data").string();
  const auto r = cli({"import", file, "--grain-types", "1", "--intruder-types", "1", "-o", "bed.ckpt"});
  EXPECT_TRUE(rejected(r, {"lmp_atomic2d.data", "atom_style 'atomic'", "only atom_style sphere is supported"}));
  EXPECT_TRUE(tree().empty());
}

TEST_F(Cli, ImportRejectsAMissingFile) {
  EXPECT_TRUE(rejected(cli({"import", "missing.data", "--grain-types", "1", "--intruder-types", "3", "-o", "bed.ckpt"}),
                       {"missing.data", "does not exist"}, kAnyBadInputCode));
  EXPECT_TRUE(tree().empty());
}

TEST_F(Cli, ImportRejectsMissingRequiredOptions) {
  put("good.data", good_data());
  const auto before = tree();
  EXPECT_TRUE(rejected(cli({"import", "good.data", "--intruder-types", "3", "-o", "bed.ckpt"}),
                       {"--grain-types", "required"}, kAnyBadInputCode));
  EXPECT_TRUE(rejected(cli({"import", "good.data", "--grain-types", "1", "-o", "bed.ckpt"}),
                       {"--intruder-types", "required"}, kAnyBadInputCode));
  EXPECT_TRUE(rejected(cli({"import", "good.data", "--grain-types", "1", "--intruder-types", "3"}),
                       {"--output", "required"}, kAnyBadInputCode));
  EXPECT_TRUE(rejected(cli({"import", "good.data", "--grain-types", "one", "--intruder-types", "3", "-o", "b.ckpt"}),
                       {"--grain-types", "one"}, kAnyBadInputCode));
  EXPECT_EQ(tree(), before);
}

TEST_F(Cli, ImportRejectsBadTypeMaps) {
  put("good.data", good_data());
  const auto before = tree();
  // Type 2 (the wall) has no role.
  EXPECT_TRUE(rejected(cli({"import", "good.data", "--grain-types", "1", "--intruder-types", "3", "-o", "bed.ckpt"}),
                       {"good.data", "type 2", "mapped to no role", "--wall-types"}));
  // Type 2 has two roles.
  EXPECT_TRUE(rejected(cli({"import", "good.data", "--grain-types", "1", "2", "--wall-types", "2", "--intruder-types",
                            "3", "-o", "bed.ckpt"}),
                       {"good.data", "type 2", "more than one role"}));
  // No atom has an intruder type.
  EXPECT_TRUE(rejected(cli({"import", "good.data", "--grain-types", "1", "3", "--wall-types", "2", "--intruder-types",
                            "4", "-o", "bed.ckpt"}),
                       {"good.data", "intruder"}));
  EXPECT_EQ(tree(), before);
}

TEST_F(Cli, ImportRejectsTypesThatTheFileDoesNotHave) {
  // The file has atom types 1..3: a 4 or a 0 is a typo that would otherwise
  // go unnoticed.
  put("good.data", good_data());
  const auto before = tree();
  EXPECT_TRUE(rejected(cli({"import", "good.data", "--grain-types", "1", "4", "--wall-types", "2", "--intruder-types",
                            "3", "-o", "bed.ckpt"}),
                       {"good.data", "4"}));
  EXPECT_TRUE(rejected(cli({"import", "good.data", "--grain-types", "1", "--wall-types", "2", "0", "--intruder-types",
                            "3", "-o", "bed.ckpt"}),
                       {"good.data", "0"}));
  EXPECT_EQ(tree(), before);
}

TEST_F(Cli, ImportRejectsBrokenDataFiles) {
  const fs::path bad = kFixtures / "bad";
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"truncated_atoms.data", {"truncated_atoms.data:14:", "3 of the 6 atoms", "truncated"}},
      {"bad_number.data", {"bad_number.data:12:", "diameter", "'wide' is not a finite number"}},
      {"shifted_box.data", {"shifted_box.data", "xlo = -5"}},
      {"no_intruder.data", {"no_intruder.data", "no atoms of the intruder types"}},
  };
  for (const auto& [file, needles] : cases) {
    SCOPED_TRACE(file);
    EXPECT_TRUE(rejected(cli({"import", (bad / file).string(), "--grain-types", "1", "--wall-types", "2",
                              "--intruder-types", "3", "-o", "bed.ckpt"}),
                         needles));
    EXPECT_TRUE(tree().empty());
  }
}

// Issue 13, defect 7: atoms outside the box or off the plane are refused at
// import, naming the atom.
TEST_F(Cli, ImportRejectsAtomsOutsideTheBoxOrThePlane) {
  const std::string good = good_data(), last = "28 1 0.9 1.5 9.5 1.6 0 0 0 0\n";
  ASSERT_NE(good.find(last), std::string::npos);
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"28 1 0.9 1.5 500 1.6 0 0 0 0\n", {"atom 28 at (x, y) = (500, 1.6) is outside the box"}},
      {"28 1 0.9 1.5 9.5 -3 0 0 0 0\n", {"atom 28", "outside the box"}},
      {"28 1 0.9 1.5 9.5 1.6 0.7 0 0 0\n", {"atom 28 has z = 0.7", "z = 0"}},
  };
  for (const auto& [line, needles] : cases) {
    SCOPED_TRACE(line);
    std::string text = good;
    text.replace(text.find(last), last.size(), line);
    put("bad.data", text);
    EXPECT_TRUE(rejected(cli({"import", "bad.data", "--grain-types", "1", "--wall-types", "2", "--intruder-types", "3",
                              "-o", "bed.ckpt", "-q"}),
                         needles));
    EXPECT_FALSE(fs::exists(work / "bed.ckpt"));
  }
}

TEST_F(Cli, ImportRejectsAnUnwritableOutput) {
  put("good.data", good_data());
  EXPECT_TRUE(rejected(cli({"import", "good.data", "--grain-types", "1", "--wall-types", "2", "--intruder-types", "3",
                            "-o", "no/such/dir/bed.ckpt", "-q"}),
                       {"no/such/dir/bed.ckpt"}));
  EXPECT_EQ(tree(), (std::set<std::string>{"good.data"}));
}

TEST_F(Cli, ImportOfOverlappingDisksIsBadInputNamingTheFile) {
  // lmp_sphere2d.data places its grains at random (LAMMPS create_atoms
  // random): many overlap. Importing it is bad input (exit 1), not a failed
  // simulation (exit 2), and the message should name the file and the atoms
  // (LAMMPS ids), not storage slots or time-step advice.
  const auto file = (kFixtures / "io" / "lmp_sphere2d.data").string();
  const auto r = cli({"import", file, "--grain-types", "1", "--wall-types", "2", "--intruder-types", "3", "-o",
                      "bed.ckpt", "-q"});
  // Atoms 1 and 43 of the file: 0.87 apart, with radii 0.5 and 0.46.
  EXPECT_TRUE(rejected(r, {"lmp_sphere2d.data", "atoms 1 and 43 (LAMMPS ids) overlap"}));
  EXPECT_THAT(r.output, Not(HasSubstr("time step")));
  EXPECT_TRUE(tree().empty());
}

// Issue 34, defect 16: every number option of the command line is parsed
// whole, finite and in range, and refused naming the option, before any work.
TEST_F(Cli, EveryNumberOptionIsRangeCheckedNamingTheOption) {
  put("c.toml", tiny());
  put("s.toml", "[campaign]\nname = \"s\"\n");
  const std::vector<std::vector<std::string>> bad = {
      {"run", "c.toml", "-j", "99999999999999999999"},
      {"run", "c.toml", "-j", "-1"},
      {"snapshot", "nowhere", "--window", "1e-300"},
      {"snapshot", "nowhere", "--vmax", "nan"},
      {"snapshot", "nowhere", "--time", "inf"},
      {"fields", "nowhere", "--void", "nan"},
      {"fields", "nowhere", "--void", "1"},
      {"sweep", "s.toml", "--estimate", "--ns-per-grain-step", "1e999"},
      {"sweep", "s.toml", "--slurm", "--dry-run", "--margin", "1e308"},
      {"sweep", "s.toml", "--slurm", "--dry-run", "--time", "5124095576030442:00:00"},
      {"sweep", "s.toml", "--slurm", "--dry-run", "--time", "99999999999999999999"},
  };
  for (const auto& args : bad) {
    SCOPED_TRACE(args[2] + " " + args.back());
    const auto r = cli(args);
    EXPECT_TRUE(rejected(r, {args[args.size() - 2]}, kAnyBadInputCode)) << r;
    EXPECT_THAT(r.output, Not(HasSubstr("stol"))) << r;
  }
  EXPECT_EQ(tree(), (std::set<std::string>{"c.toml", "s.toml"}));
}

// Issue 34, defect 17: /dev/zero as a bed, a data file or a configuration is
// refused at once, naming it (it grew to gigabytes and ignored SIGTERM).
TEST_F(Cli, ADeviceIsRefusedAtOnceAsEveryInput) {
  put("c.toml", tiny());
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"run", "c.toml", "--bed", "/dev/zero", "-q"},
           {"import", "/dev/zero", "--grain-types", "1", "--intruder-types", "3", "-o", "b.ckpt"},
           {"config", "/dev/zero"},
           {"prepare", "/dev/zero", "-o", "b.ckpt"}}) {
    SCOPED_TRACE(args[0]);
    const auto r = dragdem::testing::run_in(work, DRAGDEM_CLI, args, work.parent_path() / "dev.txt", 20);
    EXPECT_TRUE(rejected(r, {"/dev/zero", "not a regular file"})) << r;
  }
  EXPECT_EQ(tree(), (std::set<std::string>{"c.toml"}));
}

// ---------------------------------------------------------------- --help

TEST_F(Cli, HelpOfEverySubcommandMentionsEveryOption) {
  const std::map<std::string, std::vector<std::string>> options = {
      {"", {"run", "prepare", "import", "config", "--help", "--version"}},
      {"run", {"config", "--set", "-j", "--threads", "-q", "--quiet", "--bed", "-o", "--output", "--help"}},
      {"prepare", {"config", "--set", "-j", "--threads", "-q", "--quiet", "-o", "--output", "--help"}},
      {"import",
       {"data", "-o", "--output", "--grain-types", "--wall-types", "--intruder-types", "-q", "--quiet", "--help"}},
      {"config", {"config", "--set", "-j", "--threads", "-q", "--quiet", "--help"}},
  };
  for (const auto& [sub, names] : options) {
    for (const char* flag : {"--help", "-h"}) {
      SCOPED_TRACE("dragdem " + sub + " " + flag);
      const auto r = sub.empty() ? cli({flag}) : cli({sub, flag});
      ASSERT_FALSE(r.crashed) << r;
      EXPECT_EQ(r.code, 0) << r;
      EXPECT_THAT(r.output, HasSubstr("Usage:"));
      for (const auto& n : names) EXPECT_THAT(r.output, HasSubstr(n)) << r;
    }
  }
  const auto v = cli({"--version"});
  EXPECT_EQ(v.code, 0) << v;
  EXPECT_THAT(v.output, HasSubstr("dragdem"));
  EXPECT_TRUE(tree().empty());
}

}  // namespace

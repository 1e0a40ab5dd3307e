// Exact continuation of a drag run: stopped (as on SIGINT) or killed (as on
// SIGKILL, after a periodic checkpoint) and resumed, it writes the same time
// series, byte for byte, as the run that never stopped.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include "config/config.hpp"
#include "tiny_bed.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "run/drag_run.hpp"
#include "run/stop.hpp"

namespace {

using namespace dragdem;
namespace fs = std::filesystem;

// One folder per process: ctest runs each test of the suite as its own
// process, in parallel, and each suite set-up and tear-down removes it.
const fs::path kRoot = fs::temp_directory_path() / ("dragdem-resume-test-" + std::to_string(getpid()));

config::Config tiny() {
  auto c = dragdem::testing::tiny_bed("resume");
  c.intruder.travel = 3;
  c.output.checkpoint_every = 0;
  return c;
}

nlohmann::json run_to(const config::Config& c, const fs::path& dir, std::optional<std::int64_t> stop = {},
                      std::optional<std::int64_t> crash = {}) {
  run::RunOptions o;
  o.output = dir;
  o.quiet = true;
  o.stop_at_step = stop;
  o.crash_at_step = crash;
  return run::run_drag(c, o);
}

nlohmann::json resume(const fs::path& dir) {
  run::RunOptions o;
  o.resume = dir;
  o.quiet = true;
  return run::run_drag({}, o);
}

class Resume : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(kRoot);
    straight_ = run_to(tiny(), kRoot / "straight");
  }
  static void TearDownTestSuite() { fs::remove_all(kRoot); }
  static nlohmann::json straight_;
};
nlohmann::json Resume::straight_;

TEST_F(Resume, AfterAStopTheSeriesIsByteIdentical) {
  const fs::path dir = kRoot / "stopped";
  EXPECT_THROW(run_to(tiny(), dir, 4321), run::Interrupted);
  ASSERT_TRUE(fs::exists(dir / "checkpoint.ckpt"));
  const auto partial = io::read_file(dir / "series.csv");
  EXPECT_LT(partial.size(), io::read_file(kRoot / "straight" / "series.csv").size());
  const auto s = resume(dir);
  EXPECT_EQ(io::read_file(dir / "series.csv"), io::read_file(kRoot / "straight" / "series.csv"));
  EXPECT_EQ(io::read_file(dir / "profile_theta.csv"), io::read_file(kRoot / "straight" / "profile_theta.csv"));
  EXPECT_EQ(s["means"], straight_["means"]);
  EXPECT_EQ(s["steps"], straight_["steps"]);
  EXPECT_FALSE(fs::exists(dir / "checkpoint.ckpt")) << "a finished run leaves only final.ckpt";
  EXPECT_TRUE(fs::exists(dir / "final.ckpt"));
}

TEST_F(Resume, AfterAKillSincePeriodicCheckpointTheSeriesIsByteIdentical) {
  const fs::path dir = kRoot / "killed";
  auto c = tiny();
  c.output.checkpoint_steps = 3000;
  // Dies at step 7777, 1777 steps after its last checkpoint, with rows
  // written past it: those are dropped and written again on resume.
  EXPECT_THROW(run_to(c, dir, {}, 7777), run::SimulatedCrash);
  ASSERT_TRUE(fs::exists(dir / "checkpoint.ckpt"));
  resume(dir);
  EXPECT_EQ(io::read_file(dir / "series.csv"), io::read_file(kRoot / "straight" / "series.csv"));
}

TEST_F(Resume, TheSummarySaysItWasResumedAndTimesEveryPart) {
  // It timed only the resumed part and did not say the run had stopped.
  const fs::path dir = kRoot / "timed";
  EXPECT_THROW(run_to(tiny(), dir, 4321), run::Interrupted);
  const double before = io::read_checkpoint(dir / "checkpoint.ckpt").meta.at("run_state").at("wall_seconds");
  EXPECT_GT(before, 0);
  const auto s = resume(dir);
  EXPECT_EQ(s["resumed"], 1);
  EXPECT_EQ(straight_["resumed"], 0);
  EXPECT_FALSE(straight_.contains("wall_seconds_since_resume"));
  const double since = s.at("wall_seconds_since_resume");
  EXPECT_GT(since, 0);
  EXPECT_DOUBLE_EQ(s.at("wall_seconds").get<double>(), before + since);
}

TEST_F(Resume, AStopAskedForByTheProgressCallbackResumesByteIdentically) {
  // The path a binding takes on Ctrl-C: its callback calls request_stop().
  const fs::path dir = kRoot / "callback";
  run::RunOptions o;
  o.output = dir;
  o.quiet = true;
  o.callback_every = 0;
  std::vector<run::RunProgress> seen;
  o.on_progress = [&](const run::RunProgress& p) {
    seen.push_back(p);
    if (seen.size() == 3) run::request_stop();
  };
  EXPECT_THROW(run::run_drag(tiny(), o), run::Interrupted);
  run::clear_stop();
  ASSERT_EQ(seen.size(), 4u);  // three in the loop, one at its end
  EXPECT_EQ(seen[0].step, 64);
  EXPECT_EQ(seen[1].step, 128);
  EXPECT_EQ(seen[2].total_steps, straight_["steps"].get<std::int64_t>());
  EXPECT_EQ(seen[3].step, 193);  // the stop is seen at the step after the callback
  EXPECT_GT(seen[3].travel, 0);
  ASSERT_TRUE(fs::exists(dir / "checkpoint.ckpt"));
  resume(dir);
  EXPECT_EQ(io::read_file(dir / "series.csv"), io::read_file(kRoot / "straight" / "series.csv"));
}

TEST_F(Resume, RefusesADirectoryWithoutACheckpoint) {
  try {
    resume(kRoot / "straight");
    FAIL() << "resumed a finished run";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint.ckpt"), std::string::npos) << e.what();
  }
}

}  // namespace

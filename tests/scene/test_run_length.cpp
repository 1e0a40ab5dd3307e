// Run length by target error (run/run_length.hpp): a run stops at the first
// check after min_travel where F_D and N are steady with small enough
// relative errors; at the same step for 1 and 2 threads and after a resume,
// and never before min_travel.
#include <gtest/gtest.h>

#include <omp.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include "analysis/steady_window.hpp"
#include "config/config.hpp"
#include "tiny_bed.hpp"
#include "io/atomic_file.hpp"
#include "io/table.hpp"
#include "run/drag_run.hpp"
#include "run/run_length.hpp"

namespace {

using namespace dragdem;
namespace fs = std::filesystem;

const fs::path kRoot = fs::temp_directory_path() / ("dragdem-run-length-test-" + std::to_string(getpid()));

// The tiny bed of test_resume, dragged long enough for a steady state.
config::Config tiny(double target, double min_travel) {
  auto c = dragdem::testing::tiny_bed("run-length");
  c.intruder.travel = 12;
  c.intruder.target_error = target;
  c.intruder.min_travel = min_travel;
  c.intruder.check_travel = 0.25;
  c.output.checkpoint_every = 0;
  return c;
}

nlohmann::json run_to(config::Config c, const fs::path& dir, int threads = 0,
                      std::optional<std::int64_t> stop = {}) {
  c.run.threads = threads;
  run::RunOptions o;
  o.output = dir;
  o.quiet = true;
  o.stop_at_step = stop;
  return run::run_drag(c, o);
}

// The first check step at which the rule stops, replayed from a full run's
// series.csv with the recorder's averaging: an independent account of where
// the run should stop. -1 when it never does.
std::int64_t replayed_stop(const fs::path& series, const config::Config& c, double dt, std::int64_t per_sample) {
  const auto t = io::read_table(series);
  const auto& drag = t.column("F_D");
  const auto& n = t.column("N");
  const int bin = c.output.stats_bin;
  std::vector<double> pd, pn, zero;
  const auto L = run::run_length(c.intruder, dt, per_sample, bin);
  for (std::size_t r = 0; r + bin <= drag.size(); r += bin) {
    double sd = 0, sn = 0;
    for (int k = 0; k < bin; ++k) sd += drag[r + k], sn += n[r + k];
    pd.push_back(sd / bin);
    pn.push_back(sn / bin);
    zero.push_back(0.0);
    const std::int64_t step = static_cast<std::int64_t>(pd.size()) * bin * per_sample;
    if (step % L.check_steps != 0 || step < L.min_steps) continue;
    const auto w = analysis::steady_window({pd, zero, pn, zero});
    if (w && run::check(*w, c.intruder.target_error).stop) return step;
  }
  return -1;
}

class RunLength : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { fs::remove_all(kRoot); }
  static void TearDownTestSuite() { fs::remove_all(kRoot); }
  // The run to the maximum travel, made by the first test of this process that
  // replays it (each test is a process of its own under ctest; not every one needs it).
  static const nlohmann::json& full() {
    if (full_.is_null()) full_ = run_to(tiny(0, 0), kRoot / "full");
    return full_;
  }
  static nlohmann::json full_;
  // Met at 10 d of 12: after the errors became reliable (7 d) and by the error gate.
  static constexpr double kTarget = 0.15;
};
nlohmann::json RunLength::full_;

TEST(RunLengthRule, ChecksFallOnWholeStatisticsPointsAndNotBeforeTheMinimum) {
  config::IntruderSection in;
  in.velocity = 2;
  in.target_error = 0.03;
  in.min_travel = 5;
  in.check_travel = 1;
  const auto L = run::run_length(in, 1.25e-4, 4, 10);
  EXPECT_EQ(L.check_steps % 40, 0);
  EXPECT_EQ(L.check_steps, 4000);
  EXPECT_EQ(L.min_steps, 20000);
  in.target_error = 0;
  EXPECT_EQ(run::run_length(in, 1.25e-4, 4, 10).check_steps, 0) << "target_error = 0 turns the checks off";
}

TEST(RunLengthRule, StopsOnlyWhenSteadyWithReliableAndSmallErrors) {
  analysis::SteadyWindow w;
  w.reached = true;
  w.drag = {.mean = 100, .std_error = 2, .reliable = true};
  w.contacts = {.mean = 10, .std_error = 0.2, .reliable = true};
  EXPECT_TRUE(run::check(w, 0.03).stop);
  EXPECT_FALSE(run::check(w, 0.015).stop);
  w.contacts.std_error = 0.5;
  EXPECT_FALSE(run::check(w, 0.03).stop) << "N's error counts too";
  w.contacts.std_error = 0.2;
  w.drag.reliable = false;
  EXPECT_FALSE(run::check(w, 0.03).stop) << "an error from too few effective samples is not trusted";
  w.drag.reliable = true;
  w.reached = false;
  EXPECT_FALSE(run::check(w, 0.03).stop);
  w.reached = true;
  w.drag.mean = 0;
  EXPECT_EQ(run::check(w, 0.03).rel_error_drag, std::numeric_limits<double>::infinity());
}

TEST_F(RunLength, StopsAtTheReplayedCheckWithItsReason) {
  const auto s = run_to(tiny(kTarget, 2), kRoot / "target");
  const double dt = full()["dt"];
  const auto per_sample = std::llround(full()["sample_interval"].get<double>() / dt);
  const auto expected = replayed_stop(kRoot / "full" / "series.csv", tiny(kTarget, 2), dt, per_sample);
  ASSERT_GT(expected, 0) << "the tiny run never reaches the target: lower the test's kTarget";
  ASSERT_LT(expected, full()["steps"].get<std::int64_t>());
  EXPECT_EQ(s["steps"].get<std::int64_t>(), expected);
  EXPECT_EQ(s["stop"]["reason"], "target_error");
  EXPECT_LE(s["stop"]["rel_error_F_D"].get<double>(), kTarget);
  EXPECT_LE(s["stop"]["rel_error_N"].get<double>(), kTarget);
  EXPECT_EQ(s["status"], "ok");
  EXPECT_TRUE(fs::exists(kRoot / "target" / "final.ckpt"));
  EXPECT_EQ(full()["stop"]["reason"], "max_travel");
}

TEST_F(RunLength, SameStopForOneAndTwoThreadsAndAfterAResume) {
  const auto one = run_to(tiny(kTarget, 2), kRoot / "t1", 1);
  const auto two = run_to(tiny(kTarget, 2), kRoot / "t2", 2);
  EXPECT_EQ(one["steps"], two["steps"]);
  EXPECT_EQ(io::read_file(kRoot / "t1" / "series.csv"), io::read_file(kRoot / "t2" / "series.csv"));
  const fs::path dir = kRoot / "resumed";
  EXPECT_THROW(run_to(tiny(kTarget, 2), dir, 2, one["steps"].get<std::int64_t>() / 2), run::Interrupted);
  run::RunOptions o;
  o.resume = dir;
  o.quiet = true;
  const auto r = run::run_drag({}, o);
  EXPECT_EQ(r["steps"], one["steps"]);
  EXPECT_EQ(r["stop"], one["stop"]);
  EXPECT_EQ(io::read_file(dir / "series.csv"), io::read_file(kRoot / "t1" / "series.csv"));
}

TEST_F(RunLength, NeverStopsBeforeTheMinimumTravel) {
  // A target any reliable steady state meets: only min_travel and the
  // reliability of the errors hold the run back.
  const double dt = full()["dt"];
  const auto per_sample = std::llround(full()["sample_interval"].get<double>() / dt);
  for (double min_travel : {3.0, 8.0, 9.1}) {
    const auto c = tiny(1.0, min_travel);
    const auto s = run_to(c, kRoot / ("easy" + std::to_string(min_travel)));
    EXPECT_GE(s["stop"]["travel"].get<double>(), min_travel);
    EXPECT_EQ(s["stop"]["reason"], "target_error");
    EXPECT_EQ(s["steps"].get<std::int64_t>(), replayed_stop(kRoot / "full" / "series.csv", c, dt, per_sample));
  }
}

}  // namespace

// `dragdem sweep --estimate`: the grain-steps and hours a campaign will cost.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <sstream>

#include "campaign/campaign.hpp"
#include "campaign/estimate.hpp"
#include "fmt/format.h"
#include "config/time_step.hpp"
#include "run/bed.hpp"
#include "run/drag_run.hpp"
#include "scene/scene.hpp"

namespace {

using namespace dragdem;
namespace fs = std::filesystem;
const fs::path kExamples = DRAGDEM_EXAMPLES;

// travel / (v dt) steps of every case, by hand.
double grain_steps(const campaign::Campaign& cp, bool at_min) {
  double sum = 0;
  for (const auto& c : cp.cases) {
    const auto& in = c.config.intruder;
    const double dt = config::choose_time_step(c.config, in.velocity + c.config.time.impact_margin).dt;
    const double travel = at_min && in.target_error > 0 ? in.min_travel : in.travel;
    sum += travel / (in.velocity * dt) * c.config.bed.grains;
  }
  return sum;
}

TEST(Estimate, SumsEveryCaseAtItsMaximumAndMinimumTravel) {
  const auto cp = campaign::load_campaign(kExamples / "study.toml");
  const auto t = campaign::estimate(cp, {}, {});
  EXPECT_EQ(t.cases, cp.cases.size());
  EXPECT_EQ(t.cases_left, cp.cases.size());
  EXPECT_NEAR(t.grain_steps_max / grain_steps(cp, false), 1.0, 1e-12);
  EXPECT_NEAR(t.grain_steps_min / grain_steps(cp, true), 1.0, 1e-12);
  EXPECT_LT(t.grain_steps_min, t.grain_steps_max);
  // A bed already in the cache (a sweep has run here) costs nothing.
  std::set<std::string> keys, missing;
  for (const auto& c : cp.cases) {
    keys.insert(c.bed_key);
    if (!fs::exists(c.bed_file)) missing.insert(c.bed_key);
  }
  EXPECT_EQ(keys.size(), 42u) << "21 (shape, mu) beds at h = 30 and 21 more for the depth series";
  EXPECT_EQ(t.beds, missing.size());
}

TEST(Estimate, DoneCasesCostNothing) {
  const auto cp = campaign::load_campaign(kExamples / "smoke.toml");
  const auto all = campaign::estimate(cp, {}, {});
  const auto rest = campaign::estimate(cp, {cp.cases.front().dir}, {});
  EXPECT_EQ(rest.cases_left, all.cases_left - 1);
  EXPECT_LT(rest.grain_steps_max, all.grain_steps_max);
  EXPECT_EQ(all.grain_steps_min, all.grain_steps_max) << "smoke has no target error: every run goes the full travel";
}

TEST(Estimate, PrintsTheHoursAtTheGivenSpeed) {
  const auto cp = campaign::load_campaign(kExamples / "smoke.toml");
  campaign::EstimateOptions o;
  o.ns_per_grain_step = 1e9;  // one second per grain-step: the hours are the grain-steps / 3600
  std::ostringstream os;
  campaign::print_estimate(os, cp, {}, o);
  const auto t = campaign::estimate(cp, {}, o);
  EXPECT_NE(os.str().find("4 cases (4 left)"), std::string::npos) << os.str();
  EXPECT_NE(os.str().find(fmt::format("({:.1f} core-h)", t.grain_steps_max / 3600)), std::string::npos) << os.str();
}

// Once cases have run, the hours left at their pace: their wall seconds per
// grain-step of maximum travel, times what is left, over the jobs.
TEST(Estimate, PrintsTheHoursLeftAtThePaceOfTheCasesDone) {
  const auto cp = campaign::load_campaign(kExamples / "smoke.toml");
  const std::vector<std::string> done{cp.cases.front().dir};
  const auto t = campaign::estimate(cp, done, {});
  const campaign::Pace pace{1, 90.0, 3e9};  // 30 ns per grain-step
  std::ostringstream os;
  campaign::print_estimate(os, cp, done, {}, pace);
  EXPECT_NE(os.str().find(fmt::format("at the pace of the 1 case done here (30.0 ns per grain-step of their maximum "
                                      "travel): {:.1f} h for the cases left on 2 jobs",
                                      t.grain_steps_max * 30e-9 / 3600 / 2)),
            std::string::npos)
      << os.str();
  // Without a pace, or with nothing left, no such line.
  std::ostringstream none, all_done;
  campaign::print_estimate(none, cp, done, {});
  EXPECT_EQ(none.str().find("at the pace"), std::string::npos) << none.str();
  std::vector<std::string> every;
  for (const auto& c : cp.cases) every.push_back(c.dir);
  campaign::print_estimate(all_done, cp, every, {}, pace);
  EXPECT_EQ(all_done.str().find("at the pace"), std::string::npos) << all_done.str();
}

// The beds' settle time follows their predicted height. Against what the
// campaigns measured (summary.json's bed_settle_time): the study's 7000-grain
// beds (H = 67) settled at t = 25 to 77 and the paper's 63000-grain beds
// (H = 198) at t = 121; a constant t = 30, the old guess, was 4 times short there.
TEST(Estimate, ABedSettlesForATimeThatGrowsWithItsHeight) {
  const campaign::EstimateOptions o;
  const auto study = campaign::load_campaign(kExamples / "study.toml");
  const auto paper = campaign::load_campaign(kExamples / "paper-box.toml");
  const auto& c7000 = study.cases.front();
  const auto& c63000 = paper.cases.front();
  ASSERT_EQ(c7000.config.bed.grains, 7000);
  ASSERT_EQ(c63000.config.bed.grains, 63000);
  const double h7000 = scene::predicted_surface(run::bed_params(c7000.config), run::shape_of(c7000.config));
  EXPECT_NEAR(campaign::bed_settle_time(c7000, o), o.settle_time_per_height * h7000, 1e-9);
  EXPECT_GT(campaign::bed_settle_time(c7000, o), 25.0);
  EXPECT_LT(campaign::bed_settle_time(c7000, o), 77.0);
  EXPECT_NEAR(campaign::bed_settle_time(c63000, o), 121.0, 0.15 * 121.0);
  // A pour stops at settle_max_time, and so does its cost.
  auto capped = c63000;
  capped.config.bed.settle_max_time = 50;
  EXPECT_EQ(campaign::bed_settle_time(capped, o), 50.0);
  // A shallow bed takes at least settle_time_min.
  const auto quick = campaign::load_campaign(kExamples / "quick.toml");
  EXPECT_EQ(campaign::bed_settle_time(quick.cases.front(), o), o.settle_time_min);
  EXPECT_LT(campaign::bed_grain_steps(capped, o), campaign::bed_grain_steps(c63000, o));
}

}  // namespace

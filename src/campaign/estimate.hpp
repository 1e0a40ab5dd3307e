#pragma once
// What a campaign will cost before it runs: `dragdem sweep CAMPAIGN --estimate`.
// Grain-steps per case from its travel, velocity and time step (at the
// maximum travel, and at min_travel for runs that stop at a target error),
// the beds to pour, and the hours these take at a given speed.
#include <iosfwd>
#include <string>

#include "campaign/campaign.hpp"

namespace dragdem::campaign {

struct EstimateOptions {
  // Measured speed of one case on one thread (ns per grain-step): the
  // reference bed ran at 37 to 45 ns on this project's 2-core machines
  // (docs/performance.md).
  double ns_per_grain_step = 45;
  // Simulated time a bed takes to pour and settle: the study's 7000-grain
  // bed settled after t = 28 (29 s on 2 threads).
  double settle_time = 30;
};

struct CampaignCost {
  std::size_t cases = 0, cases_left = 0, beds = 0;
  double grain_steps_max = 0, grain_steps_min = 0, bed_grain_steps = 0;
  double longest_case_steps = 0, longest_case_grain_steps = 0;
};

// The cost of the campaign's cases; done_dirs lists the case directories
// already done (they cost nothing), empty for a fresh campaign.
CampaignCost estimate(const Campaign& cp, const std::vector<std::string>& done_dirs, const EstimateOptions& opt);

// The estimated grain-steps of pouring and settling the bed of a case.
double bed_grain_steps(const Case& c, const EstimateOptions& opt);

// The directories of the cases a campaign database records as done ({} when
// there is no database yet).
std::vector<std::string> done_case_dirs(const std::filesystem::path& db);

// The per-series table and the totals, as `--estimate` prints them.
void print_estimate(std::ostream& out, const Campaign& cp, const std::vector<std::string>& done_dirs,
                    const EstimateOptions& opt);

}  // namespace dragdem::campaign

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
  // Simulated time a bed takes to pour and settle, per unit of its predicted
  // surface height: deeper beds take longer to fall and to stop ringing.
  // Fitted to the beds of results/ (docs/campaigns.md, "examples/study.toml"):
  // the campaigns' mean t / H is 0.37 to 0.85 at H = 48 to 97 (mu = 0.1 settles
  // fastest), 0.72 at 140 and 0.61 at 198.
  double settle_time_per_height = 0.6;
  // The settle after an intruder is inserted into a shared bed (bed.placement
  // = "inserted"): the grains over the carved gap fall about a diameter.
  double carve_settle_time = 10;
  // ... and at least this: a shallow bed's fall and first settling take about
  // as long whatever its height (the quick campaign's H = 24 beds: t = 16 to 59).
  double settle_time_min = 25;
};

struct CampaignCost {
  // beds: those to pour (poured around their intruders, or shared beds);
  // carvings: the inserted beds to carve from shared beds, each a short settle.
  std::size_t cases = 0, cases_left = 0, beds = 0, carvings = 0;
  double grain_steps_max = 0, grain_steps_min = 0, bed_grain_steps = 0;
  double bed_settle_min = 0, bed_settle_max = 0;  // the beds' bed_settle_time, shortest and longest
  double longest_case_steps = 0, longest_case_grain_steps = 0;
};

// The cost of the campaign's cases; done_dirs lists the case directories
// already done (they cost nothing), empty for a fresh campaign.
CampaignCost estimate(const Campaign& cp, const std::vector<std::string>& done_dirs, const EstimateOptions& opt);

// The simulated time the bed of a case is expected to take to pour and
// settle: settle_time_per_height times its predicted surface, at least
// settle_time_min, at most bed.settle_max_time (where the pour stops).
double bed_settle_time(const Case& c, const EstimateOptions& opt);

// The estimated grain-steps of pouring and settling the bed of a case.
double bed_grain_steps(const Case& c, const EstimateOptions& opt);
// ... and of carving it from its shared bed (bed.placement = "inserted"):
// the settle of carve_settle_time, the shared bed's pour not included.
double carve_grain_steps(const Case& c, const EstimateOptions& opt);

// The directories of the cases a campaign database records as done ({} when
// there is no database yet).
std::vector<std::string> done_case_dirs(const std::filesystem::path& db);

// How fast the cases a database records as done ran here: their wall time
// per grain-step of their maximum travel (the sweep's ETA rate). Runs that
// stopped early at a target error are in it, so it forecasts what is left
// better than the bounds do, once cases like the ones left have run.
struct Pace {
  int cases = 0;
  double wall_seconds = 0, grain_steps = 0;
};
Pace measured_pace(const std::filesystem::path& db);

// The per-series table and the totals, as `--estimate` prints them; with a
// pace of some cases, also the hours left at that pace.
void print_estimate(std::ostream& out, const Campaign& cp, const std::vector<std::string>& done_dirs,
                    const EstimateOptions& opt, const Pace& pace = {});

}  // namespace dragdem::campaign

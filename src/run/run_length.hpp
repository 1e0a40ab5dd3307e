#pragma once
// Run length by target error: a drag run stops where its statistics are good
// enough, not where a fixed travel put it.
//
// intruder.travel is the maximum distance. With intruder.target_error > 0 the
// run is checked every intruder.check_travel of travel (rounded to a whole
// number of statistics points, so a check always sees complete points) and
// stops at the first check, at or after intruder.min_travel, where
//   - a steady state is found (analysis::steady_window: MSER plus the drift
//     test), and
//   - the standard errors of F_D and of N (analysis::sequence_estimate),
//     relative to their means, are at most target_error, and each is reliable
//     (at least 50 effectively independent samples: a shorter series
//     underestimates its own correlation time, and its error cannot be
//     trusted to stop on).
// The checks read only the recorder's coarse-grained series, which is
// bit-identical for any thread count and restored exactly on resume, and the
// check steps are multiples of a fixed step count from the run's start: the
// stop falls on the same step for every thread count and after any resume.
#include <cstdint>
#include <string>

#include "analysis/steady_window.hpp"
#include "config/config.hpp"
#include "config/time_step.hpp"
#include "nlohmann/json.hpp"

namespace dragdem::run {

enum class StopReason {
  TargetReached,  // the errors met the target at a check
  MaxTravel,      // intruder.travel was reached (always the case with target_error = 0)
  Interrupted,    // SIGINT / SIGTERM: resumable
  Failed,         // the simulation failed
};
std::string to_string(StopReason r);

struct RunLength {
  double target_error = 0;        // 0: run the full travel
  std::int64_t min_steps = 0;     // no stop before this many steps of the drag
  std::int64_t check_steps = 0;   // a check every this many steps (0: no checks)
};

// The schedule for a run sampled every steps_per_sample steps and averaged
// stats_bin samples to a statistics point, at velocity v and time step dt.
RunLength run_length(const config::IntruderSection& in, double dt, std::int64_t steps_per_sample, int stats_bin);

// What one check found.
struct CheckResult {
  bool stop = false;
  double rel_error_drag = 0, rel_error_contacts = 0;  // standard error / |mean| (infinity when the mean is 0)
  std::string reason;                                 // why not, when it does not stop
};
CheckResult check(const analysis::SteadyWindow& w, double target_error);

// Relative standard error, infinity for a zero mean with a non-zero error.
double relative_error(const analysis::Estimate& e);

// Refuses (dragdem::Error naming the keys) a drag whose step count is below
// one or above config::kMaxSteps, whose dt cannot resolve a contact, or whose
// samples are too few for any statistics: checked before a bed is poured or
// anything is written.
void check_run_length(const config::Config& c, const config::TimeStep& ts);

}  // namespace dragdem::run

#include "run/run_length.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "fmt/format.h"

namespace dragdem::run {

std::string to_string(StopReason r) {
  switch (r) {
    case StopReason::TargetReached: return "target_error";
    case StopReason::MaxTravel: return "max_travel";
    case StopReason::Interrupted: return "interrupted";
    case StopReason::Failed: return "failed";
  }
  return "?";
}

RunLength run_length(const config::IntruderSection& in, double dt, std::int64_t steps_per_sample, int stats_bin) {
  RunLength r;
  if (!(in.target_error > 0)) return r;
  r.target_error = in.target_error;
  const double steps_per_d = 1.0 / (in.velocity * dt);
  r.min_steps = static_cast<std::int64_t>(std::ceil(in.min_travel * steps_per_d - 1e-9));
  const std::int64_t point = steps_per_sample * stats_bin;
  const auto points = std::max<std::int64_t>(1, std::llround(in.check_travel * steps_per_d / static_cast<double>(point)));
  r.check_steps = points * point;
  return r;
}

double relative_error(const analysis::Estimate& e) {
  if (e.mean != 0) return e.std_error / std::fabs(e.mean);
  return e.std_error == 0 ? 0.0 : std::numeric_limits<double>::infinity();
}

CheckResult check(const analysis::SteadyWindow& w, double target_error) {
  CheckResult c;
  c.rel_error_drag = relative_error(w.drag);
  c.rel_error_contacts = relative_error(w.contacts);
  if (!w.reached) {
    c.reason = "no steady state yet";
  } else if (!w.drag.reliable || !w.contacts.reliable) {
    c.reason = "too few effective samples for a reliable error yet";
  } else if (c.rel_error_drag > target_error || c.rel_error_contacts > target_error) {
    c.reason = fmt::format("relative errors F_D {:.3g}, N {:.3g} above the target {:.3g}", c.rel_error_drag,
                           c.rel_error_contacts, target_error);
  } else {
    c.stop = true;
  }
  return c;
}

void check_run_length(const config::Config& c, const config::TimeStep& ts) {
  const auto& in = c.intruder;
  const double steps = in.travel / in.velocity / ts.dt;
  const std::string how = fmt::format("intruder.travel = {} at intruder.velocity = {} with dt = {:.4g} ({})", in.travel,
                                      in.velocity, ts.dt, ts.source);
  if (!(steps >= 1))
    throw Error(fmt::format("{}: {} is {:.3g} steps, less than one: nothing would run", c.source, how, steps));
  if (c.time.dt > 0 && c.time.dt > ts.contact_time / config::kMinContactSteps)
    throw Error(fmt::format("{}: time.dt = {} is longer than 1/{} of the Hertz contact time t_c = {:.4g} (at impact "
                            "speed {:.3g}): contacts could not be resolved and the run would blow up; use time.dt <= "
                            "{:.3g}, or leave it unset for t_c / time.contact_steps",
                            c.source, c.time.dt, config::kMinContactSteps, ts.contact_time, ts.impact_speed,
                            ts.contact_time / config::kMinContactSteps));
  if (steps > config::kMaxSteps)
    throw Error(fmt::format("{}: {} is {:.3g} steps, more than the {:.0e} a run may take; check time.dt, "
                            "material.density, material.kn and intruder.travel",
                            c.source, how, steps, config::kMaxSteps));
  if (steps / static_cast<double>(ts.steps_per_sample) < analysis::kMinSteadyPoints * c.output.stats_bin)
    throw Error(fmt::format("{}: output.sample_interval = {} with output.stats_bin = {} gives {:.3g} samples over {}: "
                            "fewer than the {} a steady state needs; shorten output.sample_interval or lengthen the run",
                            c.source, c.output.sample_interval, c.output.stats_bin,
                            std::floor(steps / static_cast<double>(ts.steps_per_sample)), how,
                            analysis::kMinSteadyPoints * c.output.stats_bin));
}

}  // namespace dragdem::run

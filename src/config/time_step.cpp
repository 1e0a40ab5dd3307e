#include "config/time_step.hpp"

#include <algorithm>
#include <cmath>

#include "contact/contact_time.hpp"
#include "core/particles.hpp"
#include "fmt/format.h"

namespace dragdem::config {

TimeStep choose_time_step(const Config& c, double impact_speed) {
  TimeStep ts;
  ts.impact_speed = impact_speed;
  double dt = c.time.dt;
  {
    const double rho = c.material.density, kn = c.material.contact.kn;
    const double rmin = 0.5 * c.bed.diameter_min, rmax = 0.5 * c.bed.diameter_max;
    const double rs = 0.5 * c.intruder.surface_diameter;
    // The shortest contacts: two of the smallest grains, or the heaviest
    // grain on the (infinitely massive) intruder or wall.
    const double t_gg = contact::hertz_contact_time(0.5 * disc_mass(rmin, rho), 0.5 * rmin, kn, impact_speed);
    // An exact intruder's flat faces are an infinite radius: R_eff is the grain's own.
    const double r_gi = c.intruder.surface == body::SurfaceKind::Exact ? rmax : rmax * rs / (rmax + rs);
    const double t_gi = contact::hertz_contact_time(disc_mass(rmax, rho), r_gi, kn, impact_speed);
    ts.contact_time = std::min(t_gg, t_gi);
  }
  if (dt <= 0) dt = ts.contact_time / c.time.contact_steps;
  // Every key the time step comes from is named, so that a refusal built on
  // it tells the user what to change.
  const std::string keys = c.time.dt > 0 ? "set as time.dt"
                                         : fmt::format("= t_c / {} with the Hertz contact time t_c = {:.4g} at impact "
                                                       "speed {:.3g}, from material.kn, material.density, "
                                                       "bed.diameter_min and bed.diameter_max",
                                                       c.time.contact_steps, ts.contact_time, impact_speed);
  const double per_sample = std::ceil(c.output.sample_interval / dt - 1e-9);
  if (!(per_sample <= kMaxSteps)) {
    // Absurd (check_run_length refuses it), but the cast must not overflow.
    ts.steps_per_sample = static_cast<std::int64_t>(kMaxSteps);
    ts.dt = dt;
  } else {
    ts.steps_per_sample = std::max<std::int64_t>(1, static_cast<std::int64_t>(per_sample));
    ts.dt = c.output.sample_interval / static_cast<double>(ts.steps_per_sample);
  }
  const bool shortened = c.time.dt <= 0 && ts.steps_per_sample == 1 && ts.dt < dt * (1 - 1e-12);
  ts.source = fmt::format("dt = {:.6g} {}{}", dt, keys,
                          shortened ? fmt::format("; shortened to output.sample_interval = {}", c.output.sample_interval)
                                    : "");
  if (c.time.dt > 0 && ts.dt != c.time.dt) {
    // Respect the user's dt; sample at the nearest whole number of steps.
    ts.dt = c.time.dt;
    ts.steps_per_sample = std::max<std::int64_t>(1, std::llround(c.output.sample_interval / c.time.dt));
  }
  return ts;
}

}  // namespace dragdem::config

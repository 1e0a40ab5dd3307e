#pragma once
// The time step a configuration asks for: set in [time], or a fraction of the
// Hertz contact time of the shortest contacts at the impact speed, adjusted
// so that the sampling interval is a whole number of steps. The run, the
// campaign's estimates, the LAMMPS export and the benchmark all use it.
#include <cstdint>
#include <string>

#include "config/config.hpp"

namespace dragdem::config {

struct TimeStep {
  double dt = 0;
  double contact_time = 0;  // t_c at impact_speed (computed also when dt was set by the user)
  double impact_speed = 0;
  std::int64_t steps_per_sample = 1;
  std::string source;  // how dt was chosen, naming the keys it comes from, for messages and the summary
};
// dt from [time] (or from the Hertz contact time of the smallest grains, or
// of the heaviest grain against the intruder), adjusted down so the sampling
// interval is a whole number of steps.
TimeStep choose_time_step(const Config& c, double impact_speed);

// The most steps one run may take (1e10: some 40 days of a 6500-grain bed on
// two cores); a longer one is a mistake in dt, density, stiffness or travel.
inline constexpr double kMaxSteps = 1e10;
// A time step longer than t_c / 5 cannot resolve a contact (time.contact_steps
// itself may not go below 5).
inline constexpr double kMinContactSteps = 5;

}  // namespace dragdem::config

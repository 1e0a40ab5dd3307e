#pragma once
// Is the bed carried along by the intruder? In a box periodic in x, only the
// layer at the intruder's level holds the grains above it back against the
// drag (a shear stress of F_D / W); where that layer gives way the overburden
// slides with the intruder and the drag measured is partly the layer's
// strength (results/study/README.md, "The bed moves with the intruder").
#include <cstddef>

#include "core/particles.hpp"

namespace dragdem::observe {

struct BedDrift {
  double over_vx = 0;     // mean vx of the grains more than `clear` above the intruder's centre
  double base_vx = 0;     // mean vx of the grains above `wall` and more than `clear` below it
  std::size_t over = 0;   // how many grains each mean is over
  std::size_t base = 0;
};

// The grains' current positions and velocities, summed in id order so that
// the result does not depend on how the store is sorted (threads, resumes).
// The overburden starts this far above the intruder's centre, the base as far
// below it and above `wall`.
inline constexpr double kOverburdenClear = 10.0;
inline constexpr double kBaseAboveWall = 5.0;
BedDrift measure_bed_drift(const Particles& p, double y_centre, double clear = kOverburdenClear,
                           double wall = kBaseAboveWall);

// Past this share of the intruder's speed the summary says the bed is carried.
inline constexpr double kCarriedShare = 0.1;

}  // namespace dragdem::observe

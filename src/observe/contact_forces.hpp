#pragma once
// The contact network of the current step (force chains): every touching
// pair with the force the engine's last force pass gave it, read from the
// neighbour list, never recomputed (so the forces on a grain sum to its net
// contact force exactly as the engine summed them, up to summation order).
#include <cstdint>
#include <vector>

#include "engine/engine.hpp"

namespace dragdem::observe {

struct ContactForce {
  std::uint32_t id_i = 0, id_j = 0;  // stable particle ids; the force below acts on i
  double xi = 0, yi = 0;             // i's centre
  double xj = 0, yj = 0;             // j's centre, the periodic image nearest i (x may leave the box);
                                     // for an exact intruder, j is the body: its centre and anchor id
  double px = 0, py = 0;             // contact point: on the line of centres, mid-overlap
  double nx = 0, ny = 0;             // unit normal from i to j
  double fx = 0, fy = 0;             // force on i from j (on j: the negative)
  double fn = 0;                     // normal force, > 0 when compressive (-F.n)
  double ft = 0;                     // tangential force F.t, t = (-ny, nx)
  double overlap = 0;                // r_i + r_j - |x_j - x_i|
};

// A rectangle of the body's frame (x relative to `centre`, nearest periodic
// image in a box of width `box_width`, 0: not periodic).
struct ContactWindow {
  Vec2 centre;
  double box_width = 0;
  double x_lo = 0, x_hi = 0, y_lo = 0, y_hi = 0;
  bool contains(double x, double y) const;
};

// Every touching pair; with `near`, only those whose i lies in it (the
// coarse-graining's reach: a paper-scale bed has 10^5 contacts, its grid a
// few thousand, and copying them all was most of a field sample's cost).
std::vector<ContactForce> contact_forces(const engine::Engine& e, const ContactWindow* near = nullptr);

}  // namespace dragdem::observe

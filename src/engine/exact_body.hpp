#pragma once
// The `exact` intruder in the engine: grains against the smooth outline of body/exact_outline.hpp
// instead of against surface disks. In the particle store the body is one kinematic anchor disk
// at its centroid (Role::Intruder, too small to touch anything), so the kinematic motion, the
// checkpoints and the probe's force sums work as for a particle-built intruder; the contacts
// live here.
//
// Each grain touches the convex outline at most once. The contact is the one law of
// contact/hertz_history.hpp (HertzHistory::evaluate_surface) at the closest outline point, with
// m_eff = the grain's mass and a tangential history per grain, keyed by the grain's stable id:
// it survives neighbour rebuilds and storage re-sorts, is kept while the contact slides from an
// edge onto a corner, and is zeroed at any evaluation that finds the grain apart.
#include <cstdint>
#include <optional>
#include <vector>

#include "body/exact_outline.hpp"
#include "contact/hertz_history.hpp"
#include "core/particles.hpp"
#include "core/vec2.hpp"
#include "neighbor/verlet_list.hpp"

namespace dragdem::engine {

// One grain's state as the contact sees it, relative to the body.
struct SurfaceGrain {
  Vec2 rel;         // grain centre minus body centre (nearest periodic image)
  Vec2 vrel;        // grain velocity minus body velocity
  double radius = 0.5;
  double omega = 0;
  double mass = 0;  // m_eff: the body is infinitely massive
};

struct SurfaceContact {
  bool touching = false;
  body::OutlinePoint at;  // closest outline point (relative to the body centre), normal, distance
  double overlap = 0;     // radius - signed distance
  double r_eff = 0;       // the Hertz radius used
  contact::PairForce force;  // on the grain; the grain's torque changes by -radius * force.tor
};

// The Hertz radius of a grain of radius r on the outline at `at`: the outline's curvature is
// averaged over the contact patch (half-width sqrt(r overlap), the Hertz patch on a flat face,
// an upper bound elsewhere) and combined with the grain's, 1/R_eff = 1/r + kappa. On a flat edge
// that is r; on a corner or an ellipse r R / (r + R). The averaging keeps the normal force
// continuous where a flat edge meets a rounded corner (their curvatures jump from 0 to 1/rc).
double surface_hertz_radius(const body::ExactOutline& o, const body::OutlinePoint& at, double r, double overlap);

// The contact of one grain with the outline (no side effects but the history `s`, which the
// caller zeroes when the result is not touching).
SurfaceContact surface_contact(const contact::HertzHistory& law, const body::ExactOutline& o, const SurfaceGrain& g,
                               contact::Shear& s, bool update_history);

// A touching contact of the current step, for the probe and outputs.
struct BodyContact {
  std::uint32_t slot = 0;  // the grain's storage slot
  Vec2 point;              // contact point on the outline, relative to the body centre
  Vec2 normal;             // outward unit normal there
  double overlap = 0;
  contact::PairForce force;  // on the grain (the body receives the negative)
};

class ExactBody {
 public:
  ExactBody(body::ExactOutline outline, std::uint32_t anchor_id, std::size_t particles);

  const body::ExactOutline& outline() const { return outline_; }
  std::uint32_t anchor_id() const { return anchor_id_; }

  // After a neighbour build, from the positions of that build: the grains within radius + skin
  // of the outline, found in the cells its bounding box covers. Until the next build no disk
  // moves more than skin / 2, so no other grain can reach the body.
  void find_candidates(const Particles& ps, const neighbor::NeighborBuilder& cells, double skin, double box_width);

  // The contacts of the current positions and velocities (contacts()), histories updated;
  // nothing is written to `ps`. Returns the slot of a grain overlapping by more than
  // limit * its radius, if any.
  std::optional<std::uint32_t> evaluate(const Particles& ps, const contact::HertzHistory& law, double box_width,
                                        bool update_history, double limit);
  // Adds every contact's force and torque to its grain, and their sum (force and torque about
  // the centre) to the anchor disk, whose forces the pair pass has set.
  void add_forces(Particles& ps) const;
  // Both, for tests and tools.
  std::optional<std::uint32_t> apply(Particles& ps, const contact::HertzHistory& law, double box_width,
                                     bool update_history, double limit) {
    const auto worst = evaluate(ps, law, box_width, update_history, limit);
    add_forces(ps);
    return worst;
  }

  const std::vector<BodyContact>& contacts() const { return contacts_; }
  const std::vector<std::uint32_t>& candidates() const { return candidates_; }
  // The history of a grain (by stable id), zero when it does not touch.
  contact::Shear history(std::uint32_t grain_id) const { return shear_[grain_id]; }

  // Checkpoints: the touching contacts as HistoryCarry entries keyed by the (grain, anchor) id
  // pair, with the shear of the lower id relative to the higher; and back.
  std::vector<neighbor::HistoryCarry::Saved> saved() const;
  bool owns(const neighbor::HistoryCarry::Saved& c) const;
  void restore(const std::vector<neighbor::HistoryCarry::Saved>& saved);

 private:
  body::ExactOutline outline_;
  std::uint32_t anchor_id_;
  std::vector<std::uint32_t> candidates_;  // grain slots, in storage order
  std::vector<contact::Shear> shear_;      // by grain id
  std::vector<std::uint8_t> touch_;        // by grain id
  std::vector<BodyContact> contacts_;
  std::vector<std::uint32_t> scratch_;
};

}  // namespace dragdem::engine

#include "engine/exact_body.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "fmt/format.h"

namespace dragdem::engine {
namespace {

// x distance to the nearest periodic image.
double periodic_dx(double dx, double box_width) { return dx - box_width * std::round(dx / box_width); }

}  // namespace

double surface_hertz_radius(const body::ExactOutline& o, const body::OutlinePoint& at, double r, double overlap) {
  const double kappa = o.mean_curvature(at, std::sqrt(r * overlap));
  return r / (1.0 + r * kappa);
}

SurfaceContact surface_contact(const contact::HertzHistory& law, const body::ExactOutline& o, const SurfaceGrain& g,
                               contact::Shear& s, bool update_history) {
  SurfaceContact c;
  c.at = o.closest(g.rel);
  c.overlap = g.radius - c.at.distance;
  // Strictly positive, as the disk pairs' rsq < radsum^2 (a NaN counts as touching and fails later).
  c.touching = !(c.overlap <= 0.0);
  if (!c.touching) return c;
  c.r_eff = surface_hertz_radius(o, c.at, g.radius, c.overlap);
  c.force = law.evaluate_surface(c.at.normal.x, c.at.normal.y, c.overlap, c.r_eff, g.vrel.x, g.vrel.y, g.radius,
                                 g.omega, g.mass, s, update_history);
  return c;
}

ExactBody::ExactBody(body::ExactOutline outline, std::uint32_t anchor_id, std::size_t particles)
    : outline_(std::move(outline)), anchor_id_(anchor_id), shear_(particles), touch_(particles, 0) {}

void ExactBody::find_candidates(const Particles& ps, const neighbor::NeighborBuilder& cells, double skin,
                                double box_width) {
  const std::uint32_t a = ps.index_of_id(anchor_id_);
  // The grid's largest radius bounds every grain's reach.
  const double reach = cells.params().max_radius + skin;
  const body::Box2 b = outline_.bounds();
  const double cx = ps.x[a], cy = ps.y[a];
  scratch_.clear();
  cells.slots_in_box(cx + b.xmin - reach, cx + b.xmax + reach, cy + b.ymin - reach, cy + b.ymax + reach, scratch_);
  candidates_.clear();
  for (const std::uint32_t i : scratch_) {
    if (!is_mobile(ps.role[i])) continue;
    const Vec2 rel{periodic_dx(ps.x[i] - cx, box_width), ps.y[i] - cy};
    if (outline_.signed_distance(rel) < ps.radius[i] + skin) candidates_.push_back(i);
  }
  // Storage order, whatever the cell walk: the body's force sum runs in one fixed order, the
  // same after a resume.
  std::sort(candidates_.begin(), candidates_.end());
}

std::optional<std::uint32_t> ExactBody::evaluate(const Particles& ps, const contact::HertzHistory& law,
                                                 double box_width, bool update_history, double limit) {
  const std::uint32_t a = ps.index_of_id(anchor_id_);
  const double cx = ps.x[a], cy = ps.y[a], vx = ps.vx[a], vy = ps.vy[a];
  contacts_.clear();
  std::optional<std::uint32_t> worst;
  for (const std::uint32_t i : candidates_) {
    const std::uint32_t id = ps.id[i];
    const SurfaceGrain g{{periodic_dx(ps.x[i] - cx, box_width), ps.y[i] - cy},
                         {ps.vx[i] - vx, ps.vy[i] - vy}, ps.radius[i], ps.omega[i], ps.mass[i]};
    const SurfaceContact c = surface_contact(law, outline_, g, shear_[id], update_history);
    if (!c.touching) {
      shear_[id] = {};
      touch_[id] = 0;
      continue;
    }
    touch_[id] = 1;
    contacts_.push_back({i, c.at.point, c.at.normal, c.overlap, c.force});
    if (!(c.overlap <= limit * ps.radius[i]) && !worst) worst = i;
  }
  return worst;
}

void ExactBody::add_forces(Particles& ps) const {
  double fx = 0, fy = 0, tq = 0;
  for (const auto& c : contacts_) {
    const std::uint32_t i = c.slot;
    ps.fx[i] += c.force.fx;
    ps.fy[i] += c.force.fy;
    ps.torque[i] -= ps.radius[i] * c.force.tor;
    fx -= c.force.fx;
    fy -= c.force.fy;
    // The grain pushes the body with -F at the contact point.
    tq -= c.point.x * c.force.fy - c.point.y * c.force.fx;
  }
  const std::uint32_t a = ps.index_of_id(anchor_id_);
  ps.fx[a] += fx;
  ps.fy[a] += fy;
  ps.torque[a] += tq;
}

std::vector<neighbor::HistoryCarry::Saved> ExactBody::saved() const {
  std::vector<neighbor::HistoryCarry::Saved> out;
  for (std::uint32_t id = 0; id < touch_.size(); ++id) {
    if (!touch_[id]) continue;
    const contact::Shear s = shear_[id];
    // HistoryCarry's convention: the shear of the lower id relative to the higher.
    const contact::Shear lo = id < anchor_id_ ? s : contact::Shear{-s.x, -s.y};
    out.push_back({neighbor::HistoryCarry::key(id, anchor_id_), lo});
  }
  return out;
}

bool ExactBody::owns(const neighbor::HistoryCarry::Saved& c) const {
  return (c.key >> 32) == anchor_id_ || (c.key & 0xffffffffu) == anchor_id_;
}

void ExactBody::restore(const std::vector<neighbor::HistoryCarry::Saved>& saved) {
  std::fill(shear_.begin(), shear_.end(), contact::Shear{});
  std::fill(touch_.begin(), touch_.end(), 0);
  for (const auto& c : saved) {
    if (!owns(c)) continue;
    const auto lo = static_cast<std::uint32_t>(c.key >> 32), hi = static_cast<std::uint32_t>(c.key & 0xffffffffu);
    const std::uint32_t id = lo == anchor_id_ ? hi : lo;
    if (id >= shear_.size())
      throw Error(fmt::format("exact body history: grain id {} is beyond the {} particles", id, shear_.size()));
    shear_[id] = id < anchor_id_ ? c.s : contact::Shear{-c.s.x, -c.s.y};
    touch_[id] = 1;
  }
}

}  // namespace dragdem::engine

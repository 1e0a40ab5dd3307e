// An intruder placed into a bed poured without it (issue 32): the LAMMPS
// user's `delete_atoms overlap` on the body's region, done on the settled
// bed so that one pour serves every shape and depth.
#include <cmath>
#include <functional>
#include <memory>

#include "body/exact_outline.hpp"
#include "core/error.hpp"
#include "fmt/format.h"
#include "scene/scene.hpp"

namespace dragdem::scene {
namespace {

ParticleInit init_of(const Particles& ps, std::size_t k) {
  ParticleInit p;
  p.x = ps.x[k];
  p.y = ps.y[k];
  p.vx = ps.vx[k];
  p.vy = ps.vy[k];
  p.omega = ps.omega[k];
  p.radius = ps.radius[k];
  p.mass = ps.mass[k];
  p.role = ps.role[k];
  return p;
}

// The distance from a point (relative to the body's centre) to the surface
// grains touch: the nominal outline, which a particle body's surface disks
// touch from inside, or the exact outline.
std::function<double(Vec2)> body_distance(const Placement& place) {
  if (place.surface == body::SurfaceKind::Exact) {
    auto outline = std::make_shared<body::ExactOutline>(body::ExactOutline::of(place.shape, place.corner_radius));
    return [outline](Vec2 p) { return outline->signed_distance(p); };
  }
  return [shape = place.shape](Vec2 p) { return body::signed_distance(shape, p); };
}

}  // namespace

Carved insert_intruder(const Particles& bed, const BedParams& params, const Placement& place, double surface) {
  if (bed.count(Role::Intruder) > 0)
    throw Error("insert_intruder: the bed already holds an intruder (it must be poured without one)");
  Carved out;
  Scene& sc = out.scene;
  sc.expected_surface = surface;
  // Walls first, then the intruder, then the grains, each in the bed's id order.
  for (std::uint32_t id = 0; id < bed.size(); ++id) {
    const std::size_t k = bed.index_of_id(id);
    if (bed.role[k] != Role::Wall) continue;
    sc.particles.add(init_of(bed, k), params.density);
    out.old_id.push_back(id);
  }
  place_intruder(sc, params, place);
  out.old_id.resize(sc.particles.size(), kNoId);
  const auto distance = body_distance(place);
  const Vec2 c = sc.intruder.centre;
  for (std::uint32_t id = 0; id < bed.size(); ++id) {
    const std::size_t k = bed.index_of_id(id);
    if (bed.role[k] != Role::Grain) continue;
    double dx = bed.x[k] - c.x;
    dx -= params.width * std::round(dx / params.width);  // the nearest periodic image
    if (distance({dx, bed.y[k] - c.y}) < bed.radius[k]) {
      ++out.removed;
      continue;
    }
    sc.particles.add(init_of(bed, k), params.density);
    out.old_id.push_back(id);
  }
  return out;
}

}  // namespace dragdem::scene

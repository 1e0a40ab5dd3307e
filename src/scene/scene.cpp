#include "scene/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.hpp"
#include "core/random.hpp"
#include "fmt/format.h"

namespace dragdem::scene {
namespace {

std::string kind_of(body::ShapeKind k) { return body::kind_name(k); }

body::ShapeKind kind_from(const std::string& s) {
  for (auto k : {body::ShapeKind::Square, body::ShapeKind::Rectangle, body::ShapeKind::Disk,
                 body::ShapeKind::Ellipse, body::ShapeKind::Triangle})
    if (body::kind_name(k) == s) return k;
  throw Error("unknown shape kind '" + s + "' in checkpoint metadata");
}

// The radius of an exact body's anchor disk (see pour).
constexpr double kAnchorRadius = 1e-3;

void add_wall(Particles& ps, const BedParams& bed) {
  const auto n = std::max<long>(1, std::lround(bed.width / bed.wall_diameter));
  const double spacing = bed.width / static_cast<double>(n);
  for (long k = 0; k < n; ++k) {
    ParticleInit p;
    p.x = (static_cast<double>(k) + 0.5) * spacing;
    p.y = 0.5 * bed.wall_diameter;
    p.radius = 0.5 * bed.wall_diameter;
    p.role = Role::Wall;
    ps.add(p, bed.density);
  }
}

double grain_diameter(const BedParams& bed, std::uint64_t i) {
  return bed.diameter_min + (bed.diameter_max - bed.diameter_min) * uniform01(bed.seed, Stream::Diameter, i);
}

}  // namespace

nlohmann::json to_json(const Intruder& in) {
  nlohmann::json j;
  j["shape"] = {{"id", in.shape.id}, {"kind", kind_of(in.shape.kind)}, {"length_x", in.shape.length_x},
                {"length_y", in.shape.length_y}, {"vertex_forward", in.shape.vertex_forward}};
  j["surface_diameter"] = in.surface_diameter;
  // Only exact bodies say so: particle-built beds keep their metadata as before.
  if (in.surface != body::SurfaceKind::Particles) {
    j["surface"] = body::surface_name(in.surface);
    j["corner_radius"] = in.corner_radius;
  }
  j["centre"] = {in.centre.x, in.centre.y};
  j["disk_ids"] = in.disk_ids;
  std::vector<double> off;
  for (auto o : in.offsets) off.insert(off.end(), {o.x, o.y});
  j["offsets"] = off;
  return j;
}

Intruder intruder_from_json(const nlohmann::json& j) {
  Intruder in;
  const auto& s = j.at("shape");
  in.shape.id = s.at("id").get<std::string>();
  in.shape.kind = kind_from(s.at("kind").get<std::string>());
  in.shape.length_x = s.at("length_x").get<double>();
  in.shape.length_y = s.at("length_y").get<double>();
  in.shape.vertex_forward = s.at("vertex_forward").get<bool>();
  in.surface_diameter = j.at("surface_diameter").get<double>();
  in.surface = body::surface_from_name(j.value("surface", std::string("particles")), "intruder metadata");
  in.corner_radius = j.value("corner_radius", body::kDefaultCornerRadius);
  in.centre = {j.at("centre").at(0).get<double>(), j.at("centre").at(1).get<double>()};
  in.disk_ids = j.at("disk_ids").get<std::vector<std::uint32_t>>();
  const auto off = j.at("offsets").get<std::vector<double>>();
  if (off.size() != 2 * in.disk_ids.size()) throw Error("intruder metadata: offsets do not match disk ids");
  for (std::size_t k = 0; k < in.disk_ids.size(); ++k) in.offsets.push_back({off[2 * k], off[2 * k + 1]});
  return in;
}

double predicted_surface(const BedParams& bed, const std::optional<body::ShapeSpec>& shape) {
  double grain_area = 0;
  for (int i = 0; i < bed.grains; ++i) {
    const double d = grain_diameter(bed, static_cast<std::uint64_t>(i));
    grain_area += std::numbers::pi * 0.25 * d * d;
  }
  return bed.wall_diameter + (grain_area + (shape ? body::area(*shape) : 0.0)) / (bed.width * bed.packing_fraction);
}

namespace {

// Refuses an intruder (its bounding box `env` about its centre) that would
// touch the wall, sit above the bed or not fit in the box.
void check_placement(const Scene& sc, const BedParams& bed, const Placement& place, const body::Box2& env) {
  const Intruder& in = sc.intruder;
  const std::string where = place.y ? fmt::format("intruder.y = {}", *place.y)
                                    : fmt::format("intruder.depth = {}", place.depth);
  if (in.centre.y + env.ymin < bed.wall_diameter + bed.diameter_max)
    throw Error(fmt::format(
        "the intruder (bottom at y = {:.3g}) would touch the wall (top at y = {}): {} is too deep for a bed whose "
        "surface is expected at y = {:.3g}; use more grains (bed.grains) or a shallower intruder",
        in.centre.y + env.ymin, bed.wall_diameter, where, sc.expected_surface));
  // Above the bed, the grains would fall from the intruder's height at a
  // speed whose contact time makes settling take practically forever.
  if (in.centre.y > sc.expected_surface)
    throw Error(fmt::format("{} puts the intruder's centre at y = {:.3g}, above the bed's expected surface at y = {:.3g}: "
                            "a drag needs the intruder in the bed",
                            where, in.centre.y, sc.expected_surface));
  if (env.xmax - env.xmin > 0.5 * bed.width)
    throw Error(fmt::format("the intruder is {:.3g} d long but the box is only bed.width = {} d wide: use a box at "
                            "least twice the intruder's length",
                            env.xmax - env.xmin, bed.width));
}

void add_intruder_disk(Scene& sc, const BedParams& bed, Vec2 offset, double radius) {
  Intruder& in = sc.intruder;
  ParticleInit p;
  p.x = in.centre.x + offset.x;
  p.y = in.centre.y + offset.y;
  p.radius = radius;
  p.role = Role::Intruder;
  in.disk_ids.push_back(sc.particles.add(p, bed.density));
  in.offsets.push_back(offset);
}

}  // namespace

// The intruder: its surface disks, or for an exact outline its anchor, a
// kinematic disk at the centre that carries the motion, the checkpoint and
// the force sums, too small to touch a grain (they stay outside the outline).
void place_intruder(Scene& sc, const BedParams& bed, const Placement& place) {
  const bool exact = place.surface == body::SurfaceKind::Exact;
  body::SurfaceDisks disks;
  body::Box2 env{};
  if (exact) {
    env = body::ExactOutline::of(place.shape, place.corner_radius).bounds();
  } else {
    disks = body::build_surface_disks(place.shape, place.surface_diameter);
    env = body::envelope(disks);
  }
  Intruder& in = sc.intruder;
  in.shape = place.shape;
  in.surface = place.surface;
  in.corner_radius = place.corner_radius;
  in.surface_diameter = place.surface_diameter;
  in.centre = {place.x.value_or(default_start_x(bed.width)), place.y.value_or(sc.expected_surface - place.depth)};
  check_placement(sc, bed, place, env);
  if (exact) add_intruder_disk(sc, bed, {0.0, 0.0}, kAnchorRadius);
  for (const auto& c : disks.centres) add_intruder_disk(sc, bed, c, 0.5 * disks.diameter);
}

namespace {

// The pour lattice: columns across the box, rows rising from the wall, each
// site jittered; sites too near the intruder (when there is one) are skipped.
void pour_grains(Scene& sc, const BedParams& bed, const Placement* place) {
  const Intruder& in = sc.intruder;
  const double dmax = bed.diameter_max;
  const auto ncol = static_cast<long>(std::floor(bed.width / (1.05 * dmax)));
  if (ncol < 1)
    throw Error(fmt::format("bed.diameter_max = {} does not fit in the box: bed.width = {} must be at least 1.05 times "
                            "the largest grain",
                            dmax, bed.width));
  const double sx = bed.width / static_cast<double>(ncol), sy = bed.pour_spacing * dmax;
  const double jx = 0.45 * (sx - dmax), jy = 0.45 * (sy - dmax);
  std::uint64_t site = 0;
  for (int i = 0; i < bed.grains; ++site) {
    const auto row = static_cast<long>(site / static_cast<std::uint64_t>(ncol));
    const auto col = static_cast<long>(site % static_cast<std::uint64_t>(ncol));
    const double x = (static_cast<double>(col) + 0.5) * sx + jx * (2 * uniform01(bed.seed, Stream::PourJitterX, site) - 1);
    const double y = bed.wall_diameter + 0.5 * dmax + jy + 0.05 + static_cast<double>(row) * sy +
                     jy * (2 * uniform01(bed.seed, Stream::PourJitterY, site) - 1);
    // Keep grains clear of the intruder, across the periodic boundary too.
    if (place) {
      double dx = x - in.centre.x;
      dx -= bed.width * std::round(dx / bed.width);
      if (body::signed_distance(place->shape, {dx, y - in.centre.y}) < 0.5 * dmax + 0.05) continue;
    }
    ParticleInit p;
    p.x = std::clamp(x, 0.0, std::nextafter(bed.width, 0.0));
    p.y = y;
    p.radius = 0.5 * grain_diameter(bed, static_cast<std::uint64_t>(i));
    p.vx = 0.1 * (2 * uniform01(bed.seed, Stream::PourVelocity, site) - 1);
    p.role = Role::Grain;
    sc.particles.add(p, bed.density);
    ++i;
  }
}

}  // namespace

namespace {

void check_diameters(const BedParams& bed) {
  if (bed.diameter_min > bed.diameter_max || bed.diameter_min <= 0)
    throw Error(fmt::format("bed diameters [{}, {}]: expected 0 < diameter_min <= diameter_max", bed.diameter_min,
                            bed.diameter_max));
}

}  // namespace

Scene pour(const BedParams& bed, const Placement& place) {
  check_diameters(bed);
  Scene sc;
  add_wall(sc.particles, bed);
  sc.expected_surface = predicted_surface(bed, place.shape);
  place_intruder(sc, bed, place);
  pour_grains(sc, bed, &place);
  return sc;
}

Scene pour_without_intruder(const BedParams& bed) {
  check_diameters(bed);
  Scene sc;
  add_wall(sc.particles, bed);
  sc.expected_surface = predicted_surface(bed, std::nullopt);
  pour_grains(sc, bed, nullptr);
  return sc;
}

namespace {
// Area of a disk of radius r centred at 0 that lies below height u.
double area_below(double r, double u) {
  if (u <= -r) return 0;
  if (u >= r) return std::numbers::pi * r * r;
  const double t = u / r;
  return r * r * (std::asin(t) + t * std::sqrt(1 - t * t) + 0.5 * std::numbers::pi);
}
}  // namespace

Surface free_surface(const Particles& ps, double width, double bin) {
  double top = 0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.role[i] == Role::Grain) top = std::max(top, ps.y[i] + ps.radius[i]);
  const auto nb = static_cast<std::size_t>(std::ceil(top / bin)) + 1;
  std::vector<double> phi(nb, 0.0);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.role[i] != Role::Grain) continue;
    const double r = ps.radius[i], y = ps.y[i];
    const auto b0 = static_cast<std::size_t>(std::max(0.0, std::floor((y - r) / bin)));
    const auto b1 = std::min(nb - 1, static_cast<std::size_t>(std::floor((y + r) / bin)));
    for (std::size_t b = b0; b <= b1; ++b)
      phi[b] += area_below(r, static_cast<double>(b + 1) * bin - y) - area_below(r, static_cast<double>(b) * bin - y);
  }
  for (double& p : phi) p /= width * bin;
  Surface s;
  // Bulk: the median over 20%..60% of the bed height (robust to the
  // intruder's hole) of the profile smoothed over 2 d, so that the layering
  // of grains near a flat wall does not bias it.
  const auto w = static_cast<std::size_t>(std::max(1.0, std::round(2.0 / bin)));
  std::vector<double> bulk;
  for (std::size_t b = nb / 5; b + w <= 3 * nb / 5; ++b) {
    double m = 0;
    for (std::size_t k = 0; k < w; ++k) m += phi[b + k];
    bulk.push_back(m / static_cast<double>(w));
  }
  if (bulk.empty()) return s;
  std::nth_element(bulk.begin(), bulk.begin() + static_cast<long>(bulk.size() / 2), bulk.end());
  s.bulk_packing = bulk[bulk.size() / 2];
  const double half = 0.5 * s.bulk_packing;
  for (std::size_t b = nb - 1; b > 0; --b) {
    if (phi[b - 1] >= half && phi[b] < half) {
      const double yc0 = (static_cast<double>(b) - 0.5) * bin, yc1 = yc0 + bin;
      s.height = yc0 + (phi[b - 1] - half) / (phi[b - 1] - phi[b]) * (yc1 - yc0);
      return s;
    }
  }
  return s;
}

namespace {

void damp_grains(engine::Engine& e, double factor) {
  Particles& ps = e.mutable_particles();
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.role[i] == Role::Grain) {
      ps.vx[i] *= factor;
      ps.vy[i] *= factor;
      ps.omega[i] *= factor;
    }
}

}  // namespace

SettleResult settle(engine::Engine& e, const SettleParams& p, const SettleHooks& hooks) {
  const Particles& ps = e.particles();
  const double grains = static_cast<double>(std::max<std::size_t>(1, ps.count(Role::Grain)));
  auto mean_height = [&] {
    double s = 0;
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (ps.role[i] == Role::Grain) s += ps.y[i];
    return s / grains;
  };
  const auto steps = std::max<std::int64_t>(1, std::llround(p.check_interval / e.params().dt));
  // A window of more steps than an int64 holds (settle_window = 1e30, say)
  // would overflow llround; it means "never settled", as the largest count does.
  const double window = p.window / e.params().dt;
  const auto window_steps = window < 9e18 ? std::llround(window) : std::numeric_limits<std::int64_t>::max();
  const double damp_factor = std::exp(-p.damping * e.params().dt);
  SettleResult r;
  r.state = hooks.resume.value_or(SettleState{mean_height(), std::nullopt});
  r.time = e.time();
  // The time limit is looked at on check steps only, as the checks come.
  while (e.step_count() % steps != 0 || e.time() < p.max_time) {
    if (hooks.stop && hooks.stop()) {
      r.outcome = SettleOutcome::Stopped;
      r.time = e.time();
      return r;
    }
    e.step();
    if (p.damping > 0 && e.time() > p.damping_from && e.time() <= p.damping_until) damp_grains(e, damp_factor);
    if (e.step_count() % steps != 0) continue;
    r.time = e.time();
    r.ke_per_grain = e.kinetic_energy() / grains;
    const double h = mean_height();
    auto& quiet = r.state.quiet_since;
    const bool still = std::fabs(h - r.state.last_height) < p.height_change;
    r.state.last_height = h;
    // While damped the bed is held, not at rest: no check passes before the damping ends.
    const bool damped = p.damping > 0 && r.time <= p.damping_until;
    if (damped || !(r.ke_per_grain < p.ke_per_grain && still)) quiet.reset();
    else if (!quiet) quiet = e.step_count();
    if (quiet && e.step_count() - *quiet >= window_steps) {
      r.outcome = SettleOutcome::Settled;
      return r;
    }
    if (hooks.at_check) hooks.at_check(r);
  }
  r.outcome = SettleOutcome::TimeUp;
  return r;
}

Scene from_lammps(const io::LammpsData& data, const TypeRoles& roles, const std::string& file) {
  auto has = [](const std::vector<int>& v, int t) { return std::find(v.begin(), v.end(), t) != v.end(); };
  for (const auto& [list, option] : {std::pair{&roles.grain, "--grain-types"}, std::pair{&roles.wall, "--wall-types"},
                                     std::pair{&roles.intruder, "--intruder-types"}})
    for (int t : *list)
      if (t < 1 || t > data.atom_types)
        throw Error(fmt::format("{}: {} {}: the file has atom types 1..{}", file, option, t, data.atom_types));
  for (int t = 1; t <= data.atom_types; ++t) {
    const int n = has(roles.grain, t) + has(roles.wall, t) + has(roles.intruder, t);
    if (n > 1) throw Error(fmt::format("{}: atom type {} is given more than one role", file, t));
  }
  Scene sc;
  if (!(data.xlo == 0.0))
    throw Error(fmt::format("{}: the box starts at xlo = {}; dragdem's box is [0, W): shift the data so xlo = 0", file,
                            data.xlo));
  std::vector<Vec2> idisks;
  for (const auto& a : data.atoms) {
    // A 2D bed: every atom in the plane z = 0 and inside the box (LAMMPS would
    // have lost or wrapped it; dragdem would stop later with advice that does not help).
    if (a.z != 0.0)
      throw Error(fmt::format("{}: atom {} has z = {}: a 2D bed has every atom at z = 0", file, a.id, a.z));
    if (!(a.x >= data.xlo && a.x < data.xhi) || !(a.y >= data.ylo && a.y <= data.yhi))
      throw Error(fmt::format("{}: atom {} at (x, y) = ({}, {}) is outside the box [{}, {}) x [{}, {}]", file, a.id,
                              a.x, a.y, data.xlo, data.xhi, data.ylo, data.yhi));
    ParticleInit p;
    p.x = a.x;
    p.y = a.y;
    p.vx = a.vx;
    p.vy = a.vy;
    p.omega = a.wz;
    p.radius = 0.5 * a.diameter;
    p.mass = a.mass;
    if (has(roles.grain, a.type)) p.role = Role::Grain;
    else if (has(roles.wall, a.type)) p.role = Role::Wall;
    else if (has(roles.intruder, a.type)) p.role = Role::Intruder;
    else
      throw Error(fmt::format("{}: atom {} has type {}, which is mapped to no role (give it to --grain-types, "
                              "--wall-types or --intruder-types)",
                              file, a.id, a.type));
    if (p.role != Role::Grain) p.vx = p.vy = p.omega = 0;
    const auto id = sc.particles.add(p, 1.0);
    if (p.role == Role::Intruder) {
      sc.intruder.disk_ids.push_back(id);
      idisks.push_back({a.x, a.y});
      sc.intruder.surface_diameter = a.diameter;
    }
  }
  if (idisks.empty()) throw Error(fmt::format("{}: no atoms of the intruder types", file));
  Vec2 c{};
  for (auto d : idisks) c = c + d;
  c = (1.0 / static_cast<double>(idisks.size())) * c;
  sc.intruder.centre = c;
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (auto d : idisks) {
    sc.intruder.offsets.push_back(d - c);
    xmin = std::min(xmin, d.x); xmax = std::max(xmax, d.x);
    ymin = std::min(ymin, d.y); ymax = std::max(ymax, d.y);
  }
  if (xmax - xmin > 0.5 * (data.xhi - data.xlo))
    throw Error(fmt::format("{}: the intruder disks span more than half the box in x (the intruder must not be "
                            "split by the periodic boundary)",
                            file));
  sc.intruder.shape.id = "imported";
  sc.intruder.shape.kind = body::ShapeKind::Rectangle;
  sc.intruder.shape.length_x = xmax - xmin + sc.intruder.surface_diameter;
  sc.intruder.shape.length_y = ymax - ymin + sc.intruder.surface_diameter;
  return sc;
}

}  // namespace dragdem::scene

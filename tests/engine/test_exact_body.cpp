// The exact intruder surface in the engine (engine/exact_body.hpp): Hertz on a flat face
// against the analytic sphere-on-plane equilibrium, restitution against a flat face versus a
// wall disk of very large radius, normal force continuity from an edge onto a rounded corner,
// tangential history across that transition and on separation, and exact continuation from a
// checkpoint.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "body/exact_outline.hpp"
#include "contact/hertz_history.hpp"
#include "core/parallel.hpp"
#include "core/particles.hpp"
#include "engine/engine.hpp"
#include "engine/exact_body.hpp"
#include "neighbor/verlet_list.hpp"
#include "observe/intruder_probe.hpp"
#include "scene/scene.hpp"

namespace {

using namespace dragdem;
constexpr double kPi = std::numbers::pi;

// The anchor: the body's centre as an intruder disk too small to touch anything.
ParticleInit anchor_at(double x, double y) {
  ParticleInit p;
  p.x = x;
  p.y = y;
  p.radius = 1e-3;
  p.role = Role::Intruder;
  return p;
}

ParticleInit grain_at(double x, double y, double vx = 0, double vy = 0, double r = 0.5) {
  ParticleInit p;
  p.x = x;
  p.y = y;
  p.vx = vx;
  p.vy = vy;
  p.radius = r;
  return p;
}

engine::EngineParams params(double width, double gravity, double mu, double dt = 5e-5) {
  engine::EngineParams p;
  p.contact.mu = mu;
  p.dt = dt;
  p.box_width = width;
  p.gravity = gravity;
  p.y_ceiling = 1e3;
  return p;
}

TEST(ExactBody, GrainOnAFlatFaceReachesTheHertzEquilibriumOverlap) {
  Particles ps;
  ps.add(anchor_at(20, 10), 1.0);
  const std::uint32_t g = ps.add(grain_at(20.3, 15.0 + 0.5 + 0.01), 1.0);
  auto p = params(40, 1.0, 0.1);
  p.exact_body = body::ExactOutline::of(body::default_shape("S1"), 0.05);
  engine::Engine e(std::move(ps), p);
  e.setup();
  for (int k = 0; k < 80000; ++k) e.step();
  // k_n overlap sqrt(overlap r) = m g: the Hertz sphere on a plane, R_eff = r.
  const double r = 0.5, m = kPi * r * r, expected = std::cbrt(std::pow(m * 1.0 / (p.contact.kn * std::sqrt(r)), 2));
  const auto& q = e.particles();
  const double overlap = r - (q.y[q.index_of_id(g)] - 15.0);
  EXPECT_NEAR(overlap / expected, 1.0, 1e-6) << overlap << " vs " << expected;
  // The body carries the grain's weight, on the anchor's force, through one contact at theta = 90 deg.
  const auto a = q.index_of_id(0);
  EXPECT_NEAR(q.fy[a], -m, 1e-9 * m);
  ASSERT_EQ(e.exact_body()->contacts().size(), 1u);
  EXPECT_NEAR(e.exact_body()->contacts()[0].point.y, 5.0, 1e-12);
}

TEST(ExactBody, TheProbeReadsTheBodyForceAndBinsThetaAtTheContactPoint) {
  // One grain resting on the top face, left of the centre: theta = 90 degrees is its bin.
  Particles ps;
  ps.add(anchor_at(20, 10), 1.0);
  ps.add(grain_at(18.5, 15.0 + 0.5 - 1e-4), 1.0);
  auto p = params(40, 1.0, 0.1);
  p.exact_body = body::ExactOutline::of(body::default_shape("S1"), 0.05);
  engine::Engine e(std::move(ps), p);
  e.setup();
  for (int k = 0; k < 40000; ++k) e.step();
  scene::Intruder in;
  in.shape = body::default_shape("S1");
  in.surface = body::SurfaceKind::Exact;
  in.centre = {20, 10};
  in.disk_ids = {0};
  in.offsets = {{0, 0}};
  observe::IntruderProbe probe(in, e.particles().size(), 72);
  observe::ThetaHistogram hist(72);
  const observe::Sample s = probe.measure(e, hist);
  const double m = kPi * 0.25;
  EXPECT_EQ(s.contacts, 1);
  EXPECT_NEAR(s.lift, -m, 1e-6 * m);  // the grain's weight pushes the body down
  EXPECT_NEAR(s.drag, 0.0, 1e-9);
  EXPECT_NEAR(s.torque, -(-1.5) * m, 1e-6);  // the weight at x = -1.5 turns the body counter-clockwise
  // The contact point (-1.5, 5) on the top face: theta = 106.7 degrees, bin 57 of 72 (5 degrees
  // each from -180); the grain's centre direction would give the same here, the face is flat.
  const int bin = 57;
  EXPECT_EQ(hist.contacts[bin], 1.0);
  EXPECT_NEAR(hist.lift[bin], -m, 1e-6 * m);
  EXPECT_EQ(std::accumulate(hist.contacts.begin(), hist.contacts.end(), 0.0), 1.0);
}

// The rebound speed ratio of a grain hitting a face head on, without gravity.
double restitution(Particles ps, engine::EngineParams p, std::uint32_t grain, double v_in) {
  engine::Engine e(std::move(ps), p);
  e.setup();
  for (int k = 0; k < 40000; ++k) e.step();
  const auto& q = e.particles();
  return q.vy[q.index_of_id(grain)] / v_in;
}

TEST(ExactBody, HeadOnRestitutionEqualsThatOfAWallDiskOfVeryLargeRadius) {
  const double v = -1.0;
  Particles flat;
  flat.add(anchor_at(20, 10), 1.0);
  const std::uint32_t g1 = flat.add(grain_at(20.0, 15.52, 0, v), 1.0);
  auto p1 = params(40, 0.0, 0.1);
  p1.exact_body = body::ExactOutline::of(body::default_shape("S1"), 0.05);
  const double e_flat = -restitution(std::move(flat), p1, g1, v);

  const double R = 1e4;
  Particles wall;
  ParticleInit big = grain_at(3.5 * R, -R, 0, 0, R);
  big.role = Role::Wall;
  wall.add(big, 1.0);
  const std::uint32_t g2 = wall.add(grain_at(3.5 * R, 0.52, 0, v), 1.0);
  auto p2 = params(7 * R, 0.0, 0.1);
  p2.y_floor = -3 * R;
  const double e_disk = -restitution(std::move(wall), p2, g2, v);
  EXPECT_GT(e_flat, 0.1);
  EXPECT_LT(e_flat, 0.99);
  // R_eff differs by r / R = 5e-5, the restitution by much less.
  EXPECT_NEAR(e_flat, e_disk, 1e-4 * e_disk) << e_flat << " vs " << e_disk;
}

TEST(ExactBody, ExactDiskActsAsASurfaceDiskOfTheSameRadius) {
  // A grain against the exact S3 (radius 5) and against one disk of radius 5: the same law.
  const contact::HertzHistory law({}, 1e-4);
  const auto o = body::ExactOutline::of(body::default_shape("S3"));
  const Vec2 rel{3.0, 4.3};
  const Vec2 c = (5.4995 / norm(rel)) * rel;  // overlap 5e-4
  contact::Shear s1, s2;
  const engine::SurfaceContact sc =
      engine::surface_contact(law, o, {c, {-0.3, 0.2}, 0.5, 1.5, 0.7}, s1, true);
  ASSERT_TRUE(sc.touching);
  const contact::PairInput in{c.x, c.y, -0.3, 0.2, 0.5, 5.0, 1.5, 0.0, 0.7};
  const contact::PairForce f = law.evaluate(in, dot(c, c), s2, true);
  EXPECT_NEAR(sc.force.fx, f.fx, 1e-9 * std::abs(f.fx));
  EXPECT_NEAR(sc.force.fy, f.fy, 1e-9 * std::abs(f.fy));
  EXPECT_NEAR(sc.force.tor, f.tor, 1e-9 * std::abs(f.tor));
  EXPECT_NEAR(s1.x, s2.x, 1e-12);
  EXPECT_NEAR(s1.y, s2.y, 1e-12);
}

// The largest change of |F_n| between neighbouring positions `step` apart, as a grain at a fixed
// height slides along the top face of a rounded square onto its corner, relative to the force
// on the face; and the force where the contact ends.
struct Slide {
  double max_jump = 0, f_face = 0, f_last = 0;
  bool saw_corner = false;
};
Slide slide_onto_corner(double step) {
  contact::ContactParams cp;
  cp.mu = 0;
  const contact::HertzHistory law(cp, 1e-4);
  const double r = 0.5, overlap = 1e-3;
  const auto o = body::ExactOutline::of(body::default_shape("S1"), 0.05);
  Slide out;
  double last = -1;
  for (double x = 4.8; x < 5.05; x += step) {  // the corner's arc spans x = 4.95 ... 5
    contact::Shear s;
    const auto c = engine::surface_contact(law, o, {{x, 5.0 + r - overlap}, {0, 0}, r, 0, kPi * r * r}, s, false);
    if (!c.touching) break;
    out.saw_corner |= c.at.feature == body::Feature::Corner;
    const double f = std::hypot(c.force.fx, c.force.fy);
    if (last < 0) out.f_face = f;
    else out.max_jump = std::max(out.max_jump, std::abs(f - last));
    last = out.f_last = f;
  }
  return out;
}

TEST(ExactBody, NormalForceIsContinuousFromAnEdgeOntoARoundedCorner) {
  const Slide coarse = slide_onto_corner(1e-5), fine = slide_onto_corner(1e-6);
  ASSERT_TRUE(coarse.saw_corner);
  // It does fall onto the corner (R_eff 0.5 -> 0.045, and the overlap shrinks) ...
  EXPECT_LT(coarse.f_last, 0.5 * coarse.f_face);
  // ... without a jump: a local-curvature Hertz radius would drop by 1 - sqrt(0.045 / 0.5) = 70 %
  // in one step, whatever the step. Here the largest change is the slope times the step: ten
  // times smaller steps give ten times smaller changes.
  EXPECT_LT(coarse.max_jump / coarse.f_face, 2e-3);
  EXPECT_LT(fine.max_jump, 0.15 * coarse.max_jump) << fine.max_jump << " vs " << coarse.max_jump;
}

TEST(ExactBody, HistoryIsKeptFromEdgeToCornerAndDroppedOnSeparation) {
  Particles ps;
  const std::uint32_t anchor = ps.add(anchor_at(20, 10), 1.0);
  const std::uint32_t g = ps.add(grain_at(20 + 4.8, 10 + 5.0 + 0.5 - 1e-3, 1.0, 0.0), 1.0);
  ps.add(grain_at(5, 30), 1.0);  // a bystander far away
  contact::ContactParams cp;
  cp.mu = 1e4;  // never capped: the history grows with the tangential displacement, dt v a step
  const double dt = 1e-4, skin = 0.3, W = 40;
  const contact::HertzHistory law(cp, dt);
  engine::ExactBody body(body::ExactOutline::of(body::default_shape("S1"), 0.05), anchor, ps.size());
  neighbor::NeighborBuilder cells({W, skin, 0.5});
  neighbor::VerletList list;
  auto rebuild = [&] {
    cells.build(ps, list);
    body.find_candidates(ps, cells, skin, W);
  };
  rebuild();
  EXPECT_EQ(body.candidates().size(), 1u);
  double last = 0;
  bool saw_corner = false;
  for (int k = 0; k < 1800; ++k) {  // 0.18 d along x: from the edge well onto the corner
    const auto i = ps.index_of_id(g);
    ps.x[i] += ps.vx[i] * dt;
    if (k % 500 == 0) rebuild();
    std::fill(ps.fx.begin(), ps.fx.end(), 0.0);
    ASSERT_FALSE(body.apply(ps, law, W, true, 0.1));
    ASSERT_EQ(body.contacts().size(), 1u) << k;
    const auto h = body.history(g);
    const double mag = std::hypot(h.x, h.y);
    const bool corner = body.outline().closest({ps.x[i] - 20, ps.y[i] - 10}).feature == body::Feature::Corner;
    if (corner && !saw_corner) {
      // The first step on the corner: the history goes on from the edge's, less than one step's growth away.
      EXPECT_GT(mag, 0.9 * last);
      EXPECT_NEAR(mag, last, 2 * dt * 1.0);
    }
    saw_corner |= corner;
    EXPECT_GT(mag, 0.0);
    last = mag;
  }
  ASSERT_TRUE(saw_corner);
  EXPECT_GT(last, 0.1);
  // A re-sort of the store keeps it (keyed by grain id, not slot).
  ps.permute(std::vector<std::uint32_t>{2, 1, 0});
  rebuild();
  EXPECT_DOUBLE_EQ(std::hypot(body.history(g).x, body.history(g).y), last);
  // Lifted clear: the contact ends and its history is forgotten.
  ps.y[ps.index_of_id(g)] += 0.1;
  ASSERT_FALSE(body.apply(ps, law, W, true, 0.1));
  EXPECT_TRUE(body.contacts().empty());
  EXPECT_EQ(body.history(g).x, 0.0);
  EXPECT_EQ(body.history(g).y, 0.0);
}

// A few hundred grains falling onto an exact square that moves through them.
Particles falling_bed(int n) {
  Particles ps;
  ps.add(anchor_at(8, 6), 1.0);
  for (int k = 0; k < 16; ++k) {
    ParticleInit w = grain_at(0.5 + k, 0.5);
    w.role = Role::Wall;
    ps.add(w, 1.0);
  }
  for (int k = 0; k < n; ++k) {
    const double x = 0.6 + 1.15 * (k % 13), y = 8.7 + 1.15 * (k / 13);
    ps.add(grain_at(x + 0.1 * std::sin(k), y, 0.1 * std::cos(3.0 * k), 0), 1.0);
  }
  return ps;
}

TEST(ExactBody, CheckpointContinuesBitIdentically) {
  auto p = params(16, 1.0, 0.5, 1e-4);
  p.exact_body = body::ExactOutline::of(body::with_size(body::default_shape("S1"), 4, 4), 0.2);
  auto straight = std::make_unique<engine::Engine>(falling_bed(150), p);
  straight->setup();
  straight->set_intruder_velocity(1.0, 0.0);
  for (int k = 0; k < 30000; ++k) straight->step();
  // Grains pile onto the body and push against its front: body contacts with history are saved.
  ASSERT_GE(straight->exact_body()->contacts().size(), 1u);
  const Particles saved_ps = straight->particles();
  const auto xb = straight->x_build(), yb = straight->y_build();
  const auto contacts = straight->contacts();
  ASSERT_GE(std::count_if(contacts.begin(), contacts.end(),
                          [&](const auto& c) { return straight->exact_body()->owns(c) && (c.s.x != 0 || c.s.y != 0); }),
            1);
  const auto motion = straight->intruder_motion();
  const auto step = straight->step_count();
  engine::Engine resumed(saved_ps, p);
  resumed.set_step_count(step);
  resumed.set_intruder_motion(motion);
  resumed.resume(xb, yb, contacts);
  for (int k = 0; k < 4000; ++k) {
    straight->step();
    resumed.step();
  }
  const Particles& a = straight->particles();
  const Particles& b = resumed.particles();
  for (std::uint32_t id = 0; id < a.size(); ++id) {
    const auto i = a.index_of_id(id), j = b.index_of_id(id);
    ASSERT_EQ(a.x[i], b.x[j]) << id;
    ASSERT_EQ(a.vy[i], b.vy[j]) << id;
    ASSERT_EQ(a.omega[i], b.omega[j]) << id;
  }
  const auto ca = straight->contacts(), cb = resumed.contacts();
  ASSERT_EQ(ca.size(), cb.size());
  for (std::size_t k = 0; k < ca.size(); ++k) {
    EXPECT_EQ(ca[k].key, cb[k].key);
    EXPECT_EQ(ca[k].s.x, cb[k].s.x);
  }
}

// The final state of an exact-body drag through the falling bed, by stable id.
std::vector<double> drag_state(int threads, bool simd) {
  const int saved = omp_get_max_threads();
  const std::size_t saved_min = parallel_min_particles();
  omp_set_num_threads(threads);
  parallel_min_particles() = 0;  // thread even this small system
  auto p = params(16, 1.0, 0.5, 1e-4);
  p.simd = simd;
  p.exact_body = body::ExactOutline::of(body::with_size(body::default_shape("S1"), 4, 4), 0.2);
  engine::Engine e(falling_bed(150), p);
  e.setup();
  e.set_intruder_velocity(2.0, 0.0);
  double touching = 0;  // contact-steps with the body, so that the test knows it saw some
  for (int k = 0; k < 20000; ++k) {
    e.step();
    touching += static_cast<double>(e.exact_body()->contacts().size());
  }
  omp_set_num_threads(saved);
  parallel_min_particles() = saved_min;
  std::vector<double> out;
  const Particles& q = e.particles();
  for (std::uint32_t id = 0; id < q.size(); ++id) {
    const auto i = q.index_of_id(id);
    out.insert(out.end(), {q.x[i], q.y[i], q.vx[i], q.vy[i], q.omega[i], q.fx[i], q.fy[i], q.torque[i]});
  }
  out.push_back(touching);
  return out;
}

TEST(ExactBody, SameBitsForOneAndTwoThreadsAndBothPairPaths) {
  const auto one = drag_state(1, true);
  EXPECT_EQ(one, drag_state(2, true));
  EXPECT_EQ(one, drag_state(2, false));
  // The run does exercise the body: grains touched it for many steps.
  EXPECT_GT(one.back(), 1000.0);
}

}  // namespace

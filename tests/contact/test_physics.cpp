// Physics of the contact law and integrator, checked against what mechanics
// says rather than against LAMMPS (test_lammps_fixtures does that).
//
// The law (shared/lammps-contact.md) is the viscoelastic Hertz model: normal
// force F_n = sqrt(R_eff xi) (k_n xi - m_eff gamma_n v_n), i.e. an elastic
// part k_n sqrt(R_eff) xi^(3/2) with potential 2/5 k_n sqrt(R_eff) xi^(5/2)
// and a dissipative part proportional to sqrt(xi) dxi/dt (Brilliantov et al.
// 1996, Schwager & Poeschel), with R_eff = r_i r_j / (r_i + r_j). The
// integrator is velocity Verlet (LAMMPS fix nve/sphere).
//
// Units: d = 1, rho = 1 (areal), g = 1 when gravity is on; a disk of radius
// r has mass pi r^2.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "contact/contact_time.hpp"
#include "engine/engine.hpp"

namespace {

using namespace dragdem;
using engine::Engine;
using engine::EngineParams;

constexpr double kKn = 2e6;
constexpr double kKt = 2.54e6;
constexpr double kPi = std::numbers::pi;

double disk_mass(double r) { return kPi * r * r; }
double inertia(double m, double r) { return 0.4 * m * r * r; }  // "sphere", the default

EngineParams params(double gamma_n, double gamma_t, double mu, double dt, double width) {
  EngineParams ep;
  ep.contact.kn = kKn;
  ep.contact.kt = kKt;
  ep.contact.gamma_n = gamma_n;
  ep.contact.gamma_t = gamma_t;
  ep.contact.mu = mu;
  ep.contact.limit_damping = false;
  ep.dt = dt;
  ep.gravity = 0.0;
  ep.box_width = width;
  ep.y_floor = -1e9;
  ep.y_ceiling = 1e9;
  return ep;
}

// The contact time of an elastic Hertz collision, only to choose time steps:
// src's one definition (contact/contact_time.hpp).
double hertz_contact_time(double meff, double reff, double v) {
  return contact::hertz_contact_time(meff, reff, kKn, v);
}

struct Disk {
  double x, y, vx, vy, omega, r;
};

// State of the two grains of a collision, looked up by id (the engine
// re-sorts its store).
struct Snapshot {
  Disk d[2];
};

Snapshot snapshot(const Engine& e) {
  const Particles& ps = e.particles();
  Snapshot s{};
  for (std::uint32_t id = 0; id < 2; ++id) {
    const std::uint32_t k = ps.index_of_id(id);
    s.d[id] = {ps.x[k], ps.y[k], ps.vx[k], ps.vy[k], ps.omega[k], ps.radius[k]};
  }
  return s;
}

double kinetic(const Snapshot& s) {
  double e = 0;
  for (const Disk& d : s.d) {
    const double m = disk_mass(d.r);
    e += 0.5 * m * (d.vx * d.vx + d.vy * d.vy) + 0.5 * inertia(m, d.r) * d.omega * d.omega;
  }
  return e;
}

struct Momenta {
  double px = 0, py = 0, lz = 0, scale_p = 0, scale_l = 0;
};

// Linear momentum and angular momentum about the origin (orbital r x m v
// plus spin I omega), with scales (sums of magnitudes) for round-off bounds.
Momenta momenta(const Particles& ps) {
  Momenta m;
  for (std::size_t k = 0; k < ps.size(); ++k) {
    if (!is_mobile(ps.role[k])) continue;
    const double mass = ps.mass[k];
    m.px += mass * ps.vx[k];
    m.py += mass * ps.vy[k];
    const double orb = mass * (ps.x[k] * ps.vy[k] - ps.y[k] * ps.vx[k]);
    const double spin = inertia(mass, ps.radius[k]) * ps.omega[k];
    m.lz += orb + spin;
    m.scale_p += mass * std::hypot(ps.vx[k], ps.vy[k]);
    m.scale_l += std::fabs(mass * ps.x[k] * ps.vy[k]) + std::fabs(mass * ps.y[k] * ps.vx[k]) +
                 std::fabs(spin);
  }
  return m;
}

struct Collision {
  Snapshot before, after;
  long contact_steps = 0;
  double max_overlap = 0;
  double max_momentum_error = 0;  // |dP| / scale over the whole run
  double min_ccel = 0;            // most attractive normal force / r seen (< 0: attractive)
};

// Two grains start just apart and approach; runs until the contact has
// formed and broken, then returns the states before and after.
Collision collide(const Disk& a, const Disk& b, const EngineParams& ep, long max_steps = 200000) {
  Particles ps;
  for (const Disk& d : {a, b}) {
    ParticleInit p;
    p.x = d.x;
    p.y = d.y;
    p.vx = d.vx;
    p.vy = d.vy;
    p.omega = d.omega;
    p.radius = d.r;
    ps.add(p, 1.0);
  }
  Engine e(std::move(ps), ep);
  e.setup();
  Collision c;
  c.before = snapshot(e);
  const Momenta m0 = momenta(e.particles());
  bool touched = false;
  for (long n = 0; n < max_steps; ++n) {
    e.step();
    const Snapshot s = snapshot(e);
    const double dist = std::hypot(s.d[0].x - s.d[1].x, s.d[0].y - s.d[1].y);
    const double xi = s.d[0].r + s.d[1].r - dist;
    const Momenta m = momenta(e.particles());
    c.max_momentum_error =
        std::max(c.max_momentum_error, std::hypot(m.px - m0.px, m.py - m0.py) / m0.scale_p);
    // The normal part of the pair force on the entry's owner (slot 0 of two)
    // is ccel * del with del = x_0 - x_1; the tangential part is perpendicular
    // to del, so ccel = (F . del) / |del|^2.
    for (std::size_t k = 0; k < e.list().entries(); ++k)
      if (e.list().touch[k]) {
        const auto& store = e.particles();
        const double dx = store.x[0] - store.x[1], dy = store.y[0] - store.y[1];
        const auto& f = e.list().force[k];
        c.min_ccel = std::min(c.min_ccel, (f.fx * dx + f.fy * dy) / (dx * dx + dy * dy));
      }
    if (xi > 0) {
      touched = true;
      ++c.contact_steps;
      c.max_overlap = std::max(c.max_overlap, xi);
    } else if (touched) {
      c.after = s;
      return c;
    }
  }
  ADD_FAILURE() << "the collision did not end within " << max_steps << " steps";
  c.after = snapshot(e);
  return c;
}

// Head-on collision of two equal grains (d = 1) at relative speed v along x,
// starting a few steps apart; the time step is t_c / steps_per_contact.
Collision head_on(double v, double gamma_n, double gamma_t, double mu, double steps_per_contact) {
  const double r = 0.5, m = disk_mass(r);
  const double tc = hertz_contact_time(0.5 * m, 0.5 * r, v);
  const double dt = tc / steps_per_contact;
  const double gap = 3.5 * v * dt;
  const double x0 = 10.0 - 0.5 - 0.5 * gap;
  return collide({x0, 5.0, 0.5 * v, 0.0, 0.0, r}, {x0 + 1.0 + gap, 5.0, -0.5 * v, 0.0, 0.0, r},
                 params(gamma_n, gamma_t, mu, dt, 20.0));
}

// ---------------------------------------------------------------------------
// Restitution versus impact speed.
//
// For the viscoelastic Hertz law the coefficient of normal restitution is not
// a constant: it is 1 at zero speed and falls with speed, 1 - e ~ C v^(1/5)
// at small speeds (Schwager & Poeschel 1998), because the damping force
// grows relative to the elastic force as the contact gets shorter and
// deeper. With gamma_n = 3200 the damping is strong, so e is well below 1;
// only the small-speed part follows the power law closely. Near the end of
// the contact the damping term outweighs the elastic term and the normal
// force is attractive (no limit_damping), which is part of the model.

TEST(Restitution, DecreasesWithImpactSpeedAsViscoelasticHertz) {
  const std::vector<double> speeds = {0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0};
  std::vector<double> e(speeds.size());
  for (std::size_t k = 0; k < speeds.size(); ++k) {
    const Collision c = head_on(speeds[k], 3200, 3200, 0.0, 1000);
    const double before = c.before.d[0].vx - c.before.d[1].vx;
    const double after = c.after.d[0].vx - c.after.d[1].vx;
    EXPECT_GT(before, 0);
    EXPECT_LT(after, 0) << "the grains must rebound";
    EXPECT_LT(c.min_ccel, 0.0) << "the damped normal force turns attractive before separation";
    e[k] = std::fabs(after) / std::fabs(before);
    // Head-on and frictionless: nothing moves in y, nothing spins.
    EXPECT_EQ(c.after.d[0].vy, 0.0);
    EXPECT_EQ(c.after.d[0].omega, 0.0);
    // Equal masses: the centre-of-mass velocity (zero) is unchanged.
    EXPECT_NEAR(c.after.d[0].vx + c.after.d[1].vx, 0.0, 1e-13 * speeds[k]);
    std::printf("  v = %-6g  e = %.6f  1-e = %.6f  contact steps %ld  max overlap %.3g\n",
                speeds[k], e[k], 1 - e[k], c.contact_steps, c.max_overlap);
  }
  for (std::size_t k = 0; k < speeds.size(); ++k) {
    EXPECT_GT(e[k], 0.0);
    EXPECT_LT(e[k], 1.0);
    if (k > 0) {
      EXPECT_LT(e[k], e[k - 1]) << "e must decrease with speed: v = " << speeds[k];
    }
  }
  // Local slopes of log(1 - e) against log v.
  std::vector<double> slope;
  for (std::size_t k = 1; k < speeds.size(); ++k) {
    slope.push_back(std::log((1 - e[k]) / (1 - e[k - 1])) / std::log(speeds[k] / speeds[k - 1]));
    std::printf("  slope of log(1-e) on [%g, %g]: %.4f\n", speeds[k - 1], speeds[k], slope.back());
  }
  // Quantitatively, Schwager & Poeschel (PRE 57, 650, 1998) solve
  // xi'' + alpha (xi^(3/2) + A sqrt(xi) xi') = 0 as a series in
  // x = A alpha^(2/5) v^(1/5): e = 1 - C1 x + C2 x^2 - C3 x^3 + ..., with
  // C1 = 1.15344, C2 = 0.79826, C3 = 0.483582 (Ramirez, Poeschel, Brilliantov
  // & Schwager, PRE 60, 4465, 1999). Here alpha = k_n sqrt(R_eff) / m_eff and
  // A = m_eff gamma_n / k_n. The tolerance is the next term's size plus the
  // time-step error (about 1e-5 at t_c/1000).
  const double meff = 0.5 * disk_mass(0.5), reff = 0.25;
  const double alpha = kKn * std::sqrt(reff) / meff, A = meff * 3200 / kKn;
  for (std::size_t k = 0; k < speeds.size(); ++k) {
    const double x = A * std::pow(alpha, 0.4) * std::pow(speeds[k], 0.2);
    const double theory = 1 - x * (1.15344 - x * (0.79826 - x * 0.483582));
    std::printf("  v = %-6g  x = %.4f  e = %.6f  series %.6f  diff %+.2e  (x^4 = %.1e)\n",
                speeds[k], x, e[k], theory, e[k] - theory, x * x * x * x);
    if (speeds[k] <= 0.1) {
      EXPECT_NEAR(e[k], theory, 0.5 * x * x * x * x + 3e-5) << "v = " << speeds[k];
    }
  }
  // e is converged in dt (t_c/1000 against t_c/2000).
  ASSERT_EQ(speeds[6], 1.0);
  {
    const Collision c = head_on(1.0, 3200, 3200, 0.0, 2000);
    const double e_fine = std::fabs(c.after.d[0].vx - c.after.d[1].vx) /
                          std::fabs(c.before.d[0].vx - c.before.d[1].vx);
    std::printf("  v = 1 at dt = t_c/2000: e = %.6f (t_c/1000: %.6f)\n", e_fine, e[6]);
    EXPECT_NEAR(e_fine, e[6], 1e-4);
  }
  // The small-speed part (v <= 0.1): slope close to 1/5, approached from
  // below as v -> 0 (the series gives 1/5 (1 - (C2/C1) x + ...)).
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_GT(slope[k], 0.15) << "between v = " << speeds[k] << " and " << speeds[k + 1];
    EXPECT_LT(slope[k], 0.25) << "between v = " << speeds[k] << " and " << speeds[k + 1];
  }
  EXPECT_NEAR(slope[0], 0.2, 0.015);
  for (std::size_t k = 1; k < slope.size(); ++k) EXPECT_LT(slope[k], slope[k - 1]);
}

// ---------------------------------------------------------------------------
// Energy conservation without dissipation.

// Without damping and friction the contact is conservative: the kinetic
// energy after the collision equals the kinetic energy before. Velocity
// Verlet does not conserve energy exactly during the contact, but it is
// symplectic: away from contact its error does not accumulate, and what is
// left after a collision comes from the Hertz force not being smooth where
// the contact opens and closes (the potential ~ xi^(5/2) is only twice
// differentiable at xi = 0), so it depends on where in a step the contact
// begins. Each case is run for 8 starting phases within a step and the
// largest error is taken.

struct EnergyErrors {
  double head_on = 0, oblique = 0;
};

EnergyErrors elastic_errors(double steps_per_contact) {
  const double v = 1.0;
  EnergyErrors out;
  for (int phase = 0; phase < 8; ++phase) {
    const double extra = phase / 8.0;
    // Head-on, equal disks.
    {
      const double r = 0.5, m = disk_mass(r);
      const double dt = hertz_contact_time(0.5 * m, 0.5 * r, v) / steps_per_contact;
      const double gap = (3 + extra) * v * dt;
      const double x0 = 10.0 - 0.5 - 0.5 * gap;
      const Collision h = collide({x0, 5.0, 0.5 * v, 0.0, 0.0, r},
                                  {x0 + 1.0 + gap, 5.0, -0.5 * v, 0.0, 0.0, r},
                                  params(0, 0, 0.0, dt, 20.0));
      out.head_on = std::max(out.head_on, std::fabs(kinetic(h.after) / kinetic(h.before) - 1));
    }
    // Oblique: unequal disks, impact parameter 0.4, both spinning (with
    // mu = 0 there is no tangential force, so the spins survive unchanged).
    {
      const double ra = 0.45, rb = 0.55;
      const double ma = disk_mass(ra), mb = disk_mass(rb);
      const double meff = ma * mb / (ma + mb), reff = ra * rb / (ra + rb);
      const double dt = hertz_contact_time(meff, reff, v) / steps_per_contact;
      const double b = 0.4, sep = ra + rb + (4 + extra) * v * dt;
      const double ax = 10.0 - std::sqrt(sep * sep - b * b);
      const Collision o = collide({ax, 5.0 - b, v * 0.6, 0.0, 3.0, ra},
                                  {10.0, 5.0, -v * 0.4, 0.0, -2.0, rb}, params(0, 0, 0.0, dt, 20.0));
      EXPECT_EQ(o.after.d[0].omega, 3.0);
      EXPECT_EQ(o.after.d[1].omega, -2.0);
      EXPECT_GT(std::fabs(o.after.d[0].vy), 0.1) << "the collision must deflect";
      out.oblique = std::max(out.oblique, std::fabs(kinetic(o.after) / kinetic(o.before) - 1));
    }
  }
  std::printf("  dt = t_c/%-4g  largest |dE|/E over 8 phases: head-on %.3e  oblique %.3e\n",
              steps_per_contact, out.head_on, out.oblique);
  return out;
}

TEST(Energy, ElasticCollisionsConserveKineticEnergy) {
  const EnergyErrors e50 = elastic_errors(50), e100 = elastic_errors(100),
                     e200 = elastic_errors(200), e400 = elastic_errors(400);
  EXPECT_LT(e100.head_on, 3e-5);
  EXPECT_LT(e100.oblique, 3e-5);
  EXPECT_LT(e400.head_on, 1e-6);
  EXPECT_LT(e400.oblique, 1e-6);
  // The error falls at least like dt^2 each time dt halves ...
  EXPECT_LT(e100.head_on, 0.25 * e50.head_on);
  EXPECT_LT(e200.head_on, 0.25 * e100.head_on);
  EXPECT_LT(e400.head_on, 0.25 * e200.head_on);
  EXPECT_LT(e100.oblique, 0.25 * e50.oblique);
  EXPECT_LT(e200.oblique, 0.25 * e100.oblique);
  EXPECT_LT(e400.oblique, 0.25 * e200.oblique);
  // ... and over the whole range its order is about 5/2 (measured 2.5-2.6).
  const double order_h = std::log(e50.head_on / e400.head_on) / std::log(8.0);
  const double order_o = std::log(e50.oblique / e400.oblique) / std::log(8.0);
  std::printf("  order of the error in dt: head-on %.3f, oblique %.3f\n", order_h, order_o);
  EXPECT_GT(order_h, 2.2);
  EXPECT_LT(order_h, 3.0);
  EXPECT_GT(order_o, 2.2);
  EXPECT_LT(order_o, 3.0);
}

// Many grains, no gravity, no dissipation, no friction, no walls: the total
// energy (kinetic + Hertz elastic 2/5 k_n sqrt(R_eff) xi^(5/2) per contact)
// stays constant up to the integrator's bounded error, and the total
// momentum is conserved to round-off (every contact force acts equally and
// oppositely, and there is no external force).
double elastic_energy(const Particles& ps, double w) {
  double u = 0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    for (std::size_t j = i + 1; j < ps.size(); ++j) {
      double dx = ps.x[i] - ps.x[j];
      dx -= w * std::round(dx / w);
      const double dy = ps.y[i] - ps.y[j];
      const double xi = ps.radius[i] + ps.radius[j] - std::hypot(dx, dy);
      if (xi <= 0) continue;
      const double reff = ps.radius[i] * ps.radius[j] / (ps.radius[i] + ps.radius[j]);
      u += 0.4 * kKn * std::sqrt(reff) * std::pow(xi, 2.5);
    }
  return u;
}

TEST(Energy, ManyGrainGasConservesEnergyAndMomentum) {
  const double w = 11.0;
  const int cols = 10, rows = 5;
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> ur(0.45, 0.5), uv(-1.0, 1.0), uj(-0.03, 0.03);
  Particles ps;
  for (int row = 0; row < rows; ++row)
    for (int col = 0; col < cols; ++col) {
      ParticleInit p;
      p.x = 0.55 + 1.1 * col + uj(rng) + (row % 2) * 0.3;
      p.y = 1.1 * row + uj(rng);
      p.vx = uv(rng);
      p.vy = uv(rng);
      p.omega = uv(rng);
      p.radius = ur(rng);
      ps.add(p, 1.0);
    }
  // The largest relative speed is below 3; t_c there is about 7e-3.
  const double dt = 1e-4;
  Engine e(std::move(ps), params(0, 0, 0.0, dt, w));
  e.setup();
  const Momenta m0 = momenta(e.particles());
  const double e0 = e.kinetic_energy() + elastic_energy(e.particles(), w);
  double max_drift = 0, max_dp = 0, max_u = 0;
  long contacts_seen = 0;
  const int steps = 6000;
  for (int n = 1; n <= steps; ++n) {
    e.step();
    const Momenta m = momenta(e.particles());
    max_dp = std::max(max_dp, std::max(std::fabs(m.px - m0.px), std::fabs(m.py - m0.py)));
    contacts_seen += static_cast<long>(e.list().touching());
    if (n % 10 == 0) {
      const double u = elastic_energy(e.particles(), w);
      max_u = std::max(max_u, u);
      max_drift = std::max(max_drift, std::fabs((e.kinetic_energy() + u) / e0 - 1));
    }
  }
  const double final_drift =
      std::fabs((e.kinetic_energy() + elastic_energy(e.particles(), w)) / e0 - 1);
  std::printf("  %d steps, %ld contact-steps, %ld rebuilds, largest elastic energy %.3g of %.3g\n",
              steps, contacts_seen, static_cast<long>(e.profile().builds), max_u, e0);
  std::printf("  energy: largest |E/E0 - 1| = %.3e, final %.3e; momentum: largest |dP| = %.3e "
              "(scale %.3g)\n",
              max_drift, final_drift, max_dp, m0.scale_p);
  EXPECT_GT(contacts_seen, 2000) << "the gas must actually collide";
  EXPECT_GT(max_u, 1e-3 * e0) << "some contacts must store a sizeable energy";
  EXPECT_LT(max_drift, 1e-4);
  EXPECT_LT(final_drift, 1e-4);
  EXPECT_LT(max_dp, 1e-13 * m0.scale_p);
}

// ---------------------------------------------------------------------------
// Momentum and angular momentum in damped oblique collisions.
//
// Every contact force acts equally and oppositely on the two grains and
// there is no external force, so the total linear momentum is conserved to
// round-off, with or without friction.
//
// Angular momentum about the origin, L = sum (r x m v + I omega): a normal
// force acts along the line of centres and has no moment, so without
// friction L is conserved to round-off. With friction the law applies the
// tangential force F_t at the two centres' full radii (LAMMPS: tau_i -=
// R_i T, tau_j -= R_j T with T = (d x F_t) / r), while the force pair's
// orbital moment is d x F_t = r T. The total moment per contact is therefore
// G = (r - R_i - R_j) T = -xi T: not zero but of relative size xi / r, and L
// changes by exactly the time integral of G (velocity Verlet integrates it
// by the trapezoidal rule: L(n+1) - L(n) = dt/2 (G(n) + G(n+1))). That is
// what the test checks, to round-off, together with the size of the change.

struct Oblique {
  long contact_steps = 0;
  double max_dp = 0, scale_p = 0;
  double max_dl = 0, scale_l = 0, l0 = 0, final_dl = 0;
  double max_balance_error = 0;   // |L(n) - L0 - trapezoid sum of -xi T|
  double max_moment_error = 0;    // |sum(x x f + tau) - (-xi T)|, scaled by |T| r
  double max_xi = 0;
  Snapshot after;
};

Oblique oblique_collision(double mu) {
  const double ra = 0.45, rb = 0.55, v = 1.5;
  const double ma = disk_mass(ra), mb = disk_mass(rb);
  const double dt = hertz_contact_time(ma * mb / (ma + mb), ra * rb / (ra + rb), v) / 200;
  const double b = 0.35, sep = ra + rb + 4 * v * dt;
  const double bx = 10.0 + std::sqrt(sep * sep - b * b);
  Particles ps;
  ps.add({.x = 10.0, .y = 5.0, .vx = 0.9 * v, .vy = 0.1, .omega = 4.0, .radius = ra}, 1.0);
  ps.add({.x = bx, .y = 5.0 + b, .vx = -0.1 * v, .vy = -0.2, .omega = -1.0, .radius = rb}, 1.0);
  Engine e(std::move(ps), params(3200, 3200, mu, dt, 30.0));
  e.setup();

  // Total moment of the forces and torques (the engine's), and the moment
  // -xi T predicted from the pair force on grain 0.
  auto moments = [&](double& engine_moment, double& predicted, double& scale, double& xi) {
    const Particles& q = e.particles();
    engine_moment = 0;
    for (std::size_t k = 0; k < q.size(); ++k)
      engine_moment += q.x[k] * q.fy[k] - q.y[k] * q.fx[k] + q.torque[k];
    const std::uint32_t i = q.index_of_id(0), j = q.index_of_id(1);
    const double dx = q.x[i] - q.x[j], dy = q.y[i] - q.y[j], r = std::hypot(dx, dy);
    const double T = (dx * q.fy[i] - dy * q.fx[i]) / r;
    xi = std::max(0.0, ra + rb - r);
    predicted = -xi * T;
    scale = std::fabs(T) * r + std::fabs(q.x[i] * q.fy[i]) + std::fabs(q.y[i] * q.fx[i]);
  };

  Oblique o;
  const Momenta m0 = momenta(e.particles());
  o.scale_p = m0.scale_p;
  o.scale_l = m0.scale_l;
  o.l0 = m0.lz;
  double g_prev, p_prev, sc, xi;
  moments(g_prev, p_prev, sc, xi);
  double integral = 0;
  bool touched = false;
  for (int n = 0; n < 100000; ++n) {
    e.step();
    double g, p;
    moments(g, p, sc, xi);
    o.max_moment_error = std::max(o.max_moment_error, std::fabs(g - p) / std::max(sc, 1e-300));
    integral += 0.5 * dt * (p_prev + p);
    g_prev = g;
    p_prev = p;
    o.max_xi = std::max(o.max_xi, xi);
    const Momenta m = momenta(e.particles());
    o.max_dp = std::max(o.max_dp, std::hypot(m.px - m0.px, m.py - m0.py));
    o.max_dl = std::max(o.max_dl, std::fabs(m.lz - m0.lz));
    o.final_dl = m.lz - m0.lz;
    o.max_balance_error = std::max(o.max_balance_error, std::fabs(m.lz - m0.lz - integral));
    if (e.list().touching() > 0) {
      touched = true;
      ++o.contact_steps;
    } else if (touched) {
      break;
    }
  }
  o.after = snapshot(e);
  std::printf("  mu = %.1f: %ld contact steps, max xi %.3g; spins after %.4f %.4f; |dP| = %.2e "
              "(scale %.3g); L0 = %.6f, L after - L0 = %.3e; balance error %.2e, moment error "
              "%.2e\n",
              mu, o.contact_steps, o.max_xi, o.after.d[0].omega, o.after.d[1].omega, o.max_dp,
              o.scale_p, o.l0, o.final_dl, o.max_balance_error, o.max_moment_error);
  return o;
}

TEST(Momentum, FrictionlessObliqueCollisionConservesMomentumAndAngularMomentum) {
  const Oblique o = oblique_collision(0.0);
  EXPECT_GT(o.contact_steps, 50);
  EXPECT_EQ(o.after.d[0].omega, 4.0) << "no friction, no torque";
  EXPECT_LT(o.max_dp, 1e-14 * o.scale_p);
  EXPECT_LT(o.max_dl, 5e-14 * o.scale_l);
}

TEST(Momentum, FrictionalObliqueCollisionMomentumAndAngularMomentumBalance) {
  const Oblique o = oblique_collision(0.5);
  EXPECT_GT(o.contact_steps, 50);
  EXPECT_GT(std::fabs(o.after.d[0].omega - 4.0), 0.1) << "friction must change the spins";
  // Linear momentum: round-off.
  EXPECT_LT(o.max_dp, 1e-14 * o.scale_p);
  // The moment of the contact is -xi T at every step (torques at full radii).
  EXPECT_LT(o.max_moment_error, 1e-12);
  // L changes by exactly the integral of -xi T ...
  EXPECT_LT(o.max_balance_error, 5e-14 * o.scale_l);
  // ... which is small, of relative order xi / r, and not zero.
  EXPECT_GT(std::fabs(o.final_dl), 1e-3 * o.max_xi / (0.45 + 0.55) * o.scale_l);
  EXPECT_LT(std::fabs(o.final_dl), o.max_xi / (0.45 + 0.55) * o.scale_l);
}

// ---------------------------------------------------------------------------
// A grain at rest on a fixed wall disk under gravity: once the damping has
// removed the bounce, the elastic force balances the weight,
// k_n sqrt(R_eff) xi^(3/2) = m g, with R_eff from the two radii.

TEST(Statics, GrainOnWallDiskHasHertzOverlap) {
  for (double r : {0.5, 0.45, 0.55}) {
    const double rw = 0.5, m = disk_mass(r), g = 1.0;
    const double reff = r * rw / (r + rw);
    const double xi_static = std::pow(m * g / (kKn * std::sqrt(reff)), 2.0 / 3.0);
    // Small oscillations about xi_static: stiffness 3/2 k_n sqrt(R_eff) xi^(1/2).
    const double omega0 = std::sqrt(1.5 * kKn * std::sqrt(reff * xi_static) / m);
    const double dt = (kPi / omega0) / 50;
    Particles ps;
    ps.add({.x = 3.0, .y = 0.5, .radius = rw, .role = Role::Wall}, 1.0);
    ps.add({.x = 3.0, .y = 0.5 + rw + r + 1e-4, .radius = r}, 1.0);
    EngineParams ep = params(3200, 3200, 0.5, dt, 10.0);
    ep.gravity = g;
    Engine e(std::move(ps), ep);
    e.setup();
    const int steps = static_cast<int>(6.0 / dt);  // decay rate sqrt(R_eff xi) gamma_n / 2 ~ 7
    for (int n = 0; n < steps; ++n) e.step();
    const Particles& q = e.particles();
    const std::uint32_t w = q.index_of_id(0), k = q.index_of_id(1);
    const double xi = rw + r - std::hypot(q.x[k] - q.x[w], q.y[k] - q.y[w]);
    std::printf("  r = %.2f: xi = %.10e, Hertz static %.10e, rel. diff %.2e, |v| = %.2e, "
                "%d steps\n",
                r, xi, xi_static, xi / xi_static - 1, std::hypot(q.vx[k], q.vy[k]), steps);
    EXPECT_NEAR(xi / xi_static, 1.0, 1e-8) << "r = " << r;  // asked: 1e-6; measured ~1e-12
    EXPECT_LT(std::hypot(q.vx[k], q.vy[k]), 1e-6 * omega0 * xi_static);
    EXPECT_NEAR(q.x[k], 3.0, 1e-12) << "a centred grain must not slide off";
    EXPECT_NEAR(q.fy[k], 0.0, 1e-6 * m * g) << "net force at rest";
  }
}

}  // namespace

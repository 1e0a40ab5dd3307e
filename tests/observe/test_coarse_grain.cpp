// observe::cg_*: coarse-grained fields against what they must give exactly
// or analytically: kernels of unit integral, a periodic lattice's packing
// fraction, a uniform velocity recovered exactly, mass and momentum
// integrating to the particles' totals, and a single compressed pair's
// contact stress integrating to its virial f (x) b.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "observe/coarse_grain.hpp"

namespace dragdem::observe {
namespace {

// The grid's sum times its cell area: the integral to within the quadrature
// error of the kernel's cut (a few 1e-4 at spacing / width <= 0.125).
constexpr double kQuad = 1e-3;

double grid_integral(const CgGrid& g, const std::vector<double>& f) {
  double s = 0;
  for (double v : f) s += v;
  return s * g.spacing * g.spacing;
}

// A square lattice of disks (spacing a, radius r) over [lo, hi]^2, all moving at v.
Particles lattice(double lo, double hi, double a, double r, Vec2 v = {}) {
  Particles p;
  for (double y = lo; y <= hi; y += a)
    for (double x = lo; x <= hi; x += a) p.add({.x = x, .y = y, .vx = v.x, .vy = v.y, .radius = r}, 1.0);
  p.reindex();
  return p;
}

TEST(CoarseGrain, KernelsIntegrateToOne) {
  for (auto k : {CgKernel::Gaussian, CgKernel::Lucy}) {
    CgGrid g{-4, 4, -4, 4, 0.02, k, 1.0};
    std::vector<double> phi(g.points());
    for (std::size_t i = 0; i < phi.size(); ++i) {
      const Vec2 p = g.point(i);
      phi[i] = cg_kernel(g, dot(p, p));
    }
    EXPECT_NEAR(grid_integral(g, phi), 1.0, 2e-3) << static_cast<int>(k);
  }
}

// The accumulation's Gaussian is computed as the product of its x and y
// factors (one exponential per row and column): it must be the kernel itself,
// cut at 3 widths, at every grid point, for a grain anywhere (here off the
// grid's points, near and across its edge).
TEST(CoarseGrain, TheSpreadGaussianIsTheKernelAtEveryGridPoint) {
  for (const Vec2 at : {Vec2{0.13, -0.37}, Vec2{-3.9, 2.2}, Vec2{5.1, 0.0}}) {
    Particles ps;
    ps.add({.x = at.x, .y = at.y, .radius = 0.5}, 1.0);
    ps.reindex();
    CgGrid g{-4, 4, -4, 4, 0.25, CgKernel::Gaussian, 0.8};
    CgSums s(g.points());
    cg_accumulate(g, ps, {}, {0, 0}, 0, s);
    const auto f = cg_fields(s, g.points(), 0);
    const double area = std::numbers::pi * 0.25;
    int inside = 0;
    for (std::size_t k = 0; k < g.points(); ++k) {
      const Vec2 d = g.point(k) - at;
      const double want = area * cg_kernel(g, dot(d, d));
      EXPECT_NEAR(f.packing[k], want, 1e-14 * area) << k;
      inside += want > 0;
    }
    EXPECT_GT(inside, 0);
  }
}

TEST(CoarseGrain, APeriodicLatticeHasItsPackingFractionEverywhere) {
  // Unit spacing, radius 0.5: pi / 4. A Gaussian of width 1 averages the lattice's
  // periodicity away but for its cut at 3 widths (a step of e^{-4.5} of its peak,
  // which the lattice sees: 0.3 % at most); the lattice reaches past the grid by
  // more than the kernel's cutoff.
  const auto ps = lattice(-10, 10, 1.0, 0.5);
  CgGrid g{-4, 4, -4, 4, 0.5, CgKernel::Gaussian, 1.0};
  CgSums s(g.points());
  cg_accumulate(g, ps, {}, {0.3, 0.1}, 0, s);
  const auto f = cg_fields(s, g.points(), 0);
  for (double phi : f.packing) EXPECT_NEAR(phi, std::numbers::pi / 4, 4e-3);
}

TEST(CoarseGrain, AUniformVelocityIsRecoveredExactlyWithNoTemperature) {
  const auto ps = lattice(-6, 6, 1.1, 0.5, {0.3, -0.2});
  CgGrid g{-8, 8, -8, 8, 0.5, CgKernel::Lucy, 1.5};
  CgSums s(g.points());
  cg_accumulate(g, ps, {}, {}, 0, s);
  const auto f = cg_fields(s, g.points(), 2.0);
  int defined = 0;
  for (std::size_t k = 0; k < g.points(); ++k) {
    if (std::isnan(f.vx[k])) continue;
    ++defined;
    EXPECT_NEAR(f.vx[k], 0.3, 1e-12);
    EXPECT_NEAR(f.vy[k], -0.2, 1e-12);
    EXPECT_NEAR(f.vx_rel[k], 0.3 - 2.0, 1e-12) << "relative to the body moving at 2";
    EXPECT_NEAR(f.temperature[k], 0.0, 1e-12);
  }
  EXPECT_GT(defined, 100);
  // Outside every grain's reach, no velocity.
  EXPECT_TRUE(std::isnan(f.vx[0]));
}

TEST(CoarseGrain, MassAndMomentumIntegrateToTheParticlesTotals) {
  Particles ps;
  double m = 0, px = 0, py = 0;
  for (int k = 0; k < 40; ++k) {
    const double x = -5 + 0.25 * k, y = 3 * std::sin(k), vx = std::cos(3.0 * k), vy = 0.1 * k;
    ps.add({.x = x, .y = y, .vx = vx, .vy = vy, .radius = 0.45 + 0.002 * k}, 1.0);
    m += ps.mass.back();
    px += ps.mass.back() * vx;
    py += ps.mass.back() * vy;
  }
  ps.reindex();
  CgGrid g{-12, 12, -10, 10, 0.1, CgKernel::Gaussian, 0.8};
  CgSums s(g.points());
  cg_accumulate(g, ps, {}, {}, 0, s);
  const auto f = cg_fields(s, g.points(), 0);
  std::vector<double> momx(g.points()), momy(g.points());
  for (std::size_t k = 0; k < g.points(); ++k) {
    momx[k] = std::isnan(f.vx[k]) ? 0 : f.density[k] * f.vx[k];
    momy[k] = std::isnan(f.vy[k]) ? 0 : f.density[k] * f.vy[k];
  }
  EXPECT_NEAR(grid_integral(g, f.density), m, kQuad * m);
  EXPECT_NEAR(grid_integral(g, momx), px, kQuad * m);
  EXPECT_NEAR(grid_integral(g, momy), py, kQuad * m);
}

TEST(CoarseGrain, ACompressedPairsContactStressIntegratesToItsVirial) {
  // Grains at x = 0 and 0.95 (radii 0.5): the force on the second is +F along x.
  Particles ps;
  ps.add({.x = 0.0, .y = 0.0}, 1.0);
  ps.add({.x = 0.95, .y = 0.0}, 1.0);
  ps.reindex();
  const double F = 123.0;
  ContactForce c;
  c.id_i = 1;
  c.id_j = 0;
  c.xi = 0.95;
  c.xj = 0.0;
  c.fx = F;
  CgGrid g{-6, 7, -6, 6, 0.05, CgKernel::Gaussian, 0.7};
  CgSums s(g.points());
  cg_accumulate(g, ps, {c}, {}, 0, s);
  const auto f = cg_fields(s, g.points(), 0);
  EXPECT_NEAR(grid_integral(g, f.sxx), F * 0.95, kQuad * F);
  EXPECT_NEAR(grid_integral(g, f.sxy), 0.0, 1e-9 * F);
  EXPECT_NEAR(grid_integral(g, f.syy), 0.0, 1e-9 * F);
  // Compressive positive, and centred on the branch: at its midpoint the stress peaks.
  const std::size_t mid = static_cast<std::size_t>(std::lround((0 - g.y_min) / g.spacing)) * g.nx() +
                          static_cast<std::size_t>(std::lround((0.475 - g.x_min) / g.spacing));
  EXPECT_GT(f.sxx[mid], 0);
  EXPECT_NEAR(f.pressure[mid], 0.5 * f.sxx[mid], 1e-12);
}

TEST(CoarseGrain, AContactWithTheIntruderIsItsTractionAtTheContactPoint) {
  Particles ps;
  ps.add({.x = 0.0, .y = 2.0}, 1.0);
  ps.add({.x = 0.0, .y = 1.0, .role = Role::Intruder}, 1.0);
  ps.reindex();
  ContactForce c;
  c.id_i = 0;
  c.id_j = 1;
  c.xi = 0;
  c.yi = 2;
  c.xj = 0;
  c.yj = 1;
  c.px = 0;
  c.py = 1.5;
  c.fy = 10.0;  // the intruder pushes the grain up
  CgGrid g{-5, 5, -4, 7, 0.05, CgKernel::Gaussian, 0.5};
  CgSums s(g.points());
  cg_accumulate(g, ps, {c}, {0, 0}, 0, s);
  const auto f = cg_fields(s, g.points(), 0);
  EXPECT_NEAR(grid_integral(g, f.ty), -10.0, kQuad * 10) << "the grain pushes the intruder down";
  EXPECT_NEAR(grid_integral(g, f.tx), 0.0, 1e-9);
  // Only the grain's half of the branch is the bed's stress.
  EXPECT_NEAR(grid_integral(g, f.syy), 10.0 * 0.5, kQuad * 5);
}

TEST(CoarseGrain, ABadGridIsRefusedNamingItsKey) {
  CgGrid g;
  g.spacing = 0;
  EXPECT_THROW(validate(g, "fields.spacing"), Error);
  g.spacing = 1e-4;
  try {
    validate(g, "fields");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("grid points"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dragdem::observe

// The block kicks the engine uses (vectorised selects) against the
// per-particle kicks of velocity_verlet.hpp, bit for bit, and the disks that
// do not integrate (wall, intruder) left exactly as they were.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "integrate/velocity_verlet.hpp"

namespace {

using namespace dragdem;

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

Particles random_store(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), ur(0.4, 0.6);
  Particles ps;
  for (int i = 0; i < 257; ++i) {
    ParticleInit p;
    p.x = 50 + 40 * u(rng);
    p.y = 20 + 10 * u(rng);
    p.vx = u(rng);
    p.vy = i % 11 == 0 ? -0.0 : u(rng);  // signed zeros must survive on every role
    p.omega = u(rng);
    p.radius = ur(rng);
    p.role = i % 7 == 3 ? Role::Wall : (i % 13 == 5 ? Role::Intruder : Role::Grain);
    ps.add(p, 1.0);
  }
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ps.fx[i] = 100 * u(rng);
    ps.fy[i] = 100 * u(rng);
    ps.torque[i] = u(rng);
  }
  return ps;
}

TEST(Kicks, BlockKickDriftEqualsThePerParticleKick) {
  std::mt19937_64 rng(7);
  const integrate::VerletParams vp{1.25e-4, integrate::Inertia::Sphere};
  Particles a = random_store(rng), b = a;
  integrate::KickFactors k;
  k.update(a, vp);
  for (std::size_t i = 0; i < a.size(); ++i)
    if (is_mobile(a.role[i])) integrate::kick_drift(a, k, i, vp.dt);
  // Two blocks with an odd split, as two threads would do it.
  integrate::kick_drift_block(b, k, 0, 100, vp.dt);
  integrate::kick_drift_block(b, k, 100, b.size(), vp.dt);
  EXPECT_TRUE(same_bits(a.x, b.x));
  EXPECT_TRUE(same_bits(a.y, b.y));
  EXPECT_TRUE(same_bits(a.vx, b.vx));
  EXPECT_TRUE(same_bits(a.vy, b.vy));
  EXPECT_TRUE(same_bits(a.omega, b.omega));
}

TEST(Kicks, BlockGravityAndKickEqualThePerParticleOnes) {
  std::mt19937_64 rng(8);
  const integrate::VerletParams vp{1.25e-4, integrate::Inertia::Disc};
  for (bool kick : {false, true}) {
    Particles a = random_store(rng), b = a;
    integrate::KickFactors k;
    k.update(a, vp);
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (!is_mobile(a.role[i])) continue;
      integrate::add_gravity(a, i, 1.0);
      if (kick) integrate::half_kick(a, k, i);
    }
    integrate::gravity_kick_block(b, k, 0, 129, 1.0, kick);
    integrate::gravity_kick_block(b, k, 129, b.size(), 1.0, kick);
    EXPECT_TRUE(same_bits(a.fy, b.fy));
    EXPECT_TRUE(same_bits(a.vx, b.vx));
    EXPECT_TRUE(same_bits(a.vy, b.vy));
    EXPECT_TRUE(same_bits(a.omega, b.omega));
  }
}

}  // namespace

// The AVX2 list kernel (select_touching + evaluate_touching) against the
// scalar law, bit for bit, on random neighbour-list entries: pairs apart,
// touching, sliding and sticking, new contacts with zero history, contacts
// that just ended, periodic shifts, frozen partners, with and without
// history updates and limit_damping, and the overlap guard.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "contact/entry_kernel.hpp"

namespace {

using namespace dragdem::contact;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct RandomList {
  std::vector<PairState> state;
  std::vector<std::uint32_t> owner, partner;
  std::vector<double> shift, meff;
  std::vector<Shear> shear;
  std::vector<PairForce> force;
  std::vector<std::uint8_t> touch;
  EntryArrays arrays() {
    return {state.data(), owner.data(), partner.data(), shift.data(), meff.data(), shear.data(), force.data(),
            touch.data()};
  }
};

// Pairs placed at a random distance around contact, so that about a third are apart.
RandomList random_list(std::mt19937_64& rng, std::uint32_t entries, double width) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), ur(0.45, 0.55), ugap(-0.03, 0.015);
  RandomList L;
  for (std::uint32_t k = 0; k < entries; ++k) {
    const double ri = ur(rng), rj = k % 9 == 0 ? 0.5 : ur(rng);
    const double dist = ri + rj + ugap(rng), ang = 3.2 * u(rng);
    const double xi = 5 + u(rng), yi = 5 + u(rng);
    // Some partners sit across the periodic boundary: x_j + shift is the near image.
    const double s = k % 4 == 0 ? width : (k % 4 == 1 ? -width : 0.0);
    PairState a{xi, yi, 3 * u(rng), 3 * u(rng), 20 * u(rng), ri};
    PairState b{xi - dist * std::cos(ang) - s, yi - dist * std::sin(ang), 3 * u(rng), 3 * u(rng), 20 * u(rng), rj};
    L.owner.push_back(static_cast<std::uint32_t>(L.state.size()));
    L.state.push_back(a);
    L.partner.push_back(static_cast<std::uint32_t>(L.state.size()));
    L.state.push_back(b);
    L.shift.push_back(s);
    L.meff.push_back(k % 7 == 0 ? 0.8 : 0.3 + 0.5 * (u(rng) + 1));  // some frozen-partner masses
    const bool had = k % 5 != 0;
    L.touch.push_back(had);
    L.shear.push_back(had ? Shear{1e-3 * u(rng), 1e-3 * u(rng)} : Shear{});
    L.force.push_back(had ? PairForce{u(rng), u(rng), u(rng)} : PairForce{});
  }
  return L;
}

TEST(EntryKernel, BitIdenticalToTheScalarLaw) {
  // Without AVX2 this checks the scalar fallback and the listing only.
  std::mt19937_64 rng(2024);
  long touching = 0, apart = 0, ended = 0, guarded = 0;
  for (int round = 0; round < 60; ++round) {
    ContactParams p;
    p.mu = round % 5 == 0 ? 0.0 : (round % 3 == 0 ? 2.0 : 0.1);
    p.limit_damping = round % 4 == 1;
    const bool update = round % 7 != 3;
    const double limit = round % 2 ? 0.1 : 0.01;
    const HertzHistory law(p, 1e-4);
    const std::uint32_t m = kMaxSelect - static_cast<std::uint32_t>(round % 11);  // also sizes not a multiple of 4
    RandomList L = random_list(rng, m, 40.0);
    const RandomList before = L;
    std::vector<std::uint32_t> idx(m);
    const auto a = L.arrays();
    const std::uint32_t n = select_touching(a, 0, m, idx.data());
    const bool exceeded = evaluate_touching(law, a, idx.data(), n, update, limit);

    bool expect_exceeded = false;
    std::uint32_t q = 0;
    for (std::uint32_t k = 0; k < m; ++k) {
      const PairState& si = before.state[before.owner[k]];
      const PairState& sj = before.state[before.partner[k]];
      const double delx = si.x - (sj.x + before.shift[k]), dely = si.y - sj.y;
      const double rsq = delx * delx + dely * dely, radsum = si.r + sj.r;
      if (rsq >= radsum * radsum) {
        ++apart;
        ended += before.touch[k];
        ASSERT_EQ(L.touch[k], 0) << "round " << round << " entry " << k;
        ASSERT_TRUE(L.shear[k].x == 0 && L.shear[k].y == 0 && L.force[k].fx == 0 && L.force[k].fy == 0 &&
                    L.force[k].tor == 0)
            << "a pair apart keeps no history and no force";
        continue;
      }
      ++touching;
      ASSERT_LT(q, n);
      ASSERT_EQ(idx[q++], k) << "touching entries are listed in order";
      Shear s = before.shear[k];
      const PairForce f = law.evaluate({delx, dely, si.vx - sj.vx, si.vy - sj.vy, si.r, sj.r, si.w, sj.w,
                                        before.meff[k]},
                                       rsq, s, update);
      ASSERT_TRUE(same_bits(f.fx, L.force[k].fx) && same_bits(f.fy, L.force[k].fy) &&
                  same_bits(f.tor, L.force[k].tor))
          << "round " << round << " entry " << k;
      ASSERT_TRUE(same_bits(s.x, L.shear[k].x) && same_bits(s.y, L.shear[k].y)) << "round " << round << " entry " << k;
      ASSERT_EQ(L.touch[k], 1);
      const double r_min = radsum - limit * std::min(si.r, sj.r);
      expect_exceeded |= rsq < r_min * r_min;
    }
    EXPECT_EQ(q, n);
    EXPECT_EQ(exceeded, expect_exceeded) << "round " << round;
    guarded += exceeded;
  }
  EXPECT_GT(touching, 5000);
  EXPECT_GT(apart, 2000);
  EXPECT_GT(ended, 1000);
  EXPECT_GT(guarded, 10);
  EXPECT_LT(guarded, 60);
}

}  // namespace

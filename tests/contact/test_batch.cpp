// The SIMD batch form of the law against the scalar law, bit for bit, on
// random contacts that slide, stick, start with zero history, and with and
// without limit_damping and history updates.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "contact/hertz_batch.hpp"

namespace {

using namespace dragdem::contact;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(ContactBatch, BitIdenticalToTheScalarLaw) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0), ur(0.45, 0.55), uo(1e-6, 0.02);
  long checked = 0, history_changed = 0;
  for (int round = 0; round < 40; ++round) {
    ContactParams p;
    p.mu = round % 5 == 0 ? 0.0 : (round % 3 == 0 ? 2.0 : 0.3);
    p.limit_damping = round % 4 == 1;
    const bool update = round % 7 != 3;
    const HertzHistory law(p, 1e-4);
    ContactBatch b;
    std::vector<PairInput> ins;
    std::vector<Shear> shears;
    std::vector<double> rsqs;
    for (std::size_t q = 0; q < ContactBatch::kCapacity - round; ++q) {  // also odd sizes
      const double ri = ur(rng), rj = q % 9 == 0 ? 0.5 : ur(rng);
      const double dist = ri + rj - uo(rng), ang = 3.2 * u(rng);
      PairInput in{dist * std::cos(ang), dist * std::sin(ang), 3 * u(rng), 3 * u(rng), ri, rj, 20 * u(rng),
                   20 * u(rng), 0.3 + 0.5 * (u(rng) + 1)};
      Shear s = q % 5 == 0 ? Shear{} : Shear{1e-3 * u(rng), 1e-3 * u(rng)};
      const double rsq = in.delx * in.delx + in.dely * in.dely;
      b.push(static_cast<std::uint32_t>(q), in, rsq, s);
      ins.push_back(in);
      shears.push_back(s);
      rsqs.push_back(rsq);
    }
    evaluate_batch(law, b, update);
    for (std::size_t q = 0; q < b.size; ++q) {
      Shear s = shears[q];
      const PairForce f = law.evaluate(ins[q], rsqs[q], s, update);
      ASSERT_TRUE(same_bits(f.fx, b.fx[q]) && same_bits(f.fy, b.fy[q]) && same_bits(f.tor, b.tor[q]))
          << "round " << round << " contact " << q;
      ASSERT_TRUE(same_bits(s.x, b.sx[q]) && same_bits(s.y, b.sy[q])) << "round " << round << " contact " << q;
      if (!same_bits(s.x, shears[q].x)) ++history_changed;
      ++checked;
    }
  }
  EXPECT_GT(checked, 8000);
  EXPECT_GT(history_changed, 1000);
}

}  // namespace

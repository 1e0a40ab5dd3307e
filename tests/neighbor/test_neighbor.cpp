// The Verlet list against a brute-force O(N^2) search.
//
// The list is a half list: every unordered pair of disks whose centres are
// closer than r_i + r_j + skin (periodic in x, minimum image) appears exactly
// once, except pairs of two non-mobile disks (wall, intruder), which nothing
// integrates. Each entry stores the x-shift of the partner's periodic image,
// so x_i - (x_j + shift) must be the minimum-image separation. The reverse
// index lists, for each slot j, the entries whose partner is j. The cell sort
// is a stable permutation, so sorting an already sorted store is the identity.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <iterator>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <omp.h>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/particles.hpp"
#include "neighbor/verlet_list.hpp"

namespace {

using namespace dragdem;
using neighbor::GridParams;
using neighbor::NeighborBuilder;
using neighbor::VerletList;

struct Config {
  std::size_t n;
  double width;
  double y_spread;
  unsigned seed;
};

// N polydisperse disks (radii 0.45..0.55) at random positions in [0, W) x
// [y0, y0 + spread) (overlaps allowed: the list does not care), a fraction of
// them wall or intruder disks, and a few pinned near x = 0 and x = W so that
// pairs across the periodic boundary are certain to occur.
Particles random_store(const Config& c) {
  std::mt19937_64 rng(c.seed);
  std::uniform_real_distribution<double> ux(0.0, c.width), uy(0.0, c.y_spread),
      ur(0.45, 0.55), u01(0.0, 1.0);
  Particles ps;
  const double y0 = -3.7;  // not zero: the grid must follow the data
  for (std::size_t k = 0; k < c.n; ++k) {
    ParticleInit p;
    p.radius = ur(rng);
    p.y = y0 + uy(rng);
    const double pick = u01(rng);
    if (k % 7 == 0) p.x = 0.0 + 0.3 * u01(rng);                        // hugs x = 0
    else if (k % 7 == 1) p.x = c.width - 0.3 * u01(rng);               // hugs x = W
    else p.x = ux(rng);
    if (k == 2) p.x = 0.0;                                             // exactly on the edge
    if (k == 3) p.x = std::nextafter(c.width, 0.0);                    // largest x < W
    if (p.x >= c.width) p.x = std::nextafter(c.width, 0.0);
    p.role = pick < 0.15 ? Role::Wall : pick < 0.22 ? Role::Intruder : Role::Grain;
    ps.add(p, 1.0);
  }
  return ps;
}

double max_radius(const Particles& ps) {
  double r = 0;
  for (double v : ps.radius) r = std::max(r, v);
  return r;
}

double min_image(double dx, double w) { return dx - w * std::round(dx / w); }

using Pair = std::pair<std::uint32_t, std::uint32_t>;

std::set<Pair> brute_force(const Particles& ps, double w, double skin) {
  std::set<Pair> out;
  for (std::uint32_t i = 0; i < ps.size(); ++i)
    for (std::uint32_t j = i + 1; j < ps.size(); ++j) {
      if (!is_mobile(ps.role[i]) && !is_mobile(ps.role[j])) continue;
      const double dx = min_image(ps.x[i] - ps.x[j], w), dy = ps.y[i] - ps.y[j];
      const double cut = ps.radius[i] + ps.radius[j] + skin;
      if (dx * dx + dy * dy < cut * cut) out.insert({i, j});
    }
  return out;
}

// Checks every structural promise of the list against the brute force.
void check_list(const Particles& ps, const VerletList& L, double w, double skin) {
  const std::size_t n = ps.size();
  ASSERT_EQ(L.offset.size(), n + 1);
  ASSERT_EQ(L.offset[0], 0u);
  ASSERT_EQ(L.offset[n], L.entries());
  ASSERT_EQ(L.shift.size(), L.entries());
  ASSERT_EQ(L.shear.size(), L.entries());
  ASSERT_EQ(L.touch.size(), L.entries());
  ASSERT_EQ(L.force.size(), L.entries());

  std::vector<Pair> listed;
  for (std::uint32_t i = 0; i < n; ++i) {
    ASSERT_LE(L.offset[i], L.offset[i + 1]);
    for (std::uint32_t k = L.offset[i]; k < L.offset[i + 1]; ++k) {
      const std::uint32_t j = L.partner[k];
      ASSERT_LT(j, n);
      EXPECT_LT(i, j) << "half list: the owner slot must be the smaller one";
      EXPECT_TRUE(is_mobile(ps.role[i]) || is_mobile(ps.role[j]))
          << "pair of two non-mobile disks " << i << ", " << j << " is listed";
      const double s = L.shift[k];
      EXPECT_TRUE(s == 0.0 || s == w || s == -w) << "shift " << s;
      // The stored image is the nearest one: x_i - (x_j + s) is the
      // minimum-image separation (|.| <= W/2) and differs from the raw
      // separation by a whole number of box widths.
      const double dx = ps.x[i] - (ps.x[j] + s);
      EXPECT_LE(std::fabs(dx), 0.5 * w) << "pair " << i << "," << j << " shift " << s;
      EXPECT_NEAR(dx, min_image(ps.x[i] - ps.x[j], w), 1e-12 * w);
      EXPECT_EQ(L.shear[k].x, 0.0);
      EXPECT_EQ(L.shear[k].y, 0.0);
      EXPECT_EQ(L.touch[k], 0);
      listed.emplace_back(std::min(i, j), std::max(i, j));
    }
  }
  // Every pair exactly once.
  std::vector<Pair> sorted = listed;
  std::sort(sorted.begin(), sorted.end());
  const auto dup = std::adjacent_find(sorted.begin(), sorted.end());
  if (dup != sorted.end()) {
    const Pair first = *dup;
    const auto distinct = std::unique(sorted.begin(), sorted.end()) - sorted.begin();
    ADD_FAILURE() << sorted.size() - static_cast<std::size_t>(distinct)
                  << " pairs are listed more than once, first (" << first.first << ", "
                  << first.second << ")";
  }
  const std::set<Pair> got(listed.begin(), listed.end());
  const std::set<Pair> want = brute_force(ps, w, skin);
  EXPECT_EQ(got.size(), listed.size());
  std::vector<Pair> missing, extra;
  std::set_difference(want.begin(), want.end(), got.begin(), got.end(), std::back_inserter(missing));
  std::set_difference(got.begin(), got.end(), want.begin(), want.end(), std::back_inserter(extra));
  EXPECT_TRUE(missing.empty()) << missing.size() << " pairs within the cutoff are missing, first ("
                               << (missing.empty() ? 0 : missing[0].first) << ", "
                               << (missing.empty() ? 0 : missing[0].second) << ")";
  EXPECT_TRUE(extra.empty()) << extra.size() << " pairs beyond the cutoff are listed";

  // Reverse index: rev_entry[rev_offset[j]..rev_offset[j+1]) is exactly the
  // set of entries whose partner is j, in increasing order.
  ASSERT_EQ(L.rev_offset.size(), n + 1);
  ASSERT_EQ(L.rev_entry.size(), L.entries());
  ASSERT_EQ(L.rev_offset[0], 0u);
  ASSERT_EQ(L.rev_offset[n], L.entries());
  std::vector<std::vector<std::uint32_t>> by_partner(n);
  for (std::uint32_t k = 0; k < L.entries(); ++k) by_partner[L.partner[k]].push_back(k);
  for (std::uint32_t j = 0; j < n; ++j) {
    ASSERT_LE(L.rev_offset[j], L.rev_offset[j + 1]);
    std::vector<std::uint32_t> rev(L.rev_entry.begin() + L.rev_offset[j],
                                   L.rev_entry.begin() + L.rev_offset[j + 1]);
    EXPECT_EQ(rev, by_partner[j]) << "reverse index of slot " << j;
  }
}

bool is_permutation_of_iota(const std::vector<std::uint32_t>& order, std::size_t n) {
  if (order.size() != n) return false;
  std::vector<std::uint8_t> seen(n, 0);
  for (std::uint32_t v : order) {
    if (v >= n || seen[v]) return false;
    seen[v] = 1;
  }
  return true;
}

class RandomConfigs : public ::testing::TestWithParam<Config> {};

TEST_P(RandomConfigs, ListMatchesBruteForce) {
  const Config c = GetParam();
  Particles ps = random_store(c);
  const double skin = 0.3;
  NeighborBuilder b(GridParams{c.width, skin, max_radius(ps)});

  // The list does not need a sorted store.
  VerletList L;
  b.build(ps, L);
  check_list(ps, L, c.width, skin);

  // Sorting: a permutation; the list on the sorted store is still exact.
  const std::vector<std::uint32_t> order = b.cell_order(ps);
  ASSERT_TRUE(is_permutation_of_iota(order, ps.size()));
  ps.permute(order);
  for (std::uint32_t k = 0; k < ps.size(); ++k) EXPECT_EQ(ps.index_of_id(ps.id[k]), k);
  b.build(ps, L);
  check_list(ps, L, c.width, skin);

  // Sorting an already sorted store is the identity.
  const std::vector<std::uint32_t> again = b.cell_order(ps);
  ASSERT_EQ(again.size(), ps.size());
  for (std::uint32_t k = 0; k < again.size(); ++k) ASSERT_EQ(again[k], k) << "slot " << k;

  // Rebuilding into a used list gives the same list.
  VerletList L2;
  b.build(ps, L2);
  b.build(ps, L2);
  EXPECT_EQ(L2.offset, L.offset);
  EXPECT_EQ(L2.partner, L.partner);
  EXPECT_EQ(L2.shift, L.shift);

  // So does building on three threads (rows collected per thread).
  const int saved_threads = omp_get_max_threads();
  const std::size_t saved_min = parallel_min_particles();
  omp_set_num_threads(3);
  parallel_min_particles() = 0;
  VerletList L3;
  b.build(ps, L3);
  omp_set_num_threads(saved_threads);
  parallel_min_particles() = saved_min;
  EXPECT_EQ(L3.offset, L.offset);
  EXPECT_EQ(L3.partner, L.partner);
  EXPECT_EQ(L3.shift, L.shift);
  EXPECT_EQ(L3.meff, L.meff);
  EXPECT_EQ(L3.rev_entry, L.rev_entry);
}

// The history carried across a re-sort by slot (carry_contacts, what the
// engine does at every rebuild) lands exactly where the carry by stable id
// pair (HistoryCarry, what checkpoints use) puts it, sign flips included.
TEST_P(RandomConfigs, CarryBySlotEqualsCarryById) {
  const Config c = GetParam();
  Particles ps = random_store(c);
  NeighborBuilder b(GridParams{c.width, 0.3, max_radius(ps)});
  VerletList old;
  b.build(ps, old);
  std::mt19937_64 rng(c.seed + 100);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t k = 0; k < old.entries(); ++k)
    if (k % 3 != 1) {
      old.touch[k] = 1;
      old.shear[k] = {u(rng), u(rng)};
    }
  neighbor::HistoryCarry by_id;
  by_id.save(ps, old);

  const std::vector<std::uint32_t> order = b.cell_order(ps);  // unsorted store: a real permutation
  std::vector<std::uint32_t> new_slot(order.size());
  for (std::uint32_t q = 0; q < order.size(); ++q) new_slot[order[q]] = q;
  ps.permute(order);
  VerletList a, expected;
  b.build(ps, a);
  b.build(ps, expected);
  neighbor::carry_contacts(old, new_slot, a);
  by_id.restore(ps, expected);
  ASSERT_EQ(a.touch, expected.touch);
  for (std::size_t k = 0; k < a.entries(); ++k) {
    ASSERT_EQ(a.shear[k].x, expected.shear[k].x) << "entry " << k;
    ASSERT_EQ(a.shear[k].y, expected.shear[k].y) << "entry " << k;
  }
  std::size_t flipped = 0;  // contacts whose owner was the partner before
  for (std::size_t k = 0; k < old.entries(); ++k) flipped += old.touch[k] && new_slot[old.owner[k]] > new_slot[old.partner[k]];
  if (c.n >= 150) {
    EXPECT_GT(flipped, 0u) << "the test should see pairs whose owner changed";
  }

  // A contact with no entry in the new list is an error, not a lost history.
  VerletList lacking;
  b.build(ps, lacking);
  for (std::size_t k = 0; k < lacking.entries(); ++k)
    if (expected.touch[k]) {
      lacking.partner[k] = static_cast<std::uint32_t>(ps.size());  // no slot has this number
      break;
    }
  if (std::count(old.touch.begin(), old.touch.end(), 1) > 0) {
    EXPECT_THROW(neighbor::carry_contacts(old, new_slot, lacking), Error);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Periodic, RandomConfigs,
    ::testing::Values(Config{10, 10.0, 3.0, 1u}, Config{37, 12.5, 4.0, 2u},
                      Config{150, 20.0, 8.0, 3u}, Config{400, 33.3, 15.0, 4u},
                      Config{800, 60.0, 12.0, 5u}, Config{1200, 45.0, 30.0, 6u},
                      Config{2000, 60.0, 40.0, 7u}, Config{2000, 10.0, 250.0, 8u},
                      // Narrow boxes: 3, 4 and 5 cells across.
                      Config{60, 4.3, 20.0, 9u}, Config{80, 5.7, 20.0, 10u},
                      Config{100, 7.1, 20.0, 11u}));

// A box of exactly three cutoffs is the smallest allowed: the list must still
// be exact (no pair found twice through the periodic wrap), for several
// cutoffs whose ratio W / cutoff rounds below 3 in floating point.
TEST(Neighbor, BoxOfExactlyThreeCutoffs) {
  const double skin = 0.3;
  for (double rmax : {0.55, 0.5, 0.7, 0.521, 0.545, 0.553}) {
    const double cutoff = 2 * rmax + skin;
    const double w = 3 * cutoff;
    SCOPED_TRACE(::testing::Message() << "rmax " << rmax << " W " << w << " W/cutoff - 3 = "
                                      << (w / cutoff - 3));
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> ux(0.0, w), uy(0.0, 10.0);
    Particles ps;
    for (int k = 0; k < 60; ++k) {
      ParticleInit p;
      p.x = ux(rng);
      p.y = uy(rng);
      p.radius = k == 0 ? rmax : 0.8 * rmax;
      ps.add(p, 1.0);
    }
    // Where rounding makes W / cutoff fall just below 3, a clear Error is
    // the right answer (a 2-cell grid would list pairs twice).
    if (std::floor(w / cutoff) < 3) {
      EXPECT_THROW(NeighborBuilder(GridParams{w, skin, rmax}), Error);
      continue;
    }
    NeighborBuilder b(GridParams{w, skin, rmax});
    VerletList L;
    b.build(ps, L);
    check_list(ps, L, w, skin);
  }
}

// Pairs of two non-mobile disks are left out, whatever their roles; a grain
// touching them is kept.
TEST(Neighbor, NonMobilePairsExcluded) {
  Particles ps;
  ps.add({.x = 5.0, .y = 0.5, .radius = 0.5, .role = Role::Wall}, 1.0);
  ps.add({.x = 6.0, .y = 0.5, .radius = 0.5, .role = Role::Wall}, 1.0);
  ps.add({.x = 5.5, .y = 1.2, .radius = 0.5, .role = Role::Intruder}, 1.0);
  ps.add({.x = 5.5, .y = 2.0, .radius = 0.5, .role = Role::Grain}, 1.0);
  NeighborBuilder b(GridParams{12.0, 0.3, 0.5});
  VerletList L;
  b.build(ps, L);
  check_list(ps, L, 12.0, 0.3);
  // Grain 3 is within the cutoff of the intruder disk only (wall disks are
  // at distance sqrt(0.25 + 2.25) = 1.58 > 1.3).
  EXPECT_EQ(L.entries(), 1u);
}

// A pair straddling the periodic boundary: the shift moves the partner next
// to the owner, on either side.
TEST(Neighbor, ShiftAcrossTheBoundary) {
  const double w = 10.0;
  Particles ps;
  ps.add({.x = 0.1, .y = 1.0, .radius = 0.5}, 1.0);
  ps.add({.x = 9.3, .y = 1.0, .radius = 0.5}, 1.0);
  NeighborBuilder b(GridParams{w, 0.3, 0.5});
  VerletList L;
  b.build(ps, L);
  ASSERT_EQ(L.entries(), 1u);
  const std::uint32_t i = 0, j = L.partner[0];
  ASSERT_EQ(L.offset[1], 1u);
  EXPECT_EQ(j, 1u);
  EXPECT_EQ(L.shift[0], -w);  // 0.1 - (9.3 - 10) = 0.8
  EXPECT_NEAR(ps.x[i] - (ps.x[j] + L.shift[0]), 0.8, 1e-12);

  Particles qs;
  qs.add({.x = 9.3, .y = 1.0, .radius = 0.5}, 1.0);
  qs.add({.x = 0.1, .y = 1.0, .radius = 0.5}, 1.0);
  b.build(qs, L);
  ASSERT_EQ(L.entries(), 1u);
  EXPECT_EQ(L.shift[0], w);  // 9.3 - (0.1 + 10) = -0.8
  EXPECT_NEAR(qs.x[0] - (qs.x[1] + L.shift[0]), -0.8, 1e-12);
}

TEST(Neighbor, EmptyAndSingleStore) {
  NeighborBuilder b(GridParams{10.0, 0.3, 0.5});
  Particles ps;
  VerletList L;
  b.build(ps, L);
  EXPECT_EQ(L.entries(), 0u);
  EXPECT_TRUE(b.cell_order(ps).empty());
  ps.add({.x = 1.0, .y = 1.0}, 1.0);
  b.build(ps, L);
  EXPECT_EQ(L.entries(), 0u);
  ASSERT_EQ(L.offset.size(), 2u);
  EXPECT_EQ(b.cell_order(ps), std::vector<std::uint32_t>{0});
}

// The cell grid needs at least three cells of one cutoff across the periodic
// direction; a narrower box is refused with dragdem::Error.
TEST(Neighbor, NarrowBoxThrows) {
  const double skin = 0.3, rmax = 0.55, cutoff = 2 * rmax + skin;
  EXPECT_THROW(NeighborBuilder(GridParams{3 * cutoff * (1 - 1e-9), skin, rmax}), Error);
  EXPECT_THROW(NeighborBuilder(GridParams{2.0, skin, rmax}), Error);
  EXPECT_THROW(NeighborBuilder(GridParams{0.0, skin, rmax}), Error);
  EXPECT_THROW(NeighborBuilder(GridParams{-10.0, skin, rmax}), Error);
  EXPECT_THROW(NeighborBuilder(GridParams{std::nan(""), skin, rmax}), Error);
  EXPECT_NO_THROW(NeighborBuilder(GridParams{3 * cutoff * (1 + 1e-9), skin, rmax}));
  try {
    NeighborBuilder(GridParams{2.0, skin, rmax});
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("too small"), std::string::npos) << e.what();
  }
}

}  // namespace

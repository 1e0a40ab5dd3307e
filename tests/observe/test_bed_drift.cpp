// observe::measure_bed_drift: the overburden and base means take exactly the
// grains they should (not the wall, not the intruder, not the band at the
// intruder's level), and do not depend on how the store is sorted.
#include <gtest/gtest.h>

#include <cstring>
#include <numeric>
#include <vector>

#include "observe/bed_drift.hpp"

namespace dragdem::observe {
namespace {

Particles scene() {
  Particles p;
  for (int k = 0; k < 10; ++k) p.add({.x = k + 0.5, .y = 0.5, .role = Role::Wall}, 1.0);
  // Base layer (5 < y < 30 - 10): vx 0.01, 0.02, 0.03.
  for (int k = 1; k <= 3; ++k) p.add({.x = 2.0 * k, .y = 6.0 + k, .vx = 0.01 * k}, 1.0);
  // Next to the wall (y < 5) and in the intruder's band: left out of both.
  p.add({.x = 1, .y = 2.0, .vx = 9.0}, 1.0);
  p.add({.x = 1, .y = 35.0, .vx = 9.0}, 1.0);
  // Overburden (y > 30 + 10): vx 0.1, 0.2, 0.3, whose sum in floating point
  // depends on the order: (0.1 + 0.2) + 0.3 != (0.3 + 0.2) + 0.1.
  p.add({.x = 3, .y = 41.0, .vx = 0.1}, 1.0);
  p.add({.x = 4, .y = 55.0, .vx = 0.2}, 1.0);
  p.add({.x = 5, .y = 60.0, .vx = 0.3}, 1.0);
  // The intruder's own disks move at v, above the centre: not grains.
  p.add({.x = 6, .y = 45.0, .vx = 2.0, .role = Role::Intruder}, 1.0);
  p.reindex();
  return p;
}

TEST(BedDrift, MeansTakeTheOverburdenAndTheBaseOnly) {
  const auto b = measure_bed_drift(scene(), 30.0);
  EXPECT_EQ(b.over, 3u);
  EXPECT_EQ(b.base, 3u);
  EXPECT_EQ(b.over_vx, (0.1 + 0.2 + 0.3) / 3);  // exactly: in id order
  EXPECT_DOUBLE_EQ(b.base_vx, 0.02);
}

TEST(BedDrift, DoesNotDependOnTheStorageOrder) {
  auto p = scene();
  const auto before = measure_bed_drift(p, 30.0);
  std::vector<std::uint32_t> order(p.size());
  std::iota(order.rbegin(), order.rend(), 0u);  // reversed: storage order would sum 0.3 first
  p.permute(order);
  const auto after = measure_bed_drift(p, 30.0);
  EXPECT_EQ(std::memcmp(&before.over_vx, &after.over_vx, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&before.base_vx, &after.base_vx, sizeof(double)), 0);
}

TEST(BedDrift, AnEmptyLayerGivesZeroAndACountOfZero) {
  const auto b = measure_bed_drift(scene(), 100.0);  // everything is below the centre
  EXPECT_EQ(b.over, 0u);
  EXPECT_EQ(b.over_vx, 0.0);
  EXPECT_EQ(b.base, 7u);  // the base now reaches y < 90: 3 base grains, the band grain, 3 overburden grains
}

}  // namespace
}  // namespace dragdem::observe

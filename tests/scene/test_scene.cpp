// The scene: the pour is overlap-free and complete, the free-surface
// estimate is right on a packing whose surface is known, and LAMMPS data
// files map onto roles.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "io/lammps_data.hpp"
#include "scene/scene.hpp"

namespace {

using namespace dragdem;

TEST(Pour, PlacesEveryGrainWithoutOverlapAroundTheIntruder) {
  scene::BedParams bed;
  bed.width = 30;
  bed.grains = 700;
  scene::Placement pl;
  pl.shape = body::default_shape("S6");
  pl.depth = 8;
  const auto sc = scene::pour(bed, pl);
  const Particles& ps = sc.particles;
  EXPECT_EQ(ps.count(Role::Grain), 700u);
  EXPECT_EQ(ps.count(Role::Wall), 30u);
  EXPECT_EQ(ps.count(Role::Intruder), body::build_surface_disks(pl.shape).centres.size());
  EXPECT_NEAR(sc.intruder.centre.y, sc.expected_surface - 8, 1e-12);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ASSERT_GE(ps.x[i], 0.0);
    ASSERT_LT(ps.x[i], bed.width);
    if (ps.role[i] == Role::Grain) {
      EXPECT_GE(ps.radius[i], 0.45);
      EXPECT_LE(ps.radius[i], 0.55);
    }
    for (std::size_t j = i + 1; j < ps.size(); ++j) {
      if (ps.role[i] != Role::Grain && ps.role[j] != Role::Grain) continue;
      double dx = ps.x[i] - ps.x[j];
      dx -= bed.width * std::round(dx / bed.width);
      const double d = std::hypot(dx, ps.y[i] - ps.y[j]);
      ASSERT_GE(d, ps.radius[i] + ps.radius[j]) << "disks " << i << " and " << j << " overlap";
    }
  }
}

TEST(Pour, SameSeedSameBedOtherSeedOtherBed) {
  scene::BedParams bed;
  bed.grains = 200;
  scene::Placement pl;
  pl.shape = body::with_size(body::default_shape("S3"), 4, 4);
  pl.depth = 1;
  const auto a = scene::pour(bed, pl), b = scene::pour(bed, pl);
  bed.seed = 2;
  const auto c = scene::pour(bed, pl);
  EXPECT_EQ(a.particles.x, b.particles.x);
  EXPECT_EQ(a.particles.radius, b.particles.radius);
  EXPECT_NE(a.particles.radius, c.particles.radius);
}

TEST(Pour, RejectsAnIntruderThatWouldTouchTheWall) {
  scene::BedParams bed;
  bed.grains = 200;
  scene::Placement pl;
  pl.shape = body::default_shape("S1");
  pl.depth = 50;
  EXPECT_THROW(scene::pour(bed, pl), Error);
}

TEST(FreeSurface, HexagonalPackingOfKnownHeight) {
  // Equal disks (d = 1) on a triangular lattice filling 0 < y < ~40: the
  // packing fraction is pi / (2 sqrt 3) and the top is the last row + 0.5.
  Particles ps;
  const double W = 40, dy = std::sqrt(3.0) / 2;
  double top = 0;
  for (int row = 0; row < 46; ++row)
    for (int col = 0; col < 40; ++col) {
      const double y = 0.5 + row * dy;
      ps.add({.x = col + (row % 2 ? 0.5 : 0.0) + 0.25, .y = y, .radius = 0.5}, 1.0);
      top = std::max(top, y + 0.5);
    }
  const auto s = scene::free_surface(ps, W);
  EXPECT_NEAR(s.bulk_packing, std::numbers::pi / (2 * std::sqrt(3.0)), 0.01);
  // The half-bulk level lies in the top row, between its centre line and its top.
  EXPECT_GT(s.height, top - 0.5);
  EXPECT_LT(s.height, top);
}

TEST(FromLammps, MapsTypesToRolesAndKeepsMasses) {
  const auto data = io::read_lammps_data(std::string(DRAGDEM_FIXTURES) + "/io/lmp_sphere2d.data");
  const auto sc = scene::from_lammps(data, {{1}, {2}, {3}}, "lmp_sphere2d.data");
  const Particles& ps = sc.particles;
  std::size_t grains = 0, walls = 0, disks = 0;
  for (const auto& a : data.atoms) (a.type == 1 ? grains : a.type == 2 ? walls : disks)++;
  EXPECT_EQ(ps.count(Role::Grain), grains);
  EXPECT_EQ(ps.count(Role::Wall), walls);
  EXPECT_EQ(sc.intruder.disk_ids.size(), disks);
  for (std::size_t k = 0; k < data.atoms.size(); ++k) {
    const auto s = ps.index_of_id(static_cast<std::uint32_t>(k));
    EXPECT_EQ(ps.mass[s], data.atoms[k].mass);
    EXPECT_EQ(ps.radius[s], 0.5 * data.atoms[k].diameter);
    if (data.atoms[k].type == 1) {
      EXPECT_EQ(ps.vx[s], data.atoms[k].vx);
      EXPECT_EQ(ps.omega[s], data.atoms[k].wz);
    }
  }
  // The intruder's centre is the centroid of its disks; offsets sum to zero.
  double sx = 0, sy = 0;
  for (auto o : sc.intruder.offsets) {
    sx += o.x;
    sy += o.y;
  }
  EXPECT_NEAR(sx, 0, 1e-9);
  EXPECT_NEAR(sy, 0, 1e-9);
  EXPECT_THROW(scene::from_lammps(data, {{1}, {2}, {}}, "x"), Error);      // no intruder
  EXPECT_THROW(scene::from_lammps(data, {{1}, {}, {3}}, "x"), Error);      // type 2 unmapped
  EXPECT_THROW(scene::from_lammps(data, {{1, 2}, {2}, {3}}, "x"), Error);  // two roles
}

}  // namespace

// A bed tiled k times in x behaves, copy by copy, as the bed it was made of:
// the same contacts, the same histories, the same forces (to rounding: the
// copies' coordinates differ by multiples of the box width).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "config/config.hpp"
#include "tiny_bed.hpp"
#include "core/error.hpp"
#include "config/time_step.hpp"
#include "run/bed.hpp"
#include "run/drag_run.hpp"
#include "run/engine_setup.hpp"
#include "scene/tile.hpp"

namespace {

using namespace dragdem;
namespace fs = std::filesystem;

// One folder per process: ctest runs each test of the suite as its own
// process, in parallel, and each suite set-up and tear-down removes it.
const fs::path kRoot = fs::temp_directory_path() / ("dragdem-tile-test-" + std::to_string(getpid()));

config::Config tiny() { return dragdem::testing::tiny_bed("tile"); }

class Tile : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(kRoot);
    std::string origin;
    run::RunOptions o;
    o.quiet = true;
    bed_ = new io::Checkpoint(run::obtain_bed(tiny(), o.bed, o.quiet, origin));
  }
  static void TearDownTestSuite() {
    delete bed_;
    fs::remove_all(kRoot);
  }
  static std::unique_ptr<engine::Engine> engine(const io::Checkpoint& ck) {
    const auto c = tiny();
    const auto ts = config::choose_time_step(c, c.intruder.velocity + c.time.impact_margin);
    auto e = run::engine_from(ck, run::engine_params(c, ts.dt, ck.box_width));
    e->set_intruder_velocity(c.intruder.velocity, 0.0);
    return e;
  }
  static io::Checkpoint* bed_;
};
io::Checkpoint* Tile::bed_ = nullptr;

TEST_F(Tile, CopiesEveryDiskAndContactWithFreshIds) {
  const auto t = scene::tile_x(*bed_, 3);
  const std::size_t n = bed_->particles.size();
  ASSERT_EQ(t.particles.size(), 3 * n);
  EXPECT_DOUBLE_EQ(t.box_width, 3 * bed_->box_width);
  EXPECT_EQ(t.contacts.size(), 3 * bed_->contacts.size());
  EXPECT_EQ(t.particles.count(Role::Intruder), 3 * bed_->particles.count(Role::Intruder));
  for (std::size_t s = 0; s < t.particles.size(); ++s) {
    ASSERT_GE(t.particles.x[s], 0.0);
    ASSERT_LT(t.particles.x[s], t.box_width);
  }
}

TEST_F(Tile, EachCopyFeelsTheForcesOfTheOriginal) {
  ASSERT_GT(bed_->contacts.size(), 100u);
  auto one = engine(*bed_);
  // Restoring the histories throws if a saved contact is not in the new
  // neighbour list, so building the tiled engine checks the pairing too.
  auto three = engine(scene::tile_x(*bed_, 3));
  for (int k = 0; k < 20; ++k) {
    one->step();
    three->step();
  }
  const auto& p1 = one->particles();
  const auto& p3 = three->particles();
  const std::uint32_t n = static_cast<std::uint32_t>(p1.size());
  ASSERT_EQ(three->list().touching(), 3 * one->list().touching());
  double worst = 0, scale = 0;
  for (std::uint32_t id = 0; id < n; ++id) {
    const std::size_t a = p1.index_of_id(id);
    scale = std::max(scale, std::abs(p1.fy[a]));
    for (std::uint32_t c = 0; c < 3; ++c) {
      const std::size_t b = p3.index_of_id(c * n + id);
      worst = std::max({worst, std::abs(p3.fx[b] - p1.fx[a]), std::abs(p3.fy[b] - p1.fy[a])});
      ASSERT_NEAR(p3.y[b], p1.y[a], 1e-9);
    }
  }
  EXPECT_LT(worst, 1e-6 * scale) << "largest force difference " << worst << " (largest |fy| " << scale << ")";
}

TEST_F(Tile, RefusesNoCopiesAndAMovingIntruder) {
  EXPECT_THROW(scene::tile_x(*bed_, 0), Error);
  io::Checkpoint moving = *bed_;
  moving.motion.vx = 1.0;
  EXPECT_THROW(scene::tile_x(moving, 2), Error);
}

}  // namespace

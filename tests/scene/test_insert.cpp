// bed.placement = "inserted" (issue 32): an intruder placed into a bed
// poured once without it. The carving leaves no grain overlapping the body,
// puts the body at the asked depth below the bed's measured surface, shares
// one poured bed between shapes and depths, gives the same bed bit for bit
// however often the pour stopped and on any thread count, and refuses places
// outside the bed.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "body/shapes.hpp"
#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "run/bed.hpp"
#include "run/drag_run.hpp"
#include "scene/scene.hpp"
#include "tiny_bed.hpp"

namespace {

using namespace dragdem;
namespace fs = std::filesystem;

const fs::path kRoot = fs::temp_directory_path() / ("dragdem-insert-test-" + std::to_string(getpid()));

config::Config inserted(const std::string& cache) {
  auto c = dragdem::testing::tiny_bed("insert");
  c.bed.width = 16;
  c.bed.grains = 200;
  c.bed.placement = config::Placement::Inserted;
  c.bed.cache = (kRoot / cache).string();
  c.intruder.depth = 4;
  c.output.checkpoint_every = 0;
  return c;
}

run::PrepareOptions quiet(std::optional<std::int64_t> stop = {}) {
  run::PrepareOptions o;
  o.quiet = true;
  o.stop_at_step = stop;
  return o;
}

std::string state_of(io::Checkpoint ck) {
  ck.meta.erase("prepare_wall_seconds");
  ck.meta["base_bed"].erase("prepare_wall_seconds");
  return io::encode_checkpoint(ck);
}

fs::path base_file(const config::Config& c) {
  return fs::path(c.bed.cache) / ("bed-base-" + run::base_bed_key(c) + ".ckpt");
}

class Insert : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(kRoot);
    fs::create_directories(kRoot);
  }
  static void TearDownTestSuite() { fs::remove_all(kRoot); }
};

TEST_F(Insert, TheCarvedBedHasNoGrainOnTheBodyAndTheBodyAtItsDepth) {
  const auto c = inserted("carve");
  (void)run::prepare_bed(c, quiet());
  const auto base = io::read_checkpoint(base_file(c));
  ASSERT_EQ(base.meta.value("kind", ""), "base-bed");
  EXPECT_EQ(base.particles.count(Role::Intruder), 0u);
  const double surface = base.meta.at("surface_height").get<double>();
  const auto carved = scene::insert_intruder(base.particles, run::bed_params(c), run::placement(c), surface);
  const auto& in = carved.scene.intruder;
  EXPECT_DOUBLE_EQ(in.centre.y, surface - c.intruder.depth);
  EXPECT_DOUBLE_EQ(in.centre.x, 0.25 * c.bed.width);
  EXPECT_GT(carved.removed, 0u);
  const Particles& ps = carved.scene.particles;
  EXPECT_EQ(ps.count(Role::Grain) + carved.removed, base.particles.count(Role::Grain));
  EXPECT_EQ(ps.count(Role::Wall), base.particles.count(Role::Wall));
  for (std::size_t k = 0; k < ps.size(); ++k) {
    if (ps.role[k] != Role::Grain) continue;
    double dx = ps.x[k] - in.centre.x;
    dx -= c.bed.width * std::round(dx / c.bed.width);
    EXPECT_GE(body::signed_distance(in.shape, {dx, ps.y[k] - in.centre.y}), ps.radius[k]) << "grain id " << ps.id[k];
  }
}

TEST_F(Insert, TheSettledBedRecordsItsPlacementAndItsShareOfTheBase) {
  const auto c = inserted("meta");
  const auto bed = run::prepare_bed(c, quiet());
  EXPECT_EQ(bed.meta.value("placement", ""), "inserted");
  EXPECT_TRUE(bed.meta.value("settled", false));
  EXPECT_EQ(bed.meta.at("base_bed").value("key", ""), run::base_bed_key(c));
  EXPECT_EQ(bed.meta.value("bed_key", ""), run::bed_key(c));
  EXPECT_EQ(bed.particles.count(Role::Intruder), run::usable_intruder(bed, "test").disk_ids.size());
  // The grains over the carved gap settle onto the body: the depth moves by a fraction of a diameter.
  EXPECT_NEAR(bed.meta.at("depth").get<double>(), c.intruder.depth, 0.5);
}

TEST_F(Insert, ShapesAndDepthsShareOneBaseBed) {
  const auto s3 = inserted("shared");
  auto s1 = s3;
  s1.intruder.shape = "S1";
  s1.intruder.depth = 5;
  EXPECT_EQ(run::base_bed_key(s1), run::base_bed_key(s3)) << "the shared bed is the intruder's no matter";
  EXPECT_NE(run::bed_key(s1), run::bed_key(s3));
  auto poured = s3;
  poured.bed.placement = config::Placement::Poured;
  EXPECT_NE(run::bed_key(poured), run::bed_key(s3)) << "an inserted bed is not a poured one";
  auto other_mu = s3;
  other_mu.material.contact.mu = 0.5;
  EXPECT_NE(run::base_bed_key(other_mu), run::base_bed_key(s3));
  (void)run::prepare_bed(s3, quiet());
  const auto written = fs::last_write_time(base_file(s3));
  (void)run::prepare_bed(s1, quiet());
  EXPECT_EQ(fs::last_write_time(base_file(s1)), written) << "the second shape poured the shared bed again";
}

// bed.insert_damping: the carving's settle damped in its own window. Set,
// it makes another carved bed from the same shared bed; the bed still
// settles only after the window, undamped, and keeps the body at its depth.
TEST_F(Insert, ADampedCarvingIsAnotherBedFromTheSameSharedBedAndSettlesAfterItsWindow) {
  const auto plain = inserted("damped");
  auto damped = plain;
  damped.bed.insert_damping = 5;
  damped.bed.insert_damping_from = 0.5;
  damped.bed.insert_damping_until = 2;
  EXPECT_EQ(run::base_bed_key(damped), run::base_bed_key(plain));
  EXPECT_NE(run::bed_key(damped), run::bed_key(plain));
  auto unset = plain;
  unset.bed.insert_damping_from = 1;  // the window alone, without damping, changes nothing
  EXPECT_EQ(run::bed_key(unset), run::bed_key(plain));
  const auto bed = run::prepare_bed(damped, quiet());
  EXPECT_TRUE(bed.meta.value("settled", false));
  EXPECT_GT(bed.meta.at("settle_time").get<double>(), damped.bed.insert_damping_until) << "settled while damped";
  EXPECT_NEAR(bed.meta.at("depth").get<double>(), damped.intruder.depth, 0.5);
  const auto undamped = run::prepare_bed(plain, quiet());
  EXPECT_FALSE(state_of(bed) == state_of(undamped)) << "the damping did nothing";
}

TEST_F(Insert, AStoppedPourOrAnotherThreadCountGivesTheSameBed) {
  const auto c = inserted("straight");
  const auto straight = run::prepare_bed(c, quiet());
  auto stopped = inserted("stopped");
  stopped.output.checkpoint_every = 0;
  EXPECT_THROW(run::prepare_bed(stopped, quiet(std::int64_t{300})), run::Interrupted);
  ASSERT_TRUE(fs::exists(run::pour_file_of(base_file(stopped)))) << "the shared bed's pour is kept";
  const auto resumed = run::prepare_bed(stopped, quiet());
  EXPECT_TRUE(state_of(resumed) == state_of(straight)) << "a stopped pour gave another carved bed";
  auto two = inserted("threads");
  two.run.threads = 2;
  auto one = inserted("threads");
  one.run.threads = 1;
  EXPECT_TRUE(state_of(run::prepare_bed(two, quiet())) == state_of(run::prepare_bed(one, quiet())));
}

TEST_F(Insert, PlacesOutsideTheBedAreRefusedNamingTheKey) {
  auto above = inserted("refuse");
  above.intruder.y = 1000;
  auto deep = inserted("refuse");
  deep.intruder.depth = 100;
  auto long_body = inserted("refuse");
  long_body.intruder.length_x = 12;
  long_body.intruder.length_y = 12;
  for (const auto& [c, words] : {std::pair{above, "intruder.y = 1000"}, std::pair{deep, "intruder.depth = 100"},
                                 std::pair{long_body, "bed.width = 16"}}) {
    try {
      (void)run::prepare_bed(c, quiet());
      ADD_FAILURE() << "accepted: " << words;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  }
  EXPECT_FALSE(fs::exists(base_file(above))) << "a refused place poured the shared bed first";
}

}  // namespace

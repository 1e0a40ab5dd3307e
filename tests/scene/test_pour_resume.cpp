// A pour stopped (as on SIGINT) and prepared again continues from its pour
// checkpoint and gives the bed, bit for bit, that a pour which never stopped
// gives: a 63000-grain bed settles for an hour, and a stopped sweep must not
// pour it again from the start.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "core/error.hpp"
#include "fmt/format.h"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "run/bed.hpp"
#include "run/drag_run.hpp"
#include "run/engine_setup.hpp"
#include "scene/scene.hpp"
#include "tiny_bed.hpp"

namespace {

using namespace dragdem;
namespace fs = std::filesystem;

const fs::path kRoot = fs::temp_directory_path() / ("dragdem-pour-test-" + std::to_string(getpid()));

config::Config tiny() {
  // Smaller than the shared tiny bed: these tests pour it a dozen times, under the sanitizers too.
  auto c = dragdem::testing::tiny_bed("pour");
  c.bed.width = 12;
  c.bed.grains = 100;
  c.intruder.length_x = 2;
  c.intruder.length_y = 2;
  c.intruder.depth = 2;
  c.output.checkpoint_every = 0;
  return c;
}

run::PrepareOptions stopping_at(std::optional<std::int64_t> step, const fs::path& pour) {
  run::PrepareOptions o;
  o.quiet = true;
  o.pour_file = pour;
  o.stop_at_step = step;
  return o;
}

// The state and the physics' metadata; the wall time differs from run to run.
std::string state_of(io::Checkpoint ck) {
  for (const char* k : {"prepare_wall_seconds"}) ck.meta.erase(k);
  return io::encode_checkpoint(ck);
}

class PourResume : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(kRoot);
    fs::create_directories(kRoot);
  }
  static void TearDownTestSuite() { fs::remove_all(kRoot); }
};

TEST_F(PourResume, AStoppedPourContinuesToTheSameBed) {
  const auto straight = run::prepare_bed(tiny(), stopping_at({}, {}));
  const auto check_steps = [&] { return std::llround(tiny().bed.settle_check / straight.dt); };
  ASSERT_TRUE(straight.meta.value("settled", false));
  ASSERT_GT(straight.step, 3 * check_steps()) << "the pour must settle over several checks for this test";
  // Exactly on the last check before it settled, and twice in a row, the first between two checks.
  const std::int64_t between = check_steps() + check_steps() / 3, on = straight.step - check_steps();
  for (const auto& stops : std::vector<std::vector<std::int64_t>>{{on}, {between, on + 5}}) {
    SCOPED_TRACE(stops.front());
    const fs::path pour = kRoot / fmt::format("bed-{}.pour.ckpt", stops.size() * 1000 + stops.front());
    for (auto s : stops) {
      EXPECT_THROW(run::prepare_bed(tiny(), stopping_at(s, pour)), run::Interrupted);
      ASSERT_TRUE(fs::exists(pour));
      EXPECT_EQ(io::read_checkpoint(pour).step, s);
    }
    const auto resumed = run::prepare_bed(tiny(), stopping_at({}, pour));
    EXPECT_EQ(resumed.step, straight.step);
    EXPECT_EQ(resumed.meta["settle_time"], straight.meta["settle_time"]);
    EXPECT_TRUE(state_of(resumed) == state_of(straight)) << "the continued pour differs from the straight one";
  }
}

// The settle itself: stopped exactly on a check step and continued, it makes
// the same checks at the same times as one that never stopped.
TEST_F(PourResume, AContinuedSettleChecksOnTheSameSteps) {
  const auto c = tiny();
  // The pour's own time step, from a pour stopped at once.
  const fs::path first_step = kRoot / "first-step.pour.ckpt";
  EXPECT_THROW(run::prepare_bed(c, stopping_at(1, first_step)), run::Interrupted);
  const double dt = io::read_checkpoint(first_step).dt;
  auto fresh = [&] {
    auto sc = scene::pour(run::bed_params(c), run::placement(c));
    auto ep = run::engine_params(c, dt, c.bed.width);
    ep.y_ceiling = run::top_of(sc.particles) + 100;
    auto e = std::make_unique<engine::Engine>(std::move(sc.particles), ep);
    e->setup();
    return std::pair{std::move(e), ep};
  };
  const scene::SettleParams sp{c.bed.settle_ke, 1e-3, c.bed.settle_check, c.bed.settle_max_time};
  std::vector<double> once, parts;
  scene::SettleHooks hooks;
  hooks.at_check = [&](const scene::SettleResult& r) { once.push_back(r.time); };
  auto [a, ep] = fresh();
  const auto ra = scene::settle(*a, sp, hooks);
  ASSERT_EQ(ra.outcome, scene::SettleOutcome::Settled);
  ASSERT_GE(once.size(), 3u);

  auto [b, ep_b] = fresh();
  const std::int64_t on = std::llround(once[1] / dt);  // the second check's step
  hooks.at_check = [&](const scene::SettleResult& r) { parts.push_back(r.time); };
  hooks.stop = [&, e = b.get()] { return e->step_count() == on; };
  const auto first = scene::settle(*b, sp, hooks);
  ASSERT_EQ(first.outcome, scene::SettleOutcome::Stopped);
  auto cont = run::engine_from(run::checkpoint_of(*b, {}), ep_b);
  hooks.stop = {};
  hooks.resume = first.state;
  const auto rb = scene::settle(*cont, sp, hooks);
  EXPECT_EQ(parts, once);
  EXPECT_EQ(rb.outcome, ra.outcome);
  EXPECT_EQ(rb.time, ra.time);
  EXPECT_EQ(rb.ke_per_grain, ra.ke_per_grain);
}

// A settle window: settled only once every check over the window passed, and
// a pour stopped inside that passing run carries it and ends on the same bed.
TEST_F(PourResume, AWindowedSettleWaitsOutItsWindowAndContinuesToTheSameBed) {
  auto windowed = tiny();
  windowed.bed.settle_window = 1.0;
  EXPECT_NE(run::bed_key(windowed), run::bed_key(tiny())) << "a window makes another bed";
  const auto one_check = run::prepare_bed(tiny(), stopping_at({}, {}));
  const auto straight = run::prepare_bed(windowed, stopping_at({}, {}));
  ASSERT_TRUE(straight.meta.value("settled", false));
  const auto window = std::llround(windowed.bed.settle_window / straight.dt);
  // No passing check comes before the first one, where the one-check settle ended.
  EXPECT_GE(straight.step, one_check.step + window);
  const fs::path pour = kRoot / "windowed.pour.ckpt";
  EXPECT_THROW(run::prepare_bed(windowed, stopping_at(straight.step - window / 2, pour)), run::Interrupted);
  EXPECT_TRUE(io::read_checkpoint(pour).meta.contains("quiet_since")) << "stopped inside the passing run";
  const auto resumed = run::prepare_bed(windowed, stopping_at({}, pour));
  EXPECT_EQ(resumed.step, straight.step);
  EXPECT_TRUE(state_of(resumed) == state_of(straight)) << "the continued windowed pour differs from the straight one";
}

// Damping during the preparation (bed.settle_damping): a bed stopped inside
// the damped window continues to the same bed, none settles while damped,
// and the bed comes out with the undamped one's surface and packing.
TEST_F(PourResume, ADampedPourEndsOnTheUndampedBedsSurfaceAndContinuesToTheSameBed) {
  const auto plain = run::prepare_bed(tiny(), stopping_at({}, {}));
  auto damped = tiny();
  // After the grains have landed and packed (started at t = 2, during the fall, it froze this
  // bed 3 % looser): from 60 % of the undamped bed's settling time, for 4 time units.
  const double t_plain = plain.meta.at("settle_time").get<double>();
  damped.bed.settle_damping = 5;
  damped.bed.settle_damping_from = 0.6 * t_plain;
  damped.bed.settle_damping_until = 0.6 * t_plain + 4;
  EXPECT_NE(run::bed_key(damped), run::bed_key(tiny()));
  const auto straight = run::prepare_bed(damped, stopping_at({}, {}));
  ASSERT_TRUE(straight.meta.value("settled", false));
  EXPECT_GT(straight.meta.at("settle_time").get<double>(), damped.bed.settle_damping_until) << "settled while damped";
  EXPECT_NEAR(straight.meta.at("surface_height").get<double>(), plain.meta.at("surface_height").get<double>(), 0.3);
  EXPECT_NEAR(straight.meta.at("bulk_packing").get<double>(), plain.meta.at("bulk_packing").get<double>(), 0.02);
  const fs::path pour = kRoot / "damped.pour.ckpt";
  const auto inside = std::llround((damped.bed.settle_damping_from + 2) / straight.dt);
  EXPECT_THROW(run::prepare_bed(damped, stopping_at(inside, pour)), run::Interrupted);
  const auto resumed = run::prepare_bed(damped, stopping_at({}, pour));
  EXPECT_TRUE(state_of(resumed) == state_of(straight)) << "a damped pour stopped inside its window went elsewhere";
}

TEST_F(PourResume, StoringTheBedRemovesItsPourCheckpoint) {
  const fs::path bed = kRoot / "stored" / "bed-x.ckpt";
  fs::create_directories(bed.parent_path());
  const fs::path pour = run::pour_file_of(bed);
  EXPECT_EQ(pour.filename(), "bed-x.pour.ckpt");
  EXPECT_THROW(run::prepare_bed(tiny(), stopping_at(40, pour)), run::Interrupted);
  ASSERT_TRUE(fs::exists(pour));
  run::store_bed(run::prepare_bed(tiny(), stopping_at({}, pour)), tiny(), bed);
  EXPECT_TRUE(fs::exists(bed));
  EXPECT_FALSE(fs::exists(pour)) << "a finished pour leaves only its bed";
}

// Another bed's pour under this bed's name is not continued: it is moved
// aside, byte for byte (issue 34, defect 20: it used to fail every
// preparation of the bed), and the bed poured from the start.
TEST_F(PourResume, APourOfAnotherBedIsKeptAsideAndThisBedPouredFromTheStart) {
  const fs::path pour = kRoot / "other.pour.ckpt";
  auto other = tiny();
  other.run.seed = 7;
  EXPECT_THROW(run::prepare_bed(other, stopping_at(40, pour)), run::Interrupted);
  const auto before = io::read_file(pour);
  const auto bed = run::prepare_bed(tiny(), stopping_at({}, pour));
  EXPECT_TRUE(state_of(bed) == state_of(run::prepare_bed(tiny(), stopping_at({}, {}))))
      << "not this bed's pour from the start";
  EXPECT_EQ(io::read_file(pour.string() + ".corrupt-1"), before);
}

}  // namespace

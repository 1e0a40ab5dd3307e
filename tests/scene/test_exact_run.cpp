// Drag runs with intruder.surface = "exact", end to end: through the library for every shape
// (a tiny bed each), stopped and resumed byte for byte, through the `dragdem run` and
// `dragdem sweep` commands, and the refusals when a bed and a configuration disagree on the
// surface.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <optional>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "config/config.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "run/bed.hpp"
#include "run/drag_run.hpp"
#include "run_to.hpp"
#include "tiny_bed.hpp"

namespace {

using namespace dragdem;
namespace fs = std::filesystem;

const fs::path kRoot = fs::temp_directory_path() / ("dragdem-exact-test-" + std::to_string(getpid()));

config::Config tiny_exact(const std::string& shape) {
  auto c = dragdem::testing::tiny_bed("exact-" + shape);
  c.intruder.shape = shape;
  c.intruder.surface = body::SurfaceKind::Exact;
  c.intruder.length_x.reset();  // the shapes' own proportions, scaled below
  c.intruder.length_y.reset();
  c.intruder.travel = 1.5;
  c.output.checkpoint_every = 0;
  return c;
}

using dragdem::testing::run_to;

class ExactRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { fs::remove_all(kRoot); }
  static void TearDownTestSuite() { fs::remove_all(kRoot); }
};

// A 4 d version of each shape (S2, S4 8 x 4; S5 2.7 x 4; the triangles of side 4).
config::Config scaled(const std::string& shape) {
  auto c = tiny_exact(shape);
  const double s = 0.4;
  if (shape == "S2" || shape == "S4") c.intruder.length_x = 20 * s;
  else if (shape == "S5") c.intruder.length_x = 6.7 * s;
  else if (shape == "S6" || shape == "S7") c.intruder.length_x = 5 * std::sqrt(3.0) * s;
  else c.intruder.length_x = 10 * s;
  c.intruder.length_y = 10 * s;
  return c;
}

TEST_F(ExactRun, EveryShapeDragsWithPositiveDragAndContacts) {
  for (const std::string shape : {"S1", "S2", "S3", "S4", "S5", "S6", "S7"}) {
    SCOPED_TRACE(shape);
    const auto s = run_to(scaled(shape), kRoot / ("every-" + shape));
    EXPECT_EQ(s.at("status"), "ok");
    const double fd = s.at("means").at("F_D").at("mean").get<double>(), n = s.at("means").at("N").at("mean").get<double>();
    EXPECT_GT(fd, 0.0) << s.dump();
    EXPECT_GT(n, 0.1) << s.dump();  // a 4 d body in 300 grains: about one contact at a time
    // The angular profile has contacts ahead of the body (theta near 0).
    EXPECT_GT(io::read_file(kRoot / ("every-" + shape) / "profile_theta.csv").size(), 100u);
  }
}

TEST_F(ExactRun, StoppedAndResumedTheSeriesIsByteIdentical) {
  const auto c = scaled("S6");
  const auto straight = run_to(c, kRoot / "straight");
  const fs::path dir = kRoot / "stopped";
  EXPECT_THROW(run_to(c, dir, 2345), run::Interrupted);
  ASSERT_TRUE(fs::exists(dir / "checkpoint.ckpt"));
  run::RunOptions o;
  o.resume = dir;
  o.quiet = true;
  const auto s = run::run_drag({}, o);
  EXPECT_EQ(io::read_file(dir / "series.csv"), io::read_file(kRoot / "straight" / "series.csv"));
  EXPECT_EQ(io::read_file(dir / "profile_theta.csv"), io::read_file(kRoot / "straight" / "profile_theta.csv"));
  EXPECT_EQ(s["means"], straight["means"]);
}

TEST_F(ExactRun, ABedOfTheOtherSurfaceIsRefused) {
  auto exact = scaled("S1");
  (void)run_to(exact, kRoot / "first");
  // The cached exact bed, given to a particle-built run: refused with both surfaces named.
  auto particles = exact;
  particles.intruder.surface = body::SurfaceKind::Particles;
  run::RunOptions o;
  o.output = kRoot / "mismatch";
  o.quiet = true;
  const fs::path bed = fs::path(exact.bed.cache) / ("bed-" + run::bed_key(exact) + ".ckpt");
  ASSERT_TRUE(fs::exists(bed)) << bed;
  o.bed = bed;
  try {
    (void)run::run_drag(particles, o);
    ADD_FAILURE() << "a particles run accepted an exact bed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("intruder.surface = \"exact\""), std::string::npos) << e.what();
  }
}

TEST_F(ExactRun, TheCommandLineRunsAnExactDrag) {
  const fs::path dir = kRoot / "cli";
  fs::create_directories(dir);
  const std::string toml = R"([run]
name = "cli"
threads = 1
[bed]
width = 20
grains = 300
cache = "beds"
[intruder]
shape = "S7"
surface = "exact"
corner_radius = 0.1
length_x = 3.4641016151377544
length_y = 4
depth = 4
travel = 1
[output]
progress_every = 0
checkpoint_every = 0
)";
  io::write_file_atomically(dir / "c.toml", toml);
  const std::string cmd = "cd '" + dir.string() + "' && '" + DRAGDEM_CLI + "' run c.toml -q -o out > log.txt 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << io::read_file(dir / "log.txt");
  const std::string summary = io::read_file(dir / "out" / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"ok\""), std::string::npos) << summary;
  EXPECT_NE(io::read_file(dir / "out" / "config.toml").find("surface = \"exact\""), std::string::npos);
  // A corner radius that swallows the triangle is refused, naming the key (exit 1, bad input).
  io::write_file_atomically(dir / "bad.toml", toml.substr(0, toml.find("corner_radius")) + "corner_radius = 2\n" +
                                                  toml.substr(toml.find("length_x")));
  const std::string bad = "cd '" + dir.string() + "' && '" + DRAGDEM_CLI + "' run bad.toml -q -o bad > bad.txt 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(bad.c_str())), 1);
  EXPECT_NE(io::read_file(dir / "bad.txt").find("intruder.corner_radius = 2 is too large"), std::string::npos)
      << io::read_file(dir / "bad.txt");
}

TEST_F(ExactRun, ASweepRunsExactCases) {
  const fs::path dir = kRoot / "sweep";
  fs::create_directories(dir);
  io::write_file_atomically(dir / "c.toml", R"([campaign]
name = "exact-sweep"
output = "out"
jobs = 1
threads_per_case = 1

[base]
bed.width = 20
bed.grains = 250
intruder.surface = "exact"
intruder.length_x = 4
intruder.length_y = 4
intruder.travel = 1

[[grid]]
name = "velocity"
shapes = ["S1", "S4"]
mu = [0.1]
velocities = [2.0]
depths = [4.0]
)");
  const std::string cmd = "cd '" + dir.string() + "' && '" + DRAGDEM_CLI + "' sweep c.toml > log.txt 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << io::read_file(dir / "log.txt");
  int done = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir / "out"))
    if (e.path().filename() == "summary.json") {
      EXPECT_NE(io::read_file(e.path()).find("\"status\": \"ok\""), std::string::npos) << e.path();
      EXPECT_NE(io::read_file(e.path().parent_path() / "config.toml").find("surface = \"exact\""), std::string::npos);
      ++done;
    }
  EXPECT_EQ(done, 2) << io::read_file(dir / "log.txt");
}

}  // namespace

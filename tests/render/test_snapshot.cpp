// dragdem snapshot: PNG images of a tiny drag run (its final state and its
// dump frames) of the size asked for, showing the intruder's disks, its
// outline and coloured grains where the geometry says they are; the viridis
// colour map; and a clear message with exit code 1 for every bad input.
//
// One tiny run (120 grains in a 12 d box, a disk intruder of diameter 3, a
// 0.5 d drag with 4 dump frames, well under a second) is made through the
// real `dragdem` binary and shared by every test.
#include <cairo.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "fmt/format.h"
#include "io/lammps_dump.hpp"
#include "render/snapshot.hpp"
#include "report/report.hpp"
#include "scene/scene.hpp"

#include "../support/command.hpp"
#include "../support/temp_dir.hpp"
#include "../support/text.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace dragdem;

namespace {

using Result = dragdem::testing::CommandResult;
using dragdem::testing::quote;
using dragdem::testing::slurp;

const char* kTinyRun = R"([run]
name = "tiny"
[bed]
width = 12
grains = 120
settle_max_time = 3
allow_unsettled = true
cache = ""
[intruder]
shape = "S3"
length_x = 3
length_y = 3
depth = 4
travel = 0.5
[output]
progress_every = 0
dump_every = 500
)";

// An RGB24 image read back with cairo.
class Image {
 public:
  explicit Image(const fs::path& png)
      : s_(cairo_image_surface_create_from_png(png.c_str()), cairo_surface_destroy) {}
  bool ok() const { return cairo_surface_status(s_.get()) == CAIRO_STATUS_SUCCESS; }
  int width() const { return cairo_image_surface_get_width(s_.get()); }
  int height() const { return cairo_image_surface_get_height(s_.get()); }
  render::Rgb at(int px, int py) const {
    const unsigned char* row = cairo_image_surface_get_data(s_.get()) + py * cairo_image_surface_get_stride(s_.get());
    std::uint32_t v;
    std::memcpy(&v, row + 4 * px, 4);
    return {((v >> 16) & 0xff) / 255.0, ((v >> 8) & 0xff) / 255.0, (v & 0xff) / 255.0};
  }

 private:
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> s_;
};

bool white(render::Rgb c) { return c.r > 0.99 && c.g > 0.99 && c.b > 0.99; }

class Snapshot : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = dragdem::testing::make_temp_dir("snapshot");
    std::ofstream(root_ / "tiny.toml") << kTinyRun;
    const auto r = cli({"run", "tiny.toml", "-o", "run", "-q", "-j", "1"});
    ASSERT_EQ(r.code, 0) << r;
    ASSERT_TRUE(fs::exists(root_ / "run" / "dump.lammpstrj")) << r;
  }
  static void TearDownTestSuite() { dragdem::testing::finish_temp_dir(root_, dragdem::testing::suite_failed()); }
  void SetUp() override {
    if (root_.empty() || !fs::exists(run_dir() / "final.ckpt")) GTEST_SKIP() << "the tiny run failed";
    std::error_code ec;
    fs::remove_all(run_dir() / "snapshots", ec);
  }

  // Runs dragdem with `args` in the suite's directory.
  static Result cli(const std::vector<std::string>& args) {
    return dragdem::testing::run_in(root_, DRAGDEM_CLI, args, root_ / "output.txt", 120);
  }
  static fs::path run_dir() { return root_ / "run"; }
  static fs::path root() { return root_; }

  // Exit code 1 and every needle in the message.
  static ::testing::AssertionResult rejected(const Result& r, const std::vector<std::string>& needles) {
    if (r.code != 1) return ::testing::AssertionFailure() << "expected exit code 1; " << r;
    for (const auto& n : needles)
      if (r.output.find(n) == std::string::npos)
        return ::testing::AssertionFailure() << "the message lacks \"" << n << "\"; " << r;
    return ::testing::AssertionSuccess();
  }

 private:
  static fs::path root_;
};

fs::path Snapshot::root_;

// Pixel of the plane point (x, y) in an image of region r.
struct Pixel {
  int x, y;
};
Pixel pixel_of(const render::Region& r, const render::ImageSize& s, double x, double y) {
  const double scale = s.width / (r.x1 - r.x0);
  return {static_cast<int>(std::floor((x - r.x0) * scale)), static_cast<int>(std::floor(s.map_height - (y - r.y0) * scale))};
}

// ------------------------------------------------------------ the colour map

TEST(Viridis, EndpointsAreViridisDarkBlueAndYellow) {
  const auto lo = render::viridis(0), hi = render::viridis(1), mid = render::viridis(0.5);
  EXPECT_NEAR(lo.r, 0x44 / 255.0, 1e-12);
  EXPECT_NEAR(lo.g, 0x01 / 255.0, 1e-12);
  EXPECT_NEAR(lo.b, 0x54 / 255.0, 1e-12);
  EXPECT_NEAR(hi.r, 0xFD / 255.0, 1e-12);
  EXPECT_NEAR(hi.g, 0xE7 / 255.0, 1e-12);
  EXPECT_NEAR(hi.b, 0x25 / 255.0, 1e-12);
  EXPECT_NEAR(mid.g, 0x90 / 255.0, 1e-12);  // the teal middle of viridis
  EXPECT_GT(mid.g, mid.r);
}

TEST(Viridis, ClampsOutOfRangeAndNaN) {
  const auto lo = render::viridis(0), hi = render::viridis(1);
  for (double s : {-1.0, -1e300, std::nan("")}) EXPECT_EQ(render::viridis(s).r, lo.r) << s;
  for (double s : {1.0 + 1e-9, 7.0, 1e300}) EXPECT_EQ(render::viridis(s).b, hi.b) << s;
}

TEST(Viridis, LuminanceRisesMonotonically) {
  double prev = -1;
  for (int k = 0; k <= 1000; ++k) {
    const double l = render::luminance(render::viridis(k / 1000.0));
    EXPECT_GT(l, prev) << "at s = " << k / 1000.0;
    prev = l;
  }
  EXPECT_GT(render::luminance(render::viridis(1)) - render::luminance(render::viridis(0)), 0.7);
}

// ------------------------------------------------------------ images

// An exact square is drawn with the rounded corners the grains touch: its
// farthest point from the centre is the corner arc's, short of the sharp
// corner by rc (sqrt 2 - 1); the particle-built one keeps the nominal corner.
TEST(SnapshotOutline, AnExactSurfaceIsDrawnWithItsRoundedCorners) {
  scene::Intruder in;
  in.shape = body::with_size(body::default_shape("S1"), 4, 4);
  in.surface = body::SurfaceKind::Exact;
  in.corner_radius = 0.5;
  auto farthest = [](const std::vector<Vec2>& pts) {
    double m = 0;
    for (const auto& p : pts) m = std::max(m, std::hypot(p.x, p.y));
    return m;
  };
  const auto exact = render::drawn_outline(in);
  ASSERT_FALSE(exact.empty());
  EXPECT_NEAR(farthest(exact), 2 * std::sqrt(2.0) - 0.5 * (std::sqrt(2.0) - 1), 1e-2);
  in.surface = body::SurfaceKind::Particles;
  EXPECT_NEAR(farthest(render::drawn_outline(in)), 2 * std::sqrt(2.0), 1e-9);
  in.shape.id = "imported";
  EXPECT_TRUE(render::drawn_outline(in).empty());
}

TEST_F(Snapshot, FinalStateImageHasTheRequestedSizeAndShowsTheIntruder) {
  const auto r = cli({"snapshot", "run", "--width", "320"});
  ASSERT_EQ(r.code, 0) << r;
  const fs::path png = run_dir() / "snapshots" / "final.png";
  EXPECT_THAT(r.output, HasSubstr(png.filename().string()));
  const auto size = report::png_size(png);
  ASSERT_TRUE(size) << "not a PNG: " << png;

  const auto run = render::read_run(run_dir());
  const auto f = render::frame_from_checkpoint(run);
  const auto region = render::region_around(f, 6.0);  // the default: half the 12 d box
  const auto expect = render::image_size(region, 320);
  EXPECT_EQ(size->width, 320);
  EXPECT_EQ(size->height, expect.height);
  EXPECT_GT(expect.map_height, 100);

  const Image img(png);
  ASSERT_TRUE(img.ok());
  // The first surface disk is dark grey, the outline's front point red, the
  // hollow middle of the ring white.
  const auto in = run.final_state.meta.at("intruder");
  const double ox = in.at("offsets").at(0).get<double>(), oy = in.at("offsets").at(1).get<double>();
  const auto disk = pixel_of(region, expect, f.centre.x + ox, f.centre.y + oy);
  const auto c = img.at(disk.x, disk.y);
  EXPECT_NEAR(c.r, 0.28, 0.05);
  EXPECT_NEAR(c.b, 0.30, 0.05);
  const auto front = pixel_of(region, expect, f.centre.x + 1.5, f.centre.y);
  const auto red = img.at(front.x, front.y);
  EXPECT_GT(red.r, 0.6);
  EXPECT_LT(red.g, 0.4);
  const auto middle = pixel_of(region, expect, f.centre.x, f.centre.y);
  EXPECT_TRUE(white(img.at(middle.x, middle.y)));

  // Grains fill much of the map, in colours of the scale.
  int coloured = 0;
  for (int y = 0; y < expect.map_height; ++y)
    for (int x = 0; x < expect.width; ++x) coloured += !white(img.at(x, y));
  EXPECT_GT(coloured, expect.width * expect.map_height / 3);
}

TEST_F(Snapshot, WindowSetsTheRegionAndASquareRegionGivesASquareMap) {
  // At depth 4 in the bed, +- 2 d around the intruder is bed above and below.
  const auto r = cli({"snapshot", "run", "--window", "2", "--width", "200"});
  ASSERT_EQ(r.code, 0) << r;
  const auto size = report::png_size(run_dir() / "snapshots" / "final.png");
  ASSERT_TRUE(size);
  const auto square = render::image_size({0, 4, 0, 4}, 200);
  EXPECT_EQ(square.map_height, 200);
  EXPECT_EQ(size->width, 200);
  EXPECT_EQ(size->height, square.height);
}

TEST_F(Snapshot, WallIsGreyAndAWindowWiderThanTheBoxRepeatsItPeriodically) {
  // +- 8 d in a 12 d box: a disk at x shows again at x + 12 or x - 12.
  const auto r = cli({"snapshot", "run", "--window", "8", "--width", "400"});
  ASSERT_EQ(r.code, 0) << r;
  const Image img(run_dir() / "snapshots" / "final.png");
  ASSERT_TRUE(img.ok());
  const auto run = render::read_run(run_dir());
  const auto f = render::frame_from_checkpoint(run);
  const auto region = render::region_around(f, 8.0);
  const auto size = render::image_size(region, 400);
  ASSERT_EQ(img.width(), size.width);
  ASSERT_EQ(img.height(), size.height);
  auto inside = [&](double x, double y) {
    return x > region.x0 + 0.6 && x < region.x1 - 0.6 && y > region.y0 + 0.3 && y < region.y1 - 0.3;
  };
  int walls = 0, pairs = 0;
  for (std::size_t i = 0; i < f.size(); ++i)
    for (double shift : {-12.0, 0.0, 12.0}) {
      const double x = f.x[i] + shift;
      if (!inside(x, f.y[i])) continue;
      const auto p = pixel_of(region, size, x, f.y[i]);
      const auto c = img.at(p.x, p.y);
      if (f.role[i] == Role::Wall) {
        ++walls;
        EXPECT_NEAR(c.r, 0.62, 0.02);
        EXPECT_NEAR(c.g, 0.62, 0.02);
      }
      if (f.role[i] == Role::Grain && shift != 0 && inside(f.x[i], f.y[i])) {
        ++pairs;
        const auto q = pixel_of(region, size, f.x[i], f.y[i]);
        const auto d = img.at(q.x, q.y);
        EXPECT_NEAR(c.r, d.r, 0.02);
        EXPECT_NEAR(c.g, d.g, 0.02);
        EXPECT_NEAR(c.b, d.b, 0.02);
      }
    }
  EXPECT_GT(walls, 3);
  EXPECT_GT(pairs, 10);
}

TEST_F(Snapshot, AHugeWindowShowsTheWholeBedAtMostOnceEachSideAndReturnsAtOnce) {
  // It drew every disk at each of ~1e8 periodic images and hung.
  for (const char* window : {"1e9", "1e300"}) {
    const auto r = cli({"snapshot", "run", "--window", window, "--width", "200", "--out", "huge"});
    ASSERT_EQ(r.code, 0) << r;
    const auto f = render::frame_from_checkpoint(render::read_run(run_dir()));
    const auto region = render::region_around(f, std::stod(window));
    EXPECT_DOUBLE_EQ(region.x1 - region.x0, 2 * f.box_width);
    double ylo = 1e300, yhi = -1e300;
    for (std::size_t i = 0; i < f.size(); ++i) {
      ylo = std::min(ylo, f.y[i] - f.radius[i]);
      yhi = std::max(yhi, f.y[i] + f.radius[i]);
    }
    EXPECT_DOUBLE_EQ(region.y0, ylo);
    EXPECT_DOUBLE_EQ(region.y1, yhi);
    EXPECT_TRUE(report::png_size(root() / "huge" / "final.png"));
  }
}

TEST_F(Snapshot, ForcesDrawTheChainsOverTheBed) {
  // The same picture with and without --forces: the chains add dark lines.
  auto dark_pixels = [&](const fs::path& png) {
    const Image img(png);
    int n = 0;
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x) {
        const auto c = img.at(x, y);
        n += c.r < 0.2 && c.g < 0.2 && c.b < 0.2;
      }
    return n;
  };
  ASSERT_EQ(cli({"snapshot", "run", "--window", "6", "--width", "400", "--out", "plain"}).code, 0);
  const auto r = cli({"snapshot", "run", "--window", "6", "--width", "400", "--out", "chains", "--forces"});
  ASSERT_EQ(r.code, 0) << r;
  const int plain = dark_pixels(root() / "plain" / "final.png"), chains = dark_pixels(root() / "chains" / "final.png");
  EXPECT_GT(chains, plain + 500) << "plain " << plain << ", with chains " << chains;
  const auto f = render::frame_from_checkpoint(render::read_run(run_dir()));
  render::Frame g = f;
  render::add_force_chains(g, render::read_run(run_dir()));
  EXPECT_GE(g.chains.size(), 10u) << "the fixture's bed, barely settled, has few contacts but not none";
  for (const auto& c : g.chains) EXPECT_GT(c.fn, 0);
  EXPECT_TRUE(rejected(cli({"snapshot", "run", "--forces", "--time", "0.1"}), {"--forces", "--time"}));
}

TEST_F(Snapshot, DumpFramesNearestEachTime) {
  const auto run = render::read_run(run_dir());
  const auto frames = io::read_dump_frames(run_dir() / "dump.lammpstrj");
  ASSERT_EQ(frames.size(), 4u);
  const double t1 = render::frame_time(run, frames[1]), t2 = render::frame_time(run, frames[2]);
  EXPECT_GT(t1, 0);
  // Just past the midpoint of frames 1 and 2: frame 2.
  const double t = 0.5 * (t1 + t2) + 0.1 * (t2 - t1);
  EXPECT_EQ(render::nearest_frame(run, frames, t, "dump"), 2u);
  EXPECT_EQ(render::nearest_frame(run, frames, t1, "dump"), 1u);

  const auto r = cli({"snapshot", "run", "--time", "0.1", "--time", "0.25", "--width", "240", "--window", "3",
                      "--out", "pictures"});
  ASSERT_EQ(r.code, 0) << r;
  std::vector<std::string> pixels;
  for (const char* name : {"snapshot_t0.1.png", "snapshot_t0.25.png"}) {
    const fs::path png = root() / "pictures" / name;
    const auto size = report::png_size(png);
    ASSERT_TRUE(size) << "no valid PNG " << png << "; " << r;
    EXPECT_EQ(size->width, 240);
    EXPECT_GT(size->height, 100);
    const Image img(png);
    ASSERT_TRUE(img.ok());
    int coloured = 0;
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x) coloured += !white(img.at(x, y));
    EXPECT_GT(coloured, size->width * size->height / 3) << name;
    pixels.push_back(slurp(png));
  }
  EXPECT_NE(pixels[0], pixels[1]) << "two frames, one picture";
  EXPECT_FALSE(fs::exists(run_dir() / "snapshots")) << "--out was ignored";
}

// ------------------------------------------------------------ bad input

TEST_F(Snapshot, TimeWithoutADumpSaysSo) {
  const fs::path bare = root() / "bare";
  fs::create_directories(bare);
  fs::copy_file(run_dir() / "final.ckpt", bare / "final.ckpt", fs::copy_options::overwrite_existing);
  EXPECT_TRUE(rejected(cli({"snapshot", "bare", "--time", "0.1"}), {"bare/dump.lammpstrj", "does not exist", "dump_every"}));
  EXPECT_FALSE(fs::exists(bare / "snapshots"));
  // Without --time the final state still renders.
  EXPECT_EQ(cli({"snapshot", "bare", "--width", "100"}).code, 0);
  EXPECT_TRUE(report::png_size(bare / "snapshots" / "final.png"));
}

TEST_F(Snapshot, TimeOutsideTheDumpedRangeNamesTheFileAndTheRange) {
  const auto run = render::read_run(run_dir());
  const auto frames = io::read_dump_frames(run_dir() / "dump.lammpstrj");
  const std::string first = fmt::format("{:.6g}", render::frame_time(run, frames.front()));
  const std::string last = fmt::format("{:.6g}", render::frame_time(run, frames.back()));
  for (const char* t : {"5", "-1", "0.01"}) {
    SCOPED_TRACE(t);
    EXPECT_TRUE(rejected(cli({"snapshot", "run", std::string("--time=") + t}),
                         {"--time", "dump.lammpstrj", first + " .. " + last}));
  }
  // One bad time among good ones: nothing written.
  EXPECT_TRUE(rejected(cli({"snapshot", "run", "--time", "0.1", "--time", "9"}), {"--time 9"}));
  EXPECT_FALSE(fs::exists(run_dir() / "snapshots"));
}

TEST_F(Snapshot, MissingOrUnreadableInputIsRejected) {
  EXPECT_TRUE(rejected(cli({"snapshot", "no-such-run"}), {"no-such-run", "does not exist"}));
  fs::create_directories(root() / "empty");
  EXPECT_TRUE(rejected(cli({"snapshot", "empty"}), {"empty/final.ckpt", "does not exist"}));
  fs::create_directories(root() / "garbage");
  std::ofstream(root() / "garbage" / "final.ckpt") << "not a checkpoint";
  EXPECT_TRUE(rejected(cli({"snapshot", "garbage"}), {"garbage/final.ckpt", "not a dragdem checkpoint"}));
  EXPECT_TRUE(rejected(cli({"snapshot", "tiny.toml"}), {"tiny.toml", "not a directory"}));
  EXPECT_FALSE(fs::exists(root() / "garbage" / "snapshots"));
}

// `text` (a dump) with field `field` (0-based) of frame `frame`'s first atom line set to `value`.
std::string with_atom_field(std::string text, int frame, int field, const std::string& value) {
  std::size_t at = 0;
  for (int k = 0; k <= frame; ++k) at = text.find("ITEM: ATOMS", at) + 1;
  const std::size_t line = text.find('\n', at) + 1, end = text.find('\n', line);
  std::istringstream in(text.substr(line, end - line));
  std::vector<std::string> words{std::istream_iterator<std::string>(in), {}};
  words.at(static_cast<std::size_t>(field)) = value;
  std::string joined;
  for (const auto& w : words) joined += (joined.empty() ? "" : " ") + w;
  return text.replace(line, end - line, joined);
}

// A dump's values that no run writes (a far position, a huge or empty
// radius, a NaN speed) are refused naming the atom: x = 1e300 or inf drew for ever.
TEST_F(Snapshot, ADumpsImpossibleValuesAreRefusedNamingTheAtom) {
  const auto run = render::read_run(run_dir());
  const auto frames = io::read_dump_frames(run_dir() / "dump.lammpstrj");
  const std::string t = fmt::format("{:.6g}", render::frame_time(run, frames[1]));
  const std::string dump = slurp(run_dir() / "dump.lammpstrj");
  fs::create_directories(root() / "bad");
  fs::copy_file(run_dir() / "final.ckpt", root() / "bad" / "final.ckpt", fs::copy_options::overwrite_existing);
  for (const auto& [field, value, needle] : std::vector<std::tuple<int, std::string, std::string>>{
           {2, "inf", "expected a finite position"}, {2, "1e300", "expected a finite position"},
           {3, "-1e300", "expected a finite position"}, {5, "1e308", "expected a positive radius"},
           {5, "0", "expected a positive radius"}, {6, "nan", "velocity"}}) {
    SCOPED_TRACE(value);
    std::ofstream(root() / "bad" / "dump.lammpstrj") << with_atom_field(dump, 1, field, value);
    EXPECT_TRUE(rejected(cli({"snapshot", "bad", "--time", t}), {"bad/dump.lammpstrj", "atom ", needle}));
  }
  EXPECT_FALSE(fs::exists(root() / "bad" / "snapshots"));
}

// A dump cut inside its last frame (a run killed while writing it) still
// shows its complete frames, saying that the last was left out.
TEST_F(Snapshot, ADumpCutInItsLastFrameShowsItsCompleteFrames) {
  const auto run = render::read_run(run_dir());
  const auto frames = io::read_dump_frames(run_dir() / "dump.lammpstrj");
  ASSERT_GE(frames.size(), 3u);
  const std::string dump = slurp(run_dir() / "dump.lammpstrj");
  fs::create_directories(root() / "cut");
  fs::copy_file(run_dir() / "final.ckpt", root() / "cut" / "final.ckpt", fs::copy_options::overwrite_existing);
  std::ofstream(root() / "cut" / "dump.lammpstrj") << dump.substr(0, dump.size() - 300);
  const auto time_of = [&](std::size_t k) { return fmt::format("{:.6g}", render::frame_time(run, frames[k])); };
  const Result r = cli({"snapshot", "cut", "--time", time_of(0), "--width", "100"});
  EXPECT_EQ(r.code, 0) << r;
  EXPECT_THAT(r.output, HasSubstr("[snapshot] note: "));
  EXPECT_THAT(r.output, HasSubstr("cut short and left out"));
  EXPECT_TRUE(rejected(cli({"snapshot", "cut", "--time", time_of(frames.size() - 1)}),
                       {"--time", time_of(0) + " .. " + time_of(frames.size() - 2)}));
}

TEST_F(Snapshot, BadOptionsAreRejected) {
  EXPECT_TRUE(rejected(cli({"snapshot"}), {"run_dir"}));
  EXPECT_TRUE(rejected(cli({"snapshot", "run", "--width", "abc"}), {"--width", "abc"}));
  EXPECT_TRUE(rejected(cli({"snapshot", "run", "--width", "10"}), {"--width 10", "64..10000"}));
  EXPECT_TRUE(rejected(cli({"snapshot", "run", "--window", "0"}), {"--window 0"}));
  EXPECT_TRUE(rejected(cli({"snapshot", "run", "--vmax=-1"}), {"--vmax -1"}));
  EXPECT_TRUE(rejected(cli({"snapshot", "run", "--frobnicate"}), {"--frobnicate"}));
  EXPECT_FALSE(fs::exists(run_dir() / "snapshots"));
}

}  // namespace

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "core/error.hpp"
#include "io/lammps_data.hpp"
#include "io/lammps_dump.hpp"
#include "temp_dir.hpp"

using ::testing::HasSubstr;

namespace dragdem::io {
namespace {

using iotest::fixture;
using iotest::slurp;
using iotest::spit;

struct Disks {
  std::vector<std::int64_t> id;
  std::vector<int> type;
  std::vector<double> x, y, vx, vy, radius, omega, fx, fy;

  explicit Disks(std::size_t n, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (std::size_t i = 0; i < n; ++i) {
      id.push_back(static_cast<std::int64_t>(3 * i + 1));
      type.push_back(1 + static_cast<int>(i % 3));
      x.push_back(150 + 150 * u(rng));
      y.push_back(100 + 90 * u(rng));
      vx.push_back(u(rng));
      vy.push_back(1e-7 * u(rng));
      radius.push_back(0.5 + 0.05 * u(rng));
      omega.push_back(3 * u(rng));
      fx.push_back(1e4 * u(rng));
      fy.push_back(-1e-3 * u(rng));
    }
  }
  DumpFrame frame(std::int64_t step) const {
    return DumpFrame{step, 0.0, 300.0, -0.5, 195.25, id, type, x, y, vx, vy, radius, omega, fx, fy};
  }
};

void expect_frame(const DumpFrameData& f, const Disks& d, std::int64_t step, double rel) {
  EXPECT_EQ(f.timestep, step);
  EXPECT_EQ(f.boundary, "pp ff pp");
  EXPECT_EQ(f.xlo, 0.0);
  EXPECT_EQ(f.xhi, 300.0);
  EXPECT_EQ(f.ylo, -0.5);
  EXPECT_EQ(f.yhi, 195.25);
  EXPECT_EQ(f.zlo, -0.5);
  EXPECT_EQ(f.zhi, 0.5);
  EXPECT_EQ(f.id, d.id);
  EXPECT_EQ(f.type, d.type);
  auto near = [rel](const std::vector<double>& got, const std::vector<double>& want,
                    const char* name) {
    ASSERT_EQ(got.size(), want.size()) << name;
    for (std::size_t i = 0; i < got.size(); ++i)
      EXPECT_NEAR(got[i], want[i], rel * std::abs(want[i])) << name << "[" << i << "]";
  };
  near(f.x, d.x, "x");
  near(f.y, d.y, "y");
  near(f.vx, d.vx, "vx");
  near(f.vy, d.vy, "vy");
  near(f.radius, d.radius, "radius");
  near(f.omega, d.omega, "omega");
  near(f.fx, d.fx, "fx");
  near(f.fy, d.fy, "fy");
}

class DumpTest : public iotest::TempDirTest {};

// Issue 34, defect 17: a header that claims more atoms than the file holds
// is refused before anything is allocated for them (it was std::bad_alloc).
TEST_F(DumpTest, AnAtomCountTheFileCannotHoldIsRefusedBeforeAllocating) {
  spit(dir / "huge.lammpstrj",
       "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n99999999999999\nITEM: BOX BOUNDS pp ff pp\n0 1\n0 1\n-0.5 0.5\n"
       "ITEM: ATOMS id type x y\n1 1 0.5 0.5\n");
  try {
    (void)read_dump_frames(dir / "huge.lammpstrj");
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("huge.lammpstrj"));
    EXPECT_THAT(e.what(), HasSubstr("99999999999999 atoms"));
  }
}

// Issue 34: headers no LAMMPS writes are refused naming the file, the line
// and the field; what they quote is escaped and cut.
TEST_F(DumpTest, MalformedHeadersAreRefusedNamingTheLineAndTheField) {
  const auto frame = [](const std::string& step, const std::string& n, const std::string& x, const std::string& y) {
    return "ITEM: TIMESTEP\n" + step + "\nITEM: NUMBER OF ATOMS\n" + n + "\nITEM: BOX BOUNDS pp ff pp\n" + x + "\n" +
           y + "\n-0.5 0.5\nITEM: ATOMS id type x y\n1 1 0.5 0.5\n";
  };
  const std::string garbage = "\x1b[2J\x1b]0;owned\x07" + std::string(3000, '\xff');
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"huge count", frame("0", "99999999999999", "0 1", "0 1"), ":4: the header says 99999999999999 atoms"},
      {"count too big for int64", frame("0", "99999999999999999999", "0 1", "0 1"), ":4: number of atoms"},
      {"count of two signs", frame("0", "+-1", "0 1", "0 1"), ":4: number of atoms: '+-1' is not an integer"},
      {"negative count", frame("0", "-1", "0 1", "0 1"), ":4: negative number of atoms"},
      {"negative timestep", frame("-5", "1", "0 1", "0 1"), ":2: timestep -5: expected a step >= 0"},
      {"timestep too big", frame("99999999999999999999", "1", "0 1", "0 1"), ":2: timestep"},
      {"nan bound", frame("0", "1", "nan 1", "0 1"), ":6: box bounds along x: 'nan 1': expected finite"},
      {"inf bound", frame("0", "1", "0 1", "0 inf"), ":7: box bounds along y"},
      {"reversed bounds", frame("0", "1", "1 0", "0 1"), ":6: box bounds along x: '1 0': expected finite"},
      {"garbage", "ITEM: TIMESTEP\n0\n" + garbage + "\n", ":3: expected 'ITEM: NUMBER OF ATOMS', found '\\x1b[2J"},
  };
  for (const auto& [what, text, needle] : cases) {
    spit(dir / "bad.lammpstrj", text);
    try {
      (void)read_dump_frames(dir / "bad.lammpstrj");
      ADD_FAILURE() << what << ": accepted";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("bad.lammpstrj" + needle)) << what;
      EXPECT_EQ(std::string(e.what()).find('\x1b'), std::string::npos) << what;
      EXPECT_LT(std::string(e.what()).size(), 600u) << what;
    }
  }
}

// A dump that ends inside its last frame (a run killed while writing it)
// gives its complete frames when the caller asks (`cut`), saying what was
// left out; cut in its only frame, or read without `cut`, it is refused.
TEST_F(DumpTest, AFileCutInItsLastFrameGivesItsCompleteFrames) {
  const Disks d(40, 3);
  const auto path = dir / "three.dump";
  {
    DumpWriter w(path);
    for (int k = 1; k <= 3; ++k) w.write(d.frame(100 * k));
    w.close();
  }
  const std::string text = slurp(path);
  const std::size_t third = text.rfind("ITEM: TIMESTEP");
  const std::size_t atoms = text.find("ITEM: ATOMS", third);
  // Cut inside an atom line, between two, right after the header, inside the header.
  for (const std::size_t at : {text.size() - 25, text.rfind('\n', text.size() - 100) + 1, text.find('\n', atoms) + 1,
                               third + 20}) {
    SCOPED_TRACE(at);
    spit(dir / "cut.dump", text.substr(0, at));
    std::string cut;
    const auto frames = read_dump_frames(dir / "cut.dump", &cut);
    ASSERT_EQ(frames.size(), 2u);
    EXPECT_EQ(frames.back().timestep, 200);
    EXPECT_THAT(cut, HasSubstr("cut short and left out"));
    EXPECT_THAT(cut, HasSubstr("the 2 frames before it are complete"));
    EXPECT_THROW((void)read_dump_frames(dir / "cut.dump"), Error);
  }
  std::string cut;
  EXPECT_EQ(read_dump_frames(path, &cut).size(), 3u);
  EXPECT_EQ(cut, "");
  spit(dir / "one.dump", text.substr(0, text.find("ITEM: TIMESTEP", 1) - 40));
  EXPECT_THROW((void)read_dump_frames(dir / "one.dump", &cut), Error) << "no complete frame";
  // A damaged line inside the file is no cut: refused.
  std::string damaged = text;
  damaged.replace(damaged.find('\n', atoms) + 1, 2, "xx");
  spit(dir / "damaged.dump", damaged);
  EXPECT_THROW((void)read_dump_frames(dir / "damaged.dump", &cut), Error);
}

TEST_F(DumpTest, HeaderIsWhatOvitoExpects) {
  const Disks d(3, 1);
  const auto path = dir / "snap.dump";
  {
    DumpWriter w(path);
    w.write(d.frame(12345));
    w.close();
  }
  std::istringstream in(slurp(path));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 9u + 3u);
  EXPECT_EQ(lines[0], "ITEM: TIMESTEP");
  EXPECT_EQ(lines[1], "12345");
  EXPECT_EQ(lines[2], "ITEM: NUMBER OF ATOMS");
  EXPECT_EQ(lines[3], "3");
  EXPECT_EQ(lines[4], "ITEM: BOX BOUNDS pp ff pp");
  EXPECT_EQ(lines[5], "0 300");
  EXPECT_EQ(lines[6], "-0.5 195.25");
  EXPECT_EQ(lines[7], "-0.5 0.5");
  EXPECT_EQ(lines[8], "ITEM: ATOMS id type x y z radius vx vy vz omegaz fx fy");
  std::istringstream first(lines[9]);
  std::vector<std::string> f;
  for (std::string t; first >> t;) f.push_back(t);
  ASSERT_EQ(f.size(), 12u);
  EXPECT_EQ(f[0], "1");
  EXPECT_EQ(f[1], "1");
  EXPECT_EQ(f[4], "0");  // z
  EXPECT_EQ(f[8], "0");  // vz
  EXPECT_EQ(f[2], fmt::format("{:.10g}", d.x[0]));
}

TEST_F(DumpTest, FramesReadBackWithTheWrittenPrecision) {
  const Disks a(50, 2), b(50, 3);
  const auto path = dir / "run.dump";
  DumpWriter w(path);
  w.write(a.frame(0));
  w.write(b.frame(2000));
  w.flush();
  auto frames = read_dump_frames(path);
  ASSERT_EQ(frames.size(), 2u);
  expect_frame(frames[0], a, 0, 1e-9);
  expect_frame(frames[1], b, 2000, 1e-9);
  EXPECT_EQ(w.frames_written(), 2u);
  w.close();
}

TEST_F(DumpTest, FullPrecisionAndGzipAreExact) {
  const Disks a(200, 4);
  for (const char* name : {"exact.dump", "exact.dump.gz"}) {
    const auto path = dir / name;
    DumpWriter w(path, 17);
    w.write(a.frame(7));
    w.write(a.frame(8));
    w.close();
    const auto frames = read_dump_frames(path);
    ASSERT_EQ(frames.size(), 2u) << name;
    expect_frame(frames[0], a, 7, 0.0);
    expect_frame(frames[1], a, 8, 0.0);
  }
  EXPECT_EQ(static_cast<unsigned char>(slurp(dir / "exact.dump.gz")[0]), 0x1f);
}

TEST_F(DumpTest, OptionalColumnsDefaultToZero) {
  Disks d(4, 5);
  DumpFrame f = d.frame(1);
  f.vx = {};
  f.vy = {};
  f.omega = {};
  f.fx = {};
  f.fy = {};
  const auto path = dir / "bare.dump";
  DumpWriter w(path);
  w.write(f);
  w.close();
  const auto frames = read_dump_frames(path);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].fx, std::vector<double>(4, 0.0));
  EXPECT_EQ(frames[0].omega, std::vector<double>(4, 0.0));
}

TEST_F(DumpTest, RejectsMismatchedLengths) {
  Disks d(4, 6);
  DumpFrame f = d.frame(1);
  f.y = std::span<const double>(d.y).first(3);
  DumpWriter w(dir / "bad.dump");
  try {
    w.write(f);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.dump"));
    EXPECT_THAT(e.what(), HasSubstr("y has 3 values for 4 ids"));
  }
  f = d.frame(1);
  f.fx = std::span<const double>(d.fx).first(2);
  EXPECT_THROW(w.write(f), Error);
}

TEST_F(DumpTest, ReadsLammpsWrittenDump) {
  const auto frames = read_dump_frames(fixture("lmp_sphere2d.dump"));
  ASSERT_EQ(frames.size(), 1u);
  const auto& f = frames[0];
  ASSERT_EQ(f.size(), 58u);
  EXPECT_EQ(f.boundary, "pp ff pp");
  EXPECT_EQ(f.xhi, 10.0);
  // Positions, radii and velocities are those of the data file LAMMPS read.
  const LammpsData d = read_lammps_data(fixture("lmp_sphere2d.data"));
  for (std::size_t i = 0; i < f.size(); ++i) {
    const LammpsAtom& a = d.atoms[i];
    ASSERT_EQ(f.id[i], a.id);
    EXPECT_EQ(f.type[i], a.type);
    EXPECT_EQ(f.x[i], a.x);
    EXPECT_EQ(f.y[i], a.y);
    EXPECT_EQ(f.radius[i], 0.5 * a.diameter);
    EXPECT_EQ(f.vx[i], a.vx);
    EXPECT_EQ(f.omega[i], a.wz);
  }
  // Contact forces from `run 0`: an overlapping pair pushes its disks apart
  // with equal and opposite forces in total.
  double sx = 0, sy = 0, amax = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    sx += f.fx[i];
    sy += f.fy[i];
    amax = std::max(amax, std::abs(f.fx[i]));
  }
  EXPECT_GT(amax, 0.0);
  EXPECT_NEAR(sx, 0.0, 1e-9 * amax);
  EXPECT_NEAR(sy, 0.0, 1e-9 * amax);
}

TEST_F(DumpTest, ReaderErrors) {
  const Disks d(5, 7);
  const auto path = dir / "full.dump";
  {
    DumpWriter w(path);
    w.write(d.frame(3));
    w.close();
  }
  const std::string text = slurp(path);
  spit(dir / "cut.dump", text.substr(0, text.size() - 30));
  try {
    (void)read_dump_frames(dir / "cut.dump");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("cut.dump"));
    EXPECT_THAT(e.what(), HasSubstr("truncated"));
  }
  std::string tri = text;
  tri.replace(tri.find("pp ff pp"), 8, "xy xz yz pp ff pp");
  spit(dir / "tri.dump", tri);
  EXPECT_THROW((void)read_dump_frames(dir / "tri.dump"), Error);
  std::string junk = text;
  junk.replace(junk.find("ITEM: NUMBER"), 12, "ITEM: NUMBAR");
  spit(dir / "junk.dump", junk);
  EXPECT_THROW((void)read_dump_frames(dir / "junk.dump"), Error);
  EXPECT_THROW((void)read_dump_frames(dir / "absent.dump"), Error);
}

}  // namespace
}  // namespace dragdem::io

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <string>

#include "core/error.hpp"
#include "io/lammps_data.hpp"
#include "io/table.hpp"
#include "temp_dir.hpp"

using ::testing::HasSubstr;

namespace dragdem::io {
namespace {

using iotest::fixture;
using iotest::slurp;
using iotest::spit;

class LammpsDataTest : public iotest::TempDirTest {
 protected:
  // Writes `text` to a file in the temp dir and expects read_lammps_data to
  // throw an Error whose message has the file name and every one of `words`.
  void expect_error(const std::string& name, const std::string& text,
                    std::initializer_list<const char*> words) {
    const auto path = dir / name;
    spit(path, text);
    try {
      (void)read_lammps_data(path);
      ADD_FAILURE() << name << ": expected an Error";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(path.string())) << name;
      for (const char* w : words) EXPECT_THAT(e.what(), HasSubstr(w)) << name;
    }
  }
  static std::string replace_once(std::string text, const std::string& from,
                                  const std::string& to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
  }
  const std::string good = slurp(fixture("lmp_sphere2d.data"));
};

TEST_F(LammpsDataTest, ReadsLammpsWrittenFile) {
  const LammpsData d = read_lammps_data(fixture("lmp_sphere2d.data"));
  EXPECT_EQ(d.atom_style, "sphere");
  EXPECT_THAT(d.title, HasSubstr("LAMMPS data file via write_data"));
  EXPECT_EQ(d.atom_types, 3);
  EXPECT_EQ(d.xlo, 0.0);
  EXPECT_EQ(d.xhi, 10.0);
  EXPECT_EQ(d.ylo, 0.0);
  EXPECT_EQ(d.yhi, 8.0);
  EXPECT_EQ(d.zlo, -0.5);
  EXPECT_EQ(d.zhi, 0.5);
  ASSERT_EQ(d.atoms.size(), 58u);
  std::map<int, int> per_type;
  for (const auto& a : d.atoms) ++per_type[a.type];
  EXPECT_EQ(per_type, (std::map<int, int>{{1, 40}, {2, 10}, {3, 8}}));

  std::map<std::int64_t, const LammpsAtom*> by_id;
  for (const auto& a : d.atoms) by_id[a.id] = &a;
  // An intruder disk: velocity and spin set in make_io_fixtures.in.
  EXPECT_EQ(by_id.at(11)->type, 3);
  EXPECT_EQ(by_id.at(11)->diameter, 0.4);
  EXPECT_EQ(by_id.at(11)->vx, 0.75);
  EXPECT_EQ(by_id.at(11)->wz, 0.25);
  // A grain with image flags and a gaussian velocity.
  EXPECT_EQ(by_id.at(30)->ix, -2);
  EXPECT_EQ(by_id.at(25)->ix, 1);
  EXPECT_EQ(by_id.at(30)->vx, -1.0109006544362504);
  EXPECT_EQ(by_id.at(30)->wz, -0.2243061753771142);
  EXPECT_EQ(by_id.at(30)->x, 9.641858148221791);
}

TEST_F(LammpsDataTest, MassesAgreeWithLammps) {
  const LammpsData d = read_lammps_data(fixture("lmp_sphere2d.data"));
  const Table ref = read_table(fixture("lmp_sphere2d_masses.csv"));
  std::map<std::int64_t, double> lmp_mass;
  for (std::size_t r = 0; r < ref.rows(); ++r)
    lmp_mass[static_cast<std::int64_t>(ref.column("id")[r])] = ref.column("mass")[r];
  ASSERT_EQ(lmp_mass.size(), d.atoms.size());
  for (const auto& a : d.atoms) {
    const double m = lmp_mass.at(a.id);
    EXPECT_NEAR(a.mass, m, 1e-14 * m) << "atom " << a.id;
    // The fixture's masses were set with `set density/disc 1`: m = pi d^2 / 4,
    // so the density column is m over the sphere volume (1.5 / d).
    const double disc = std::numbers::pi / 4 * a.diameter * a.diameter;
    EXPECT_NEAR(a.mass, disc, 1e-15 * disc) << "atom " << a.id;
    EXPECT_NEAR(a.density, 1.5 / a.diameter, 1e-15 * a.density) << "atom " << a.id;
  }
}

TEST(LammpsSphereMass, IsDensityTimesSphereVolume) {
  EXPECT_DOUBLE_EQ(lammps_sphere_mass(1.0, 1.0), std::numbers::pi / 6);
  EXPECT_DOUBLE_EQ(lammps_sphere_mass(2.0, 3.0), 3.0 * 4.0 / 3.0 * std::numbers::pi);
  // The density that reproduces a disc mass exactly, for many diameters.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.05, 20.0);
  int exact = 0;
  for (int i = 0; i < 1000; ++i) {
    const double diam = u(rng);
    const double m = std::numbers::pi / 4 * diam * diam;
    const double rho = lammps_sphere_density(diam, m);
    EXPECT_NEAR(lammps_sphere_mass(diam, rho), m, 2.3e-16 * m);
    exact += lammps_sphere_mass(diam, rho) == m;
  }
  EXPECT_GE(exact, 850);  // about 89%: the rest have no exact density
}

void expect_same(const LammpsData& a, const LammpsData& b) {
  EXPECT_EQ(a.title, b.title);
  EXPECT_EQ(a.xlo, b.xlo);
  EXPECT_EQ(a.xhi, b.xhi);
  EXPECT_EQ(a.ylo, b.ylo);
  EXPECT_EQ(a.yhi, b.yhi);
  EXPECT_EQ(a.zlo, b.zlo);
  EXPECT_EQ(a.zhi, b.zhi);
  EXPECT_EQ(a.atom_types, b.atom_types);
  ASSERT_EQ(a.atoms.size(), b.atoms.size());
  for (std::size_t i = 0; i < a.atoms.size(); ++i) {
    const LammpsAtom& p = a.atoms[i];
    const LammpsAtom& q = b.atoms[i];
    EXPECT_EQ(p.id, q.id);
    EXPECT_EQ(p.type, q.type);
    EXPECT_EQ(p.diameter, q.diameter);
    EXPECT_EQ(p.density, q.density) << "atom " << p.id;
    EXPECT_EQ(p.mass, q.mass) << "atom " << p.id;
    EXPECT_EQ(p.x, q.x);
    EXPECT_EQ(p.y, q.y);
    EXPECT_EQ(p.z, q.z);
    EXPECT_EQ(p.vx, q.vx);
    EXPECT_EQ(p.vy, q.vy);
    EXPECT_EQ(p.vz, q.vz);
    EXPECT_EQ(p.wx, q.wx);
    EXPECT_EQ(p.wy, q.wy);
    EXPECT_EQ(p.wz, q.wz);
    EXPECT_EQ(p.ix, q.ix);
    EXPECT_EQ(p.iy, q.iy);
    EXPECT_EQ(p.iz, q.iz);
  }
}

TEST_F(LammpsDataTest, RoundTripPreservesEveryField) {
  const LammpsData d = read_lammps_data(fixture("lmp_sphere2d.data"));
  const auto path = dir / "copy.data";
  write_lammps_data(path, d);
  const std::string text = slurp(path);
  EXPECT_THAT(text, HasSubstr("\n58 atoms\n3 atom types\n"));
  EXPECT_THAT(text, HasSubstr("\nAtoms # sphere\n\n"));
  EXPECT_THAT(text, HasSubstr("\nVelocities\n\n"));
  expect_same(read_lammps_data(path), d);
}

TEST_F(LammpsDataTest, WriterDerivesDensityFromMass) {
  LammpsData d{};
  d.title = "two disks\nsecond title line is folded";
  d.xlo = 0, d.xhi = 5, d.ylo = -1, d.yhi = 4, d.zlo = -0.5, d.zhi = 0.5;
  d.atom_types = 2;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.9, 1.1);
  for (int i = 1; i <= 200; ++i) {
    LammpsAtom a{};
    a.id = 1000 - i;
    a.type = 1 + i % 2;
    a.diameter = u(rng);
    a.mass = std::numbers::pi / 4 * a.diameter * a.diameter;  // a disc, areal density 1
    a.density = 0;                                            // ignored: mass decides
    a.x = u(rng), a.y = u(rng), a.z = 0;
    a.vx = u(rng) - 1, a.vy = 1 - u(rng), a.wz = u(rng);
    a.ix = -i, a.iy = 0, a.iz = 0;
    d.atoms.push_back(a);
  }
  const auto path = dir / "disks.data";
  write_lammps_data(path, d);
  const LammpsData back = read_lammps_data(path);
  EXPECT_EQ(back.title, "two disks second title line is folded");
  ASSERT_EQ(back.atoms.size(), d.atoms.size());
  int exact = 0;
  for (std::size_t i = 0; i < d.atoms.size(); ++i) {
    EXPECT_EQ(back.atoms[i].id, d.atoms[i].id);
    EXPECT_EQ(back.atoms[i].ix, d.atoms[i].ix);
    EXPECT_EQ(back.atoms[i].wz, d.atoms[i].wz);
    EXPECT_NEAR(back.atoms[i].mass, d.atoms[i].mass, 2.3e-16 * d.atoms[i].mass);
    EXPECT_DOUBLE_EQ(back.atoms[i].density, 1.5 / d.atoms[i].diameter);
    exact += back.atoms[i].mass == d.atoms[i].mass;
  }
  EXPECT_GE(exact, 180);
}

TEST_F(LammpsDataTest, WriterRejectsInvalidContent) {
  LammpsData d = read_lammps_data(fixture("lmp_sphere2d.data"));
  const auto path = dir / "out.data";
  auto expect_throw = [&](LammpsData bad, const char* word) {
    try {
      write_lammps_data(path, bad);
      ADD_FAILURE() << "expected an Error about " << word;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("out.data"));
      EXPECT_THAT(e.what(), HasSubstr(word));
    }
  };
  LammpsData bad = d;
  bad.atoms[3].id = bad.atoms[4].id;
  expect_throw(bad, "duplicate");
  bad = d;
  bad.atoms[0].mass = 0;
  expect_throw(bad, "mass");
  bad = d;
  bad.atoms[0].type = 4;
  expect_throw(bad, "type");
  bad = d;
  bad.atoms[0].diameter = -1;
  expect_throw(bad, "diameter");
  bad = d;
  bad.atom_style = "atomic";
  expect_throw(bad, "atomic");
  bad = d;
  bad.xhi = bad.xlo;
  expect_throw(bad, "box");
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST_F(LammpsDataTest, MissingFile) {
  const auto path = dir / "nothere.data";
  try {
    (void)read_lammps_data(path);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
    EXPECT_THAT(e.what(), HasSubstr("No such file"));
  }
}

TEST_F(LammpsDataTest, RejectsAtomicStyleFromLammps) {
  const auto path = fixture("lmp_atomic2d.data");
  try {
    (void)read_lammps_data(path);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
    EXPECT_THAT(e.what(), HasSubstr("'atomic'"));
    EXPECT_THAT(e.what(), HasSubstr("only atom_style sphere is supported"));
  }
  // The same columns without the style comment: the column count tells.
  std::string text = slurp(path);
  text = replace_once(text, "Atoms # atomic", "Atoms");
  text = replace_once(text, "Masses\n\n1 1\n", "");
  expect_error("uncommented_atomic.data", text, {"8 columns", "sphere"});
}

TEST_F(LammpsDataTest, RejectsTruncatedFiles) {
  // Cut in the Atoms section, at a line end and in the middle of a line.
  const auto atoms = good.find("Atoms # sphere");
  const auto cut_line = good.find('\n', atoms + 400) + 1;
  expect_error("cut_at_line.data", good.substr(0, cut_line), {"truncated", "Atoms"});
  expect_error("cut_mid_line.data", good.substr(0, cut_line + 12), {"truncated"});
  // Cut in the Velocities section.
  const auto vel = good.find("Velocities");
  expect_error("cut_velocities.data", good.substr(0, vel + 300), {"truncated"});
  // Only the header.
  expect_error("header_only.data", good.substr(0, atoms), {"truncated", "Atoms"});
  expect_error("empty.data", "", {"empty"});
}

TEST_F(LammpsDataTest, RejectsCountMismatch) {
  expect_error("more_declared.data", replace_once(good, "58 atoms", "59 atoms"),
               {"count mismatch", "58 lines", "59 atoms"});
  expect_error("fewer_declared.data", replace_once(good, "58 atoms", "57 atoms"),
               {"count mismatch", "57 atoms"});
  // One Velocities line short.
  const auto last = good.rfind("\n58 ");
  expect_error("short_velocities.data", good.substr(0, last + 1) + "\nPair Coeffs\n\n1 1\n",
               {"count mismatch", "Velocities"});
}

TEST_F(LammpsDataTest, RejectsDuplicateIds) {
  expect_error("dup.data", replace_once(good, "\n2 2 1 1.5 1.5", "\n1 2 1 1.5 1.5"),
               {"duplicate atom id 1"});
  const auto vel = good.find("Velocities");
  std::string text = good;
  text.replace(text.find("\n2 0 0 0", vel), 8, "\n1 0 0 0");
  expect_error("dup_velocities.data", text, {"duplicate atom id 1", "Velocities"});
  text = good;
  text.replace(text.find("\n2 0 0 0", vel), 8, "\n99 0 0 0");
  expect_error("unknown_velocity_id.data", text, {"99", "not in the Atoms section"});
}

TEST_F(LammpsDataTest, RejectsGarbageNumbers) {
  // Atom 2's line is line 13 of the file.
  expect_error("garbage_x.data", replace_once(good, "\n2 2 1 1.5 1.5 0.5", "\n2 2 1 1.5 1.5x 0.5"),
               {":13:", "(x)", "'1.5x'", "not a finite number"});
  expect_error("garbage_type.data", replace_once(good, "\n2 2 1 1.5 1.5", "\n2 two 1 1.5 1.5"),
               {":13:", "(type)", "not an integer"});
  expect_error("garbage_id.data", replace_once(good, "\n2 2 1 1.5 1.5", "\nb 2 1 1.5 1.5"),
               {":13:", "(id)", "not an integer"});
  expect_error("nan.data", replace_once(good, "\n2 2 1 1.5 1.5", "\n2 2 1 nan 1.5"),
               {"(density)", "not a finite number"});
  expect_error("garbage_header.data", replace_once(good, "0 10 xlo xhi", "0 1O xlo xhi"), {"1O"});
}

TEST_F(LammpsDataTest, AGarbageLineIsNamedNotTakenForTheNextSection) {
  // Short non-numeric lines inside a section were read as the next section's
  // name and reported as a count mismatch.
  expect_error("garbage_atom_line.data", replace_once(good, "\n2 2 1 1.5 1.5 0.5", "\nhello world\n2 2 1 1.5 1.5 0.5"),
               {":13:", "'hello world'", "neither an atom line"});
  const auto vel = good.find("Velocities");
  std::string text = good;
  text.insert(text.find("\n2 0 0 0", vel), "\noops");
  expect_error("garbage_velocity_line.data", text, {"'oops'", "neither a velocity line"});
  expect_error("garbage_section.data", replace_once(good, "Velocities", "Velocitys"),
               {"'Velocitys'", "not a section name"});
  // A real section name after too few atoms is still a count mismatch.
  expect_error("early_section.data", replace_once(good, "\n2 2 1 1.5 1.5 0.5", "\nPair Coeffs\n2 2 1 1.5 1.5 0.5"),
               {"count mismatch"});
}

// Issue 34: a "# sphere" section with 13 columns was "of another atom style ('sphere')".
TEST_F(LammpsDataTest, ASphereSectionWithTheWrongColumnCountIsNotCalledAnotherStyle) {
  expect_error("sphere13.data",
               replace_once(good, "\n1 2 1 1.5 0.5 0.5 0 0 0 0\n", "\n1 2 1 1.5 0.5 0.5 0 0 0 0 7 8 9\n"),
               {":12:", "marked '# sphere'", "13 columns", "a damaged line, or another atom style"});
}

// What the messages quote of the file is escaped and cut: no terminal escape, no megabyte line.
TEST_F(LammpsDataTest, QuotedFileContentIsEscapedAndCut) {
  const std::string line = "\x1b[2J\x1b[31m" + std::string(5000, 'A');
  const auto path = dir / "escapes.data";
  spit(path, replace_once(good, "\n2 2 1 1.5 1.5 0.5", "\n" + line + "\n2 2 1 1.5 1.5 0.5"));
  try {
    (void)read_lammps_data(path);
    FAIL() << "accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\x1b'), std::string::npos) << m;
    EXPECT_THAT(m, HasSubstr("'\\x1b[2J\\x1b[31mAAA"));
    EXPECT_LT(m.size(), 600u) << m;
  }
}

TEST_F(LammpsDataTest, RejectsNonPositiveDiameterAndDensity) {
  expect_error("zero_d.data", replace_once(good, "\n2 2 1 1.5 1.5", "\n2 2 0 1.5 1.5"),
               {"diameter", "positive"});
  expect_error("neg_d.data", replace_once(good, "\n2 2 1 1.5 1.5", "\n2 2 -1 1.5 1.5"),
               {"diameter", "positive"});
  expect_error("neg_rho.data", replace_once(good, "\n2 2 1 1.5 1.5", "\n2 2 1 -1.5 1.5"),
               {"density", "positive"});
}

TEST_F(LammpsDataTest, RejectsHeaderContradictions) {
  expect_error("bonds.data", replace_once(good, "3 atom types", "3 atom types\n4 bonds"),
               {"bonds", "sphere"});
  expect_error("twice.data", replace_once(good, "3 atom types", "3 atom types\n57 atoms"),
               {"twice"});
  expect_error("tilt.data",
               replace_once(good, "-0.5 0.5 zlo zhi", "-0.5 0.5 zlo zhi\n1 0 0 xy xz yz"),
               {"triclinic"});
  expect_error("badbox.data", replace_once(good, "0 10 xlo xhi", "10 0 xlo xhi"), {"xlo xhi"});
  expect_error("type_range.data", replace_once(good, "\n2 2 1 1.5 1.5", "\n2 4 1 1.5 1.5"),
               {"type 4", "1..3"});
  expect_error("masses.data",
               replace_once(good, "Atoms # sphere", "Masses\n\n1 1\n2 1\n3 1\n\nAtoms # sphere"),
               {"Masses"});
  expect_error("no_atoms_line.data", replace_once(good, "58 atoms\n", ""), {"atoms"});
}

TEST_F(LammpsDataTest, AcceptsHandWrittenVariants) {
  // No style comment, 7 columns, no Velocities, extra header keywords and
  // sections it does not use, comments, no zlo zhi.
  const std::string text =
      "hand written\n"
      "\n"
      "2 atoms   # two\n"
      "2 atom types\n"
      "0 bonds\n"
      "0 bond types\n"
      "0.0 4.0 xlo xhi\n"
      "0.0 4.0 ylo yhi\n"
      "0 0 0 xy xz yz\n"
      "\n"
      "Pair Coeffs # gran\n"
      "\n"
      "1 1.0\n"
      "2 1.0\n"
      "\n"
      "Atoms\n"
      "\n"
      "7 2 1.0 +2.0 1.0 2.0 0.0\n"
      "3 1 0.5 1e0 3.0 1.0 0.0   # a comment\n";
  spit(dir / "hand.data", text);
  const LammpsData d = read_lammps_data(dir / "hand.data");
  ASSERT_EQ(d.atoms.size(), 2u);
  EXPECT_EQ(d.zlo, -0.5);
  EXPECT_EQ(d.zhi, 0.5);
  EXPECT_EQ(d.atoms[0].id, 7);
  EXPECT_EQ(d.atoms[0].type, 2);
  EXPECT_EQ(d.atoms[0].density, 2.0);
  EXPECT_DOUBLE_EQ(d.atoms[0].mass, 2.0 * std::numbers::pi / 6);
  EXPECT_EQ(d.atoms[1].x, 3.0);
  EXPECT_EQ(d.atoms[1].vx, 0.0);
  EXPECT_EQ(d.atoms[1].ix, 0);
}

}  // namespace
}  // namespace dragdem::io

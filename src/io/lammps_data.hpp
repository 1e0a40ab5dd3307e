#pragma once
// LAMMPS data files, atom_style sphere (the style of LAMMPS granular runs),
// so that a user's LAMMPS beds can be reused and both codes started from the
// same initial condition.
//
// Masses. LAMMPS (checked with the Debian build of 29 Sep 2021) reads the
// density column of atom_style sphere as mass over the SPHERE volume even
// with `dimension 2`: read_data sets m = density * 4/3 pi r^3, r = d/2
// (a disc area would be pi r^2). Its write_data writes density = m / (4/3 pi
// r^3), also in 2D: a disc whose mass was set with `set density/disc 1`
// (m = pi r^2) is written with density 3/(4r) = 1.5/d. The reader and the
// writer here do the same, in LAMMPS's order of operations, so masses agree
// with LAMMPS bit for bit. See lammps_sphere_mass().
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace dragdem::io {

// One line of the Atoms section (id type diameter density x y z [ix iy iz])
// joined with its line of the Velocities section (id vx vy vz wx wy wz).
struct LammpsAtom {
  std::int64_t id;  // > 0, unique
  int type;         // 1..atom_types
  double diameter;  // > 0
  double density;   // the file's density column: mass / (4/3 pi r^3)
  double mass;      // what LAMMPS computes from it: lammps_sphere_mass(d, density)
  double x, y, z;
  double vx = 0, vy = 0, vz = 0, wx = 0, wy = 0, wz = 0;  // velocity, angular velocity
  int ix = 0, iy = 0, iz = 0;                             // periodic image flags
};

struct LammpsData {
  std::string title;  // the first line of the file
  double xlo, xhi, ylo, yhi, zlo, zhi;
  int atom_types;
  std::vector<LammpsAtom> atoms;  // in file order
  std::string atom_style;         // "sphere" after reading
};

// LAMMPS's mass of a sphere-style atom, m = density * (4/3 pi r^3) with
// r = diameter / 2, in LAMMPS's order of operations (AtomVecSphere).
double lammps_sphere_mass(double diameter, double density);
// The density column that makes read_data compute exactly `mass` where such
// a double exists (otherwise the nearest), i.e. mass / (4/3 pi r^3).
double lammps_sphere_density(double diameter, double mass);

// Reads a data file of atom_style sphere.
// Header: needs "N atoms", "N atom types" (when N > 0), "xlo xhi", "ylo yhi";
// "zlo zhi" defaults to -0.5 0.5 as in LAMMPS. Other keywords are ignored,
// except those that contradict atom_style sphere (bonds, angles, ...,
// ellipsoids, lines, triangles, bodies with a non-zero count; a non-zero
// tilt "xy xz yz", i.e. a triclinic box) and a keyword given twice with
// different values.
// Sections: Atoms (optionally "Atoms # sphere"; a comment naming any other
// style is rejected), Velocities (optional, after Atoms); a Masses section is
// rejected because LAMMPS rejects it for sphere (masses are per atom); all
// other sections (Pair Coeffs, ...) are skipped.
// Throws Error naming the file (and line) for: a missing file, another atom
// style or a column count that does not fit sphere, a truncated file, a
// count that differs from the header, duplicate or unknown ids, a field that
// is not a (finite) number, a type outside 1..atom_types, a non-positive
// diameter or density.
LammpsData read_lammps_data(const std::filesystem::path& path);

// Writes `data` as an atom_style sphere data file with a Velocities section,
// readable by LAMMPS's read_data (checked with 29 Sep 2021). The density
// column is derived from `mass` (lammps_sphere_density; the `density` field
// is written unchanged when it reproduces `mass` exactly), so a round trip
// through LAMMPS preserves masses. Doubles are written with 17 significant
// digits. The file is replaced atomically. Throws Error on invalid content
// (atom_style other than "" or "sphere", duplicate or non-positive ids,
// types outside 1..atom_types, non-positive diameter or mass, an empty box)
// or when the file cannot be written.
void write_lammps_data(const std::filesystem::path& path, const LammpsData& data);

}  // namespace dragdem::io

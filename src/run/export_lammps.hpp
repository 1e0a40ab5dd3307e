#pragma once
// export-lammps: a dragdem bed and configuration as a LAMMPS run that
// reproduces dragdem's physics (pair_style gran/hertz/history with fix
// nve/sphere, the same masses, dt, skin, gravity and kinematic intruder), so
// a user can run the same drag in both codes side by side. See
// docs/lammps-export.md.
//
// Writes into `dir` (created if missing; existing files replaced: the command
// line refuses them without --force, before calling this):
//   bed.data   LAMMPS data file, atom_style sphere, with a Velocities section:
//              type 1 = grains, 2 = wall disks, 3 = intruder disks; ids =
//              dragdem ids + 1; masses exactly dragdem's (density column =
//              mass / sphere volume, io::lammps_sphere_density); intruder
//              disks carry the drag velocity (as dragdem sets it).
//   bed.mass   `set atom ID mass M` for the disks (about 1 in 10) whose mass
//              no density column reproduces exactly; in.drag includes it.
//   in.drag    the input script (`cd dir && lmp -in in.drag`), commented
//              line by line with what each line reproduces.
//
// What does not transfer: the bed's contact (tangential) histories. A data
// file has no place for them, so LAMMPS starts with zero tangential history;
// the two runs agree statistically, not bit for bit.
#include <cstdint>
#include <filesystem>
#include <string>

#include "config/config.hpp"
#include "io/checkpoint.hpp"

namespace dragdem::run {

struct LammpsExport {
  std::filesystem::path data;    // dir / "bed.data"
  std::filesystem::path script;  // dir / "in.drag"
  std::filesystem::path masses;  // dir / "bed.mass"
  double dt = 0;                 // the time step written (dragdem's for this config)
  std::int64_t steps = 0;        // the steps of `run` (the script's default)
  std::int64_t steps_per_sample = 1;
  std::size_t grains = 0, wall = 0, intruder = 0;  // disks of types 1, 2, 3
  std::string dt_source;         // how dt was chosen (choose_time_step)
};

// steps <= 0: the steps of dragdem's whole run, round(travel / velocity / dt).
// Throws Error on a bed without particles or intruder disks, a velocity <= 0
// with steps <= 0, or when the files cannot be written.
LammpsExport export_lammps(const config::Config& c, const io::Checkpoint& bed, const std::filesystem::path& dir,
                           std::int64_t steps);

}  // namespace dragdem::run

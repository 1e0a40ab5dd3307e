#pragma once
// LAMMPS text dumps ("dump custom" format), the snapshot format that OVITO
// opens directly and that LAMMPS's read_dump / rerun read back.
//
// Each frame written by DumpWriter is
//   ITEM: TIMESTEP
//   <step>
//   ITEM: NUMBER OF ATOMS
//   <n>
//   ITEM: BOX BOUNDS pp ff pp
//   <xlo> <xhi>
//   <ylo> <yhi>
//   -0.5 0.5
//   ITEM: ATOMS id type x y z radius vx vy vz omegaz fx fy
//   <one line per disk, z = vz = 0>
// OVITO maps these columns to Particle Identifier, Particle Type, Position,
// Radius, Velocity, Angular Velocity.Z and Force.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "io/atomic_file.hpp"

namespace dragdem::io {

// One snapshot, viewed (not owned). id, type, x, y and radius must all have
// the same length n; vx, vy, omega, fx, fy have length n or are empty
// (written as 0).
struct DumpFrame {
  std::int64_t timestep;
  double xlo, xhi, ylo, yhi;
  std::span<const std::int64_t> id;
  std::span<const int> type;
  std::span<const double> x, y, vx, vy, radius, omega, fx, fy;
};

// Appends frames to one dump file (created or truncated on construction).
// A name ending in ".gz" writes gzip, which OVITO also opens directly.
// Doubles are written with `precision` significant digits (%.10g by
// default; 17 reloads every double exactly).
class DumpWriter {
 public:
  explicit DumpWriter(std::filesystem::path path, int precision = 10);
  void write(const DumpFrame& frame);
  void flush();
  void close();  // flush and close; throws on a write error
  // Frames kept from before a resume, written as they were, and the switch
  // of the file they were written to in place of the old one.
  void write_raw(std::string_view text, std::size_t frames);
  void rename_to(const std::filesystem::path& target) { out_.rename_to(target); }
  const std::filesystem::path& path() const { return out_.path(); }
  std::size_t frames_written() const { return frames_; }

 private:
  OutputFile out_;
  int precision_;
  std::size_t frames_ = 0;
  std::string text_;
};

// One frame read back, owning its values. A vector is empty when the dump
// has no such column. Accepted column names: id, type; x / xu / xs (scaled,
// converted), y / yu / ys; radius or diameter (halved); vx, vy, omegaz, fx,
// fy. Other columns are kept in `columns` but not loaded.
struct DumpFrameData {
  std::int64_t timestep = 0;
  std::string boundary;  // e.g. "pp ff pp"
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0, zlo = 0, zhi = 0;
  std::vector<std::string> columns;
  std::vector<std::int64_t> id;
  std::vector<int> type;
  std::vector<double> x, y, vx, vy, radius, omega, fx, fy;
  std::size_t size() const { return id.size(); }
};

// Reads every frame of a LAMMPS text dump (plain or gzip) that has an id
// column and x and y coordinates. Throws Error naming the file and line on
// anything it cannot read (a truncated frame, a triclinic box, a field that
// is not a number, a negative timestep, box bounds that are not finite lo <=
// hi, a frame without id / x / y). With `cut`, a last frame that the file
// ends in (a run killed while writing it, a copy cut short) is left out when
// complete frames come before it, and `cut` says so ("" when none was).
std::vector<DumpFrameData> read_dump_frames(const std::filesystem::path& path, std::string* cut = nullptr);

// The first `n` frames of a text of frames that each start with
// "ITEM: TIMESTEP" (a dump, or a dump local); Error when it has fewer.
std::string first_frames(const std::string& text, std::size_t n, const std::filesystem::path& file);

}  // namespace dragdem::io

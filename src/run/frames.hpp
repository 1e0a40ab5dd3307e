#pragma once
// Frames of a drag run for ParaView and OVITO, every K drag steps:
//   frames.pvd + vtk/grains_N.vtu    every disk as a point: id, role, radius,
//                                    velocity, spin, net force
//                vtk/contacts_N.vtu  every touching pair as a line between the
//                                    centres: normal and tangential force,
//                                    overlap, force vector, contact point
//                vtk/outline_N.vtu   the intruder's outline
//   contacts.dump                    the same contacts as a LAMMPS `dump local`
//                                    text file, which OVITO reads
// Every file is written whole (atomically) or appended frame by frame; a
// resumed run rewrites the frames after its checkpoint identically.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string_view>
#include <vector>

#include "engine/engine.hpp"
#include "io/atomic_file.hpp"
#include "observe/intruder_probe.hpp"

namespace dragdem::run {

class VtkFrames {
 public:
  // `frames_before`: frames already written (a resumed run), each K steps apart.
  VtkFrames(std::filesystem::path run_dir, std::int64_t every, double dt, std::size_t frames_before);
  void write(const engine::Engine& e, const observe::IntruderProbe& probe);
  std::size_t frames() const { return frames_; }

 private:
  std::filesystem::path dir_;
  std::int64_t every_;
  double dt_;
  std::size_t frames_;
};

// contacts.dump: ITEM: ENTRIES id1 id2 px py fn ft overlap fx fy, one block per frame.
class ContactsDump {
 public:
  explicit ContactsDump(std::filesystem::path file);
  void write(const engine::Engine& e);
  // Frames kept from before a resume, written as they were.
  void write_raw(std::string_view text, std::size_t frames);
  void rename_to(const std::filesystem::path& target) { out_.rename_to(target); }
  void flush() { out_.flush(); }
  void close() { out_.close(); }
  std::size_t frames() const { return frames_; }

 private:
  io::OutputFile out_;
  std::size_t frames_ = 0;
};

}  // namespace dragdem::run

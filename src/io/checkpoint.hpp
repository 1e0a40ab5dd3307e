#pragma once
// The checkpoint: everything needed to continue a simulation exactly as if
// it had not stopped (positions, velocities, spins, forces, contact
// histories, the storage order and the positions of the last neighbour
// build), plus JSON metadata describing the scene. Binary, versioned,
// checksummed (CRC-32) and written atomically.
//
// Layout: "DRAGDEM\0" | u32 version | u32 flags (0) | u64 payload bytes |
// payload | u32 crc32(payload). Little-endian, as the machines we run on.
//
// decode_checkpoint refuses, with a dragdem::Error naming the file and the
// field, anything it cannot use: a wrong signature, version or flags, a
// truncated or padded file, a checksum mismatch, metadata that is not a JSON
// object, counts the payload cannot hold, arrays of different lengths, ids
// that are not a permutation, unknown roles, a dt, box width, radius or mass
// that is not positive and finite, and any non-finite position, velocity,
// force or shear history.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/particles.hpp"
#include "integrate/velocity_verlet.hpp"
#include "neighbor/verlet_list.hpp"
#include "nlohmann/json.hpp"

namespace dragdem::io {

inline constexpr std::uint32_t kCheckpointVersion = 1;

struct Checkpoint {
  nlohmann::json meta = nlohmann::json::object();  // scene description: kind, intruder, bed surface, ...
  std::int64_t step = 0;
  double dt = 0;
  double box_width = 0;
  Particles particles;  // in storage order
  std::vector<double> x_build, y_build;
  integrate::KinematicMotion motion;
  std::vector<neighbor::HistoryCarry::Saved> contacts;
};

std::string encode_checkpoint(const Checkpoint& c);
Checkpoint decode_checkpoint(const std::string& bytes, const std::string& name);
void write_checkpoint(const std::filesystem::path& path, const Checkpoint& c);
Checkpoint read_checkpoint(const std::filesystem::path& path);

}  // namespace dragdem::io

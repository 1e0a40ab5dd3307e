#pragma once
// What each fuzzed entry point must do with ANY input, shared by the
// libFuzzer targets (fuzz/fuzz_*.cpp) and their regression test
// (tests/fuzz_regressions). Each check_* returns "" when the input was
// handled as documented, otherwise a description of the bug.
//
// The rule for all three: return normally or throw dragdem::Error. Any other
// exception (std::out_of_range, std::bad_alloc, nlohmann::json::exception,
// toml::parse_error, ...) is a bug. Crashes, hangs and sanitizer reports are
// caught by libFuzzer and the sanitizers themselves. On success, each check
// also tests what the entry point's header promises about the result:
//  - config: to_toml(c) is accepted by parse_config again and prints the
//    same text (the resolved config.toml of a run must be readable);
//  - checkpoint: encode_checkpoint of the result decodes again and
//    re-encodes to the same bytes;
//  - CLI numbers: a value returned is finite and in its range, the same as
//    strtod / strtoll of the text, and a duration in (0, a year];
//  - LAMMPS data: a finite box with lo < hi, unique positive ids, types in
//    1..atom_types, finite positive diameters and densities, finite
//    positions and velocities, mass = lammps_sphere_mass(diameter, density),
//    finite and positive (as write_lammps_data requires).
#include <cxxabi.h>
#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>
#include <typeinfo>
#include <unordered_set>
#include <utility>

#include "config/cli_numbers.hpp"
#include "config/config.hpp"
#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "io/lammps_data.hpp"

namespace dragdem::fuzz {

// The demangled type of the exception being handled.
inline std::string current_exception_type() {
  const std::type_info* t = abi::__cxa_current_exception_type();
  if (t == nullptr) return "(unknown)";
  int status = 0;
  char* name = abi::__cxa_demangle(t->name(), nullptr, nullptr, &status);
  std::string out = status == 0 && name != nullptr ? name : t->name();
  std::free(name);
  return out;
}

// Runs f(). Returns "" when it returned (and sets *returned), "" when it threw
// dragdem::Error, otherwise what escaped.
template <class F>
std::string returns_or_throws_error(const char* what, F&& f, bool* returned) {
  *returned = false;
  try {
    f();
    *returned = true;
    return "";
  } catch (const Error&) {
    return "";
  } catch (const std::exception& e) {
    return std::string(what) + ": an exception of type " + current_exception_type() +
           " escaped (not dragdem::Error): " + e.what();
  } catch (...) {
    return std::string(what) + ": an exception of type " + current_exception_type() +
           " escaped (not a std::exception)";
  }
}

// The command line's number and duration parsers (config/cli_numbers.hpp)
// on the same text, each against its promise.
inline std::string check_cli_numbers(const std::string& text) {
  bool ok = false;
  double d = 0;
  if (auto bug = returns_or_throws_error("parse_number_option", [&] { d = config::parse_number_option(text, "--x", -1e6, 1e6); }, &ok);
      !bug.empty())
    return bug;
  if (ok && !(std::isfinite(d) && d >= -1e6 && d <= 1e6)) return "parse_number_option returned a value out of range";
  if (ok && std::strtod(std::string(text).c_str(), nullptr) != d) return "parse_number_option differs from strtod";
  std::int64_t i = 0;
  if (auto bug = returns_or_throws_error("parse_integer_option", [&] { i = config::parse_integer_option(text, "--n", -5, 1LL << 40); }, &ok);
      !bug.empty())
    return bug;
  if (ok && !(i >= -5 && i <= (1LL << 40))) return "parse_integer_option returned a value out of range";
  if (ok && std::strtoll(std::string(text).c_str(), nullptr, 10) != i) return "parse_integer_option differs from strtoll";
  std::int64_t s = 0;
  if (auto bug = returns_or_throws_error("parse_duration_option", [&] { s = config::parse_duration_option(text, "--time"); }, &ok);
      !bug.empty())
    return bug;
  if (ok && !(s > 0 && s <= config::kMaxDurationSeconds)) return "parse_duration_option returned a duration out of range";
  return "";
}

inline std::string check_config(const std::string& text) {
  config::Config c;
  bool ok = false;
  if (auto bug = returns_or_throws_error("parse_config", [&] { c = config::parse_config(text, "fuzz.toml"); }, &ok);
      !bug.empty() || !ok)
    return bug;
  std::string resolved, again;
  try {
    resolved = config::to_toml(c);
    again = config::to_toml(config::parse_config(resolved, "resolved.toml"));
  } catch (const std::exception& e) {
    return std::string("parse_config accepted the input but rejects its own to_toml() output (") +
           current_exception_type() + ": " + e.what() + "); to_toml() wrote:\n" + resolved;
  }
  if (again != resolved)
    return "to_toml(parse_config(to_toml(c))) differs from to_toml(c):\n" + resolved + "\n---\n" + again;
  return "";
}

// The input with a valid header (signature, version, flags 0, the payload
// size) and the CRC-32 of its payload in its last 4 bytes, so that the
// payload's parser sees the mutated bytes instead of the checksum test.
inline std::string reseal_checkpoint(std::string b) {
  constexpr std::size_t kHeader = 24;  // magic[8] u32 version, u32 flags, u64 payload bytes
  if (b.size() < kHeader + 4) b.resize(kHeader + 4, '\0');
  const char magic[8] = {'D', 'R', 'A', 'G', 'D', 'E', 'M', '\0'};
  std::memcpy(b.data(), magic, 8);
  const std::uint32_t version = io::kCheckpointVersion, flags = 0;
  const std::uint64_t payload = b.size() - kHeader - 4;
  std::memcpy(b.data() + 8, &version, 4);
  std::memcpy(b.data() + 12, &flags, 4);
  std::memcpy(b.data() + 16, &payload, 8);
  uLong crc = crc32(0L, Z_NULL, 0);
  crc = crc32(crc, reinterpret_cast<const Bytef*>(b.data() + kHeader), static_cast<uInt>(payload));
  const auto crc32_value = static_cast<std::uint32_t>(crc);
  std::memcpy(b.data() + b.size() - 4, &crc32_value, 4);
  return b;
}

inline std::string check_checkpoint_bytes(const std::string& bytes) {
  io::Checkpoint c;
  bool ok = false;
  if (auto bug = returns_or_throws_error("decode_checkpoint", [&] { c = io::decode_checkpoint(bytes, "fuzz.ckpt"); },
                                         &ok);
      !bug.empty() || !ok)
    return bug;
  std::string once, twice;
  try {
    once = io::encode_checkpoint(c);
    twice = io::encode_checkpoint(io::decode_checkpoint(once, "re-encoded.ckpt"));
  } catch (const std::exception& e) {
    return std::string("a decoded checkpoint does not survive encode + decode (") + current_exception_type() +
           ": " + e.what() + ")";
  }
  if (once != twice) return "encode(decode(encode(c))) differs from encode(c)";
  return "";
}

// Both the bytes as they are and resealed.
inline std::string check_checkpoint(const std::string& bytes) {
  if (auto bug = check_checkpoint_bytes(bytes); !bug.empty()) return bug;
  if (auto bug = check_checkpoint_bytes(reseal_checkpoint(bytes)); !bug.empty()) return "resealed input: " + bug;
  return "";
}

inline std::string check_lammps_data(const std::filesystem::path& path) {
  io::LammpsData d;
  bool ok = false;
  if (auto bug = returns_or_throws_error("read_lammps_data", [&] { d = io::read_lammps_data(path); }, &ok);
      !bug.empty() || !ok)
    return bug;
  using std::isfinite;
  for (auto [lo, hi] : {std::pair{d.xlo, d.xhi}, std::pair{d.ylo, d.yhi}, std::pair{d.zlo, d.zhi}})
    if (!(isfinite(lo) && isfinite(hi) && lo < hi)) return "read_lammps_data accepted a box that is not finite with lo < hi";
  if (d.atom_style != "sphere") return "read_lammps_data returned atom_style '" + d.atom_style + "'";
  std::unordered_set<std::int64_t> ids;
  for (const auto& a : d.atoms) {
    const std::string atom = "read_lammps_data: atom " + std::to_string(a.id) + ": ";
    if (!(a.id > 0 && ids.insert(a.id).second)) return atom + "a non-positive or duplicate id";
    if (a.type < 1 || a.type > d.atom_types) return atom + "a type outside 1..atom_types";
    if (!(isfinite(a.diameter) && a.diameter > 0)) return atom + "a diameter that is not finite and positive";
    if (!(isfinite(a.density) && a.density > 0)) return atom + "a density that is not finite and positive";
    if (a.mass != io::lammps_sphere_mass(a.diameter, a.density)) return atom + "mass != lammps_sphere_mass()";
    // write_lammps_data rejects such a mass, and the engine divides by it.
    if (!(isfinite(a.mass) && a.mass > 0)) return atom + "a mass that is not finite and positive (" + std::to_string(a.mass) + ")";
    for (double v : {a.x, a.y, a.z, a.vx, a.vy, a.vz, a.wx, a.wy, a.wz})
      if (!isfinite(v)) return atom + "a non-finite position or velocity";
  }
  return "";
}

}  // namespace dragdem::fuzz

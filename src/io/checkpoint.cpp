#include "io/checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>
#include <zlib.h>

#include "core/error.hpp"
#include "fmt/format.h"
#include "io/atomic_file.hpp"

namespace dragdem::io {
namespace {

constexpr char kMagic[8] = {'D', 'R', 'A', 'G', 'D', 'E', 'M', '\0'};

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void put_array(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    if (!v.empty()) out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void put_string(const std::string& s) {
    put<std::uint64_t>(s.size());
    out_.append(s);
  }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(const char* p, std::size_t n, const std::string& name) : p_(p), n_(n), name_(name) {}
  template <class T>
  T get() {
    T v;
    need(sizeof(T));
    std::memcpy(&v, p_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <class T>
  std::vector<T> get_array(std::size_t expected) {
    const auto n = get<std::uint64_t>();
    if (n != expected)
      throw Error(fmt::format("checkpoint '{}' is corrupt: an array has {} entries, expected {}", name_, n, expected));
    // The bytes must be there before anything is allocated (and n * sizeof(T)
    // must not wrap around).
    if (n > remaining() / sizeof(T))
      throw Error(fmt::format("checkpoint '{}' is truncated or corrupt (payload ends early: an array of {} entries, {} "
                              "bytes left)",
                              name_, n, remaining()));
    std::vector<T> v(n);
    if (n > 0) std::memcpy(v.data(), p_ + pos_, n * sizeof(T));  // an empty vector's data() may be null
    pos_ += n * sizeof(T);
    return v;
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s(p_ + pos_, n);
    pos_ += n;
    return s;
  }
  std::size_t remaining() const { return n_ - pos_; }

  void need(std::size_t k) const {
    if (k > n_ - pos_) throw Error(fmt::format("checkpoint '{}' is truncated or corrupt (payload ends early)", name_));
  }
 private:
  const char* p_;
  std::size_t n_, pos_ = 0;
  const std::string& name_;
};

std::uint32_t crc(const char* p, std::size_t n) {
  uLong c = crc32(0L, Z_NULL, 0);
  while (n > 0) {
    const auto chunk = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    c = crc32(c, reinterpret_cast<const Bytef*>(p), chunk);
    p += chunk;
    n -= chunk;
  }
  return static_cast<std::uint32_t>(c);
}

// The values a checkpoint with a valid checksum may still get wrong (a bug in
// a writer, or an edited file): each is refused with the field's name.
void validate(const Checkpoint& c, const std::string& name) {
  auto corrupt = [&](const std::string& what) {
    return Error(fmt::format("checkpoint '{}' is corrupt: {}", name, what));
  };
  auto positive = [&](const char* field, double v) {
    if (!(v > 0) || !std::isfinite(v))
      throw corrupt(fmt::format("{} = {}: expected a positive finite number", field, v));
  };
  positive("dt", c.dt);
  positive("box width", c.box_width);
  const Particles& ps = c.particles;
  auto per_particle = [&](const char* field, const std::vector<double>& v, bool must_be_positive) {
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]) || (must_be_positive && !(v[i] > 0)))
        throw corrupt(fmt::format("{} of particle id {} (slot {}) = {}: expected a {}finite number", field, ps.id[i], i,
                                  v[i], must_be_positive ? "positive " : ""));
  };
  per_particle("radius", ps.radius, true);
  per_particle("mass", ps.mass, true);
  per_particle("x", ps.x, false);
  per_particle("y", ps.y, false);
  per_particle("vx", ps.vx, false);
  per_particle("vy", ps.vy, false);
  per_particle("omega", ps.omega, false);
  per_particle("fx", ps.fx, false);
  per_particle("fy", ps.fy, false);
  per_particle("torque", ps.torque, false);
  per_particle("ref_x", ps.ref_x, false);
  per_particle("ref_y", ps.ref_y, false);
  per_particle("x at the last neighbour build", c.x_build, false);
  per_particle("y at the last neighbour build", c.y_build, false);
  if (!std::isfinite(c.motion.vx) || !std::isfinite(c.motion.vy))
    throw corrupt(fmt::format("intruder velocity = ({}, {}): expected finite numbers", c.motion.vx, c.motion.vy));
  for (std::size_t k = 0; k < c.contacts.size(); ++k)
    if (!std::isfinite(c.contacts[k].s.x) || !std::isfinite(c.contacts[k].s.y))
      throw corrupt(fmt::format("shear history of contact {} = ({}, {}): expected finite numbers", k,
                                c.contacts[k].s.x, c.contacts[k].s.y));
}

}  // namespace

std::string encode_checkpoint(const Checkpoint& c) {
  const Particles& ps = c.particles;
  Writer w;
  w.put_string(c.meta.dump());
  w.put<std::int64_t>(c.step);
  w.put<double>(c.dt);
  w.put<double>(c.box_width);
  w.put<std::uint64_t>(ps.size());
  for (const auto* v : {&ps.x, &ps.y, &ps.vx, &ps.vy, &ps.omega, &ps.fx, &ps.fy, &ps.torque, &ps.radius,
                        &ps.mass, &ps.ref_x, &ps.ref_y, &c.x_build, &c.y_build})
    w.put_array(*v);
  w.put_array(ps.id);
  w.put_array(ps.image);
  std::vector<std::uint8_t> roles(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) roles[i] = static_cast<std::uint8_t>(ps.role[i]);
  w.put_array(roles);
  w.put<double>(c.motion.vx);
  w.put<double>(c.motion.vy);
  w.put<std::int64_t>(c.motion.step_origin);
  w.put_array(c.contacts);

  std::string out(kMagic, sizeof kMagic);
  Writer head;
  head.put<std::uint32_t>(kCheckpointVersion);
  head.put<std::uint32_t>(0);
  head.put<std::uint64_t>(w.bytes().size());
  out += head.bytes();
  out += w.bytes();
  Writer tail;
  tail.put<std::uint32_t>(crc(w.bytes().data(), w.bytes().size()));
  out += tail.bytes();
  return out;
}

Checkpoint decode_checkpoint(const std::string& bytes, const std::string& name) {
  constexpr std::size_t header = sizeof kMagic + 4 + 4 + 8;
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw Error(fmt::format("'{}' is not a dragdem checkpoint (it does not start with the DRAGDEM signature)", name));
  if (bytes.size() < header + 4) throw Error(fmt::format("checkpoint '{}' is truncated ({} bytes)", name, bytes.size()));
  Reader h(bytes.data() + sizeof kMagic, header - sizeof kMagic, name);
  const auto version = h.get<std::uint32_t>();
  const auto flags = h.get<std::uint32_t>();
  const auto payload = h.get<std::uint64_t>();
  if (version != kCheckpointVersion)
    throw Error(fmt::format("checkpoint '{}' has format version {}; this dragdem reads version {}", name, version,
                            kCheckpointVersion));
  if (flags != 0) throw Error(fmt::format("checkpoint '{}' has unknown flags 0x{:08x} (this dragdem writes 0)", name, flags));
  if (payload != bytes.size() - header - 4)
    throw Error(fmt::format("checkpoint '{}' is truncated or padded: header says {} payload bytes, file has {}", name,
                            payload, bytes.size() - header - std::min<std::size_t>(4, bytes.size() - header)));
  std::uint32_t stored;
  std::memcpy(&stored, bytes.data() + header + payload, 4);
  if (stored != crc(bytes.data() + header, payload))
    throw Error(fmt::format("checkpoint '{}' is corrupt: checksum mismatch", name));

  Reader r(bytes.data() + header, payload, name);
  Checkpoint c;
  try {
    c.meta = nlohmann::json::parse(r.get_string());
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("checkpoint '{}' has unreadable metadata: {}", name, e.what()));
  }
  if (!c.meta.is_object())
    throw Error(fmt::format("checkpoint '{}' is corrupt: its metadata is a JSON {}, expected a JSON object", name,
                            c.meta.type_name()));
  c.step = r.get<std::int64_t>();
  c.dt = r.get<double>();
  c.box_width = r.get<double>();
  const auto n = r.get<std::uint64_t>();
  if (n > payload) throw Error(fmt::format("checkpoint '{}' is corrupt: {} particles", name, n));
  Particles& ps = c.particles;
  for (auto* v : {&ps.x, &ps.y, &ps.vx, &ps.vy, &ps.omega, &ps.fx, &ps.fy, &ps.torque, &ps.radius, &ps.mass,
                  &ps.ref_x, &ps.ref_y, &c.x_build, &c.y_build})
    *v = r.get_array<double>(n);
  ps.id = r.get_array<std::uint32_t>(n);
  ps.image = r.get_array<std::int32_t>(n);
  const auto roles = r.get_array<std::uint8_t>(n);
  ps.role.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (roles[i] > 2) throw Error(fmt::format("checkpoint '{}' is corrupt: unknown particle role {}", name, roles[i]));
    ps.role[i] = static_cast<Role>(roles[i]);
  }
  c.motion.vx = r.get<double>();
  c.motion.vy = r.get<double>();
  c.motion.step_origin = r.get<std::int64_t>();
  const auto m = r.get<std::uint64_t>();
  if (m > r.remaining() / sizeof(neighbor::HistoryCarry::Saved))
    throw Error(fmt::format("checkpoint '{}' is corrupt: {} contacts in {} remaining bytes", name, m, r.remaining()));
  c.contacts.resize(m);
  for (auto& s : c.contacts) s = r.get<neighbor::HistoryCarry::Saved>();
  if (r.remaining() != 0) throw Error(fmt::format("checkpoint '{}' is corrupt: {} unread bytes", name, r.remaining()));
  try {
    ps.reindex();
  } catch (const Error& e) {
    throw Error(fmt::format("checkpoint '{}' is corrupt: {}", name, e.what()));
  }
  validate(c, name);
  return c;
}

void write_checkpoint(const std::filesystem::path& path, const Checkpoint& c) {
  write_file_atomically(path, encode_checkpoint(c));
}

Checkpoint read_checkpoint(const std::filesystem::path& path) {
  return decode_checkpoint(read_file(path), path.string());
}

}  // namespace dragdem::io

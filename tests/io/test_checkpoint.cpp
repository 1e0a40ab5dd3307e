// The binary checkpoint: an exact round trip, and a clear dragdem::Error
// (never a crash, never another exception type) for every kind of damaged
// input: empty, wrong signature, every truncation, flipped bits, another
// version, trailing bytes, and payloads that carry a valid checksum but
// inconsistent content.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "temp_dir.hpp"

using ::testing::AnyOf;
using ::testing::HasSubstr;

namespace dragdem::io {
namespace {

using iotest::slurp;
using iotest::spit;

// Layout (checkpoint.hpp): magic[8] | u32 version | u32 flags | u64 payload | payload | u32 crc.
constexpr std::size_t kMagicBytes = 8;
constexpr std::size_t kVersionAt = 8;
constexpr std::size_t kFlagsAt = 12;
constexpr std::size_t kPayloadSizeAt = 16;
constexpr std::size_t kHeader = 24;

const std::string kName = "bed-under-test.ckpt";

// An independent CRC-32 (IEEE, as zlib's crc32) to re-seal hand-edited payloads.
std::uint32_t crc32_of(const char* p, std::size_t n) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ static_cast<unsigned char>(p[i])) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

template <class T>
T read_at(const std::string& b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof(T));
  return v;
}
template <class T>
void write_at(std::string& b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof(T));
}

std::uint64_t payload_size(const std::string& b) { return read_at<std::uint64_t>(b, kPayloadSizeAt); }

// Rewrites the header's payload size and the trailing CRC so that only the
// payload's content (not its integrity) is wrong.
std::string reseal(std::string payload, const std::string& like) {
  std::string out = like.substr(0, kHeader);
  write_at<std::uint64_t>(out, kPayloadSizeAt, payload.size());
  out += payload;
  const std::uint32_t crc = crc32_of(payload.data(), payload.size());
  out.append(reinterpret_cast<const char*>(&crc), 4);
  return out;
}
std::string payload_of(const std::string& b) { return b.substr(kHeader, payload_size(b)); }

// Payload offsets of the fields that follow the metadata string.
struct PayloadMap {
  std::size_t n = 0;               // u64 particle count
  std::size_t contacts_count = 0;  // u64 contact count
};
PayloadMap map_payload(const std::string& p, std::size_t n_particles) {
  PayloadMap m;
  const auto meta_len = static_cast<std::size_t>(read_at<std::uint64_t>(p, 0));
  m.n = 8 + meta_len + 8 + 8 + 8;  // after the metadata, step, dt and box width
  std::size_t at = m.n + 8;
  at += 14 * (8 + 8 * n_particles);  // x .. y_build
  at += 8 + 4 * n_particles;         // id
  at += 8 + 4 * n_particles;         // image
  at += 8 + 1 * n_particles;         // role
  at += 8 + 8 + 8;                   // motion
  m.contacts_count = at;
  return m;
}

Checkpoint sample() {
  Checkpoint c;
  c.meta = {{"kind", "bed"},
            {"intruder", {{"shape", {{"id", "S3"}, {"length_x", 2.5}}}, {"disk_ids", {3, 4}}}},
            {"note", "unicode \u00e9 and \"quotes\""},
            {"surface_height", 7.125}};
  c.step = 123456789012345;
  c.dt = 1.0 / 3.0e4;
  c.box_width = 10.5;
  Particles& ps = c.particles;
  const Role roles[] = {Role::Wall, Role::Grain, Role::Grain, Role::Intruder, Role::Intruder};
  for (int i = 0; i < 5; ++i) {
    ParticleInit p;
    p.x = 0.1 + 1.7 * i;
    p.y = 0.3 * i * i + 1.0 / 7.0;
    p.vx = i == 1 ? -0.0 : 0.25 * i;
    p.vy = i == 2 ? std::numeric_limits<double>::denorm_min() : -1.5 * i;
    p.omega = i == 2 ? 1e300 : 0.01 * i;
    p.radius = 0.45 + 0.01 * i;
    p.role = roles[i];
    ps.add(p, 1.0 / 3.0);
  }
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ps.fx[i] = 1e-3 * static_cast<double>(i) + 1.0 / 9.0;
    ps.fy[i] = -std::sqrt(2.0) * static_cast<double>(i);
    ps.torque[i] = std::nextafter(static_cast<double>(i), 100.0);
    ps.ref_x[i] = ps.x[i] - 0.5;
    ps.ref_y[i] = ps.y[i] + 0.5;
    ps.image[i] = static_cast<std::int32_t>(i) - 2;
  }
  // A storage order other than the ids' order, as after a cell sort.
  const std::uint32_t order[] = {3, 0, 4, 1, 2};
  ps.permute(order);
  c.x_build = ps.x;
  c.y_build = ps.y;
  for (auto& v : c.x_build) v -= 0.0625;
  for (auto& v : c.y_build) v = std::nextafter(v, 0.0);
  c.motion.vx = 2.0;
  c.motion.vy = -0.125;
  c.motion.step_origin = 777;
  c.contacts = {{neighbor::HistoryCarry::key(0, 1), {1e-4, -2e-5}},
                {neighbor::HistoryCarry::key(1, 2), {-0.0, 3.0e-7}},
                {neighbor::HistoryCarry::key(3, 4), {0.5, 1.0 / 3.0}}};
  return c;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_identical(const Checkpoint& a, const Checkpoint& b) {
  EXPECT_EQ(a.meta, b.meta);
  EXPECT_EQ(a.step, b.step);
  EXPECT_TRUE(same_bits(a.dt, b.dt));
  EXPECT_TRUE(same_bits(a.box_width, b.box_width));
  const Particles &p = a.particles, &q = b.particles;
  ASSERT_EQ(p.size(), q.size());
  EXPECT_TRUE(same_bits(p.x, q.x));
  EXPECT_TRUE(same_bits(p.y, q.y));
  EXPECT_TRUE(same_bits(p.vx, q.vx));
  EXPECT_TRUE(same_bits(p.vy, q.vy));
  EXPECT_TRUE(same_bits(p.omega, q.omega));
  EXPECT_TRUE(same_bits(p.fx, q.fx));
  EXPECT_TRUE(same_bits(p.fy, q.fy));
  EXPECT_TRUE(same_bits(p.torque, q.torque));
  EXPECT_TRUE(same_bits(p.radius, q.radius));
  EXPECT_TRUE(same_bits(p.mass, q.mass));
  EXPECT_TRUE(same_bits(p.ref_x, q.ref_x));
  EXPECT_TRUE(same_bits(p.ref_y, q.ref_y));
  EXPECT_TRUE(same_bits(p.id, q.id));
  EXPECT_TRUE(same_bits(p.image, q.image));
  EXPECT_TRUE(same_bits(p.role, q.role));
  for (std::uint32_t id = 0; id < p.size(); ++id) EXPECT_EQ(p.index_of_id(id), q.index_of_id(id)) << "id " << id;
  EXPECT_TRUE(same_bits(a.x_build, b.x_build));
  EXPECT_TRUE(same_bits(a.y_build, b.y_build));
  EXPECT_TRUE(same_bits(a.motion.vx, b.motion.vx));
  EXPECT_TRUE(same_bits(a.motion.vy, b.motion.vy));
  EXPECT_EQ(a.motion.step_origin, b.motion.step_origin);
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  for (std::size_t k = 0; k < a.contacts.size(); ++k) {
    EXPECT_EQ(a.contacts[k].key, b.contacts[k].key);
    EXPECT_TRUE(same_bits(a.contacts[k].s.x, b.contacts[k].s.x));
    EXPECT_TRUE(same_bits(a.contacts[k].s.y, b.contacts[k].s.y));
  }
}

// The message of the dragdem::Error that decoding `bytes` throws; a failure
// when it throws nothing or something else.
std::string decode_error(const std::string& bytes, const std::string& name = kName) {
  try {
    decode_checkpoint(bytes, name);
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "decode threw a non-dragdem exception: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "decode accepted " << bytes.size() << " bytes of damaged input";
  return {};
}

TEST(Checkpoint, RoundTripPreservesEveryFieldBitForBit) {
  const Checkpoint original = sample();
  const std::string bytes = encode_checkpoint(original);
  ASSERT_GT(bytes.size(), kHeader + 4);
  EXPECT_EQ(bytes.substr(0, kMagicBytes), std::string("DRAGDEM\0", 8));
  EXPECT_EQ(read_at<std::uint32_t>(bytes, kVersionAt), kCheckpointVersion);
  EXPECT_EQ(read_at<std::uint32_t>(bytes, kFlagsAt), 0u);
  EXPECT_EQ(payload_size(bytes), bytes.size() - kHeader - 4);
  const Checkpoint back = decode_checkpoint(bytes, kName);
  expect_identical(original, back);
  // Encoding is deterministic: the decoded state encodes to the same bytes.
  EXPECT_EQ(encode_checkpoint(back), bytes);
}

TEST(Checkpoint, RoundTripOfAnEmptyState) {
  // No particles and no contacts (every array empty); dt and the box width
  // must still be usable.
  Checkpoint c;
  c.meta = nlohmann::json::object();
  c.dt = 1e-4;
  c.box_width = 1;
  const auto back = decode_checkpoint(encode_checkpoint(c), kName);
  expect_identical(c, back);
}

class CheckpointFiles : public iotest::TempDirTest {};

TEST_F(CheckpointFiles, WriteThenReadThroughAFile) {
  const auto file = dir / "sub.ckpt";
  const Checkpoint original = sample();
  write_checkpoint(file, original);
  EXPECT_EQ(slurp(file), encode_checkpoint(original));
  expect_identical(original, read_checkpoint(file));
  // Overwriting replaces the whole file.
  Checkpoint other = original;
  other.step = 1;
  write_checkpoint(file, other);
  EXPECT_EQ(read_checkpoint(file).step, 1);
}

TEST_F(CheckpointFiles, ReadingAMissingFileNamesIt) {
  try {
    read_checkpoint(dir / "nope.ckpt");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("nope.ckpt"));
  }
}

TEST_F(CheckpointFiles, ReadingADirectoryNamesIt) {
  std::filesystem::create_directory(dir / "d.ckpt");
  try {
    read_checkpoint(dir / "d.ckpt");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("d.ckpt"));
  }
}

TEST_F(CheckpointFiles, WritingIntoAMissingDirectoryNamesIt) {
  try {
    write_checkpoint(dir / "missing" / "x.ckpt", sample());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("x.ckpt"));
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "missing"));
}

TEST_F(CheckpointFiles, ReadErrorsNameTheFile) {
  const auto file = dir / "damaged.ckpt";
  std::string bytes = encode_checkpoint(sample());
  bytes[kHeader + 3] = static_cast<char>(bytes[kHeader + 3] ^ 0x40);
  spit(file, bytes);
  try {
    read_checkpoint(file);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr(file.string()));
    EXPECT_THAT(std::string(e.what()), HasSubstr("checksum"));
  }
}

TEST(CheckpointDecode, RejectsEmptyInput) {
  const auto msg = decode_error("");
  EXPECT_THAT(msg, HasSubstr(kName));
  EXPECT_THAT(msg, HasSubstr("signature"));
}

TEST(CheckpointDecode, RejectsAWrongSignature) {
  const std::string good = encode_checkpoint(sample());
  for (std::size_t at = 0; at < kMagicBytes; ++at) {
    SCOPED_TRACE("magic byte " + std::to_string(at));
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x01);
    const auto msg = decode_error(bad);
    EXPECT_THAT(msg, HasSubstr(kName));
    EXPECT_THAT(msg, HasSubstr("signature"));
  }
  const auto msg = decode_error("# a text file, not a checkpoint\nDRAGDEM\n");
  EXPECT_THAT(msg, HasSubstr("signature"));
  EXPECT_THAT(decode_error(std::string(4096, '\0')), HasSubstr("signature"));
}

TEST(CheckpointDecode, RejectsEveryTruncation) {
  const std::string good = encode_checkpoint(sample());
  for (std::size_t len = 0; len < good.size(); ++len) {
    SCOPED_TRACE("prefix of " + std::to_string(len) + " of " + std::to_string(good.size()) + " bytes");
    const auto msg = decode_error(good.substr(0, len));
    EXPECT_THAT(msg, HasSubstr(kName));
    EXPECT_THAT(msg, HasSubstr(len < kMagicBytes ? "signature" : "truncated"));
    if (::testing::Test::HasFailure()) break;  // one report is enough
  }
}

TEST(CheckpointDecode, RejectsAFlippedBitAnywhereInThePayloadOrChecksum) {
  const std::string good = encode_checkpoint(sample());
  for (std::size_t at = kHeader; at < good.size(); ++at) {
    for (int bit : {0, 3, 7}) {
      SCOPED_TRACE("byte " + std::to_string(at) + " bit " + std::to_string(bit));
      std::string bad = good;
      bad[at] = static_cast<char>(bad[at] ^ (1 << bit));
      const auto msg = decode_error(bad);
      EXPECT_THAT(msg, HasSubstr(kName));
      EXPECT_THAT(msg, HasSubstr("checksum"));
      if (::testing::Test::HasFailure()) return;
    }
  }
}

TEST(CheckpointDecode, RejectsAFlippedBitAnywhereInTheHeader) {
  // The signature, the version, the flags (documented as 0) and the payload size.
  const std::string good = encode_checkpoint(sample());
  std::string accepted;
  for (std::size_t at = 0; at < kHeader; ++at)
    for (int bit = 0; bit < 8; ++bit) {
      std::string bad = good;
      bad[at] = static_cast<char>(bad[at] ^ (1 << bit));
      try {
        decode_checkpoint(bad, kName);
        accepted.append(1, ' ').append(std::to_string(at)).append(1, ':').append(std::to_string(bit));
      } catch (const Error& e) {
        EXPECT_THAT(std::string(e.what()), HasSubstr(kName)) << "header byte " << at << " bit " << bit;
      } catch (const std::exception& e) {
        ADD_FAILURE() << "header byte " << at << " bit " << bit << ": non-dragdem exception " << e.what();
      }
    }
  EXPECT_TRUE(accepted.empty()) << "header flips (byte:bit) decoded without an error:" << accepted;
}

TEST(CheckpointDecode, RejectsAnotherVersion) {
  const std::string good = encode_checkpoint(sample());
  for (std::uint32_t v : {0u, kCheckpointVersion + 1, 0xFFFFFFFFu}) {
    SCOPED_TRACE("version " + std::to_string(v));
    std::string bad = good;
    write_at<std::uint32_t>(bad, kVersionAt, v);
    const auto msg = decode_error(bad);
    EXPECT_THAT(msg, HasSubstr(kName));
    EXPECT_THAT(msg, HasSubstr("version " + std::to_string(v)));
    EXPECT_THAT(msg, HasSubstr("reads version " + std::to_string(kCheckpointVersion)));
  }
}

TEST(CheckpointDecode, RejectsNonZeroFlags) {
  // The header's flags word is documented as 0; a file that sets it was
  // written by a format this reader does not know.
  std::string bad = encode_checkpoint(sample());
  write_at<std::uint32_t>(bad, kFlagsAt, 1u);
  const auto msg = decode_error(bad);
  EXPECT_THAT(msg, HasSubstr(kName));
  EXPECT_THAT(msg, HasSubstr("flags"));
}

TEST(CheckpointDecode, RejectsTrailingGarbage) {
  const std::string good = encode_checkpoint(sample());
  for (const std::string& tail : {std::string(1, '\0'), std::string("x"), std::string(3, 'y'), std::string(100, 'z'),
                                  good}) {
    SCOPED_TRACE("tail of " + std::to_string(tail.size()) + " bytes");
    const auto msg = decode_error(good + tail);
    EXPECT_THAT(msg, HasSubstr(kName));
    EXPECT_THAT(msg, HasSubstr("padded"));
  }
}

TEST(CheckpointDecode, RejectsAPayloadSizeThatDisagreesWithTheFile) {
  const std::string good = encode_checkpoint(sample());
  for (std::uint64_t size : {std::uint64_t{0}, payload_size(good) - 1, payload_size(good) + 1,
                             std::numeric_limits<std::uint64_t>::max()}) {
    SCOPED_TRACE("payload size " + std::to_string(size));
    std::string bad = good;
    write_at<std::uint64_t>(bad, kPayloadSizeAt, size);
    const auto msg = decode_error(bad);
    EXPECT_THAT(msg, HasSubstr(kName));
    EXPECT_THAT(msg, HasSubstr("truncated"));
  }
}

// Payloads with a valid checksum but contradictory content (a bug in a
// writer, or a deliberately edited file).
TEST(CheckpointDecode, RejectsUnreadableMetadata) {
  const std::string good = encode_checkpoint(sample());
  std::string p = payload_of(good);
  ASSERT_EQ(p[8], '{');
  p[8] = '!';
  const auto msg = decode_error(reseal(p, good));
  EXPECT_THAT(msg, HasSubstr(kName));
  EXPECT_THAT(msg, HasSubstr("metadata"));
}

TEST(CheckpointDecode, RejectsAMetadataLengthBeyondThePayload) {
  const std::string good = encode_checkpoint(sample());
  std::string p = payload_of(good);
  for (std::uint64_t len : {std::uint64_t{p.size()}, std::uint64_t{1} << 62, std::numeric_limits<std::uint64_t>::max()}) {
    SCOPED_TRACE("metadata length " + std::to_string(len));
    write_at<std::uint64_t>(p, 0, len);
    const auto msg = decode_error(reseal(p, good));
    EXPECT_THAT(msg, HasSubstr(kName));
    EXPECT_THAT(msg, HasSubstr("truncated or corrupt"));
  }
}

TEST(CheckpointDecode, RejectsAnAbsurdParticleCount) {
  const Checkpoint c = sample();
  const std::string good = encode_checkpoint(c);
  std::string p = payload_of(good);
  const auto m = map_payload(p, c.particles.size());
  ASSERT_EQ(read_at<std::uint64_t>(p, m.n), c.particles.size());
  for (std::uint64_t n : {std::uint64_t{4}, std::uint64_t{6}, std::uint64_t{1} << 40,
                          std::numeric_limits<std::uint64_t>::max()}) {
    SCOPED_TRACE("particle count " + std::to_string(n));
    write_at<std::uint64_t>(p, m.n, n);
    const auto msg = decode_error(reseal(p, good));
    EXPECT_THAT(msg, HasSubstr(kName));
    EXPECT_THAT(msg, HasSubstr("corrupt"));
  }
}

TEST(CheckpointDecode, RejectsAnAbsurdContactCount) {
  const Checkpoint c = sample();
  const std::string good = encode_checkpoint(c);
  std::string p = payload_of(good);
  const auto m = map_payload(p, c.particles.size());
  ASSERT_EQ(read_at<std::uint64_t>(p, m.contacts_count), c.contacts.size());
  for (std::uint64_t n : {std::uint64_t{4}, std::uint64_t{1} << 40, std::numeric_limits<std::uint64_t>::max()}) {
    SCOPED_TRACE("contact count " + std::to_string(n));
    write_at<std::uint64_t>(p, m.contacts_count, n);
    const auto msg = decode_error(reseal(p, good));
    EXPECT_THAT(msg, HasSubstr(kName));
    EXPECT_THAT(msg, AnyOf(HasSubstr("corrupt"), HasSubstr("truncated")));
  }
}

TEST(CheckpointDecode, RejectsUnreadBytesInsideThePayload) {
  const std::string good = encode_checkpoint(sample());
  const auto msg = decode_error(reseal(payload_of(good) + std::string(8, '\0'), good));
  EXPECT_THAT(msg, HasSubstr(kName));
  EXPECT_THAT(msg, HasSubstr("corrupt"));
  EXPECT_THAT(msg, HasSubstr("8 unread bytes"));
}

TEST(CheckpointDecode, RejectsArraysOfDifferentLengths) {
  Checkpoint c = sample();
  c.x_build.pop_back();
  const auto msg = decode_error(encode_checkpoint(c));
  EXPECT_THAT(msg, HasSubstr(kName));
  EXPECT_THAT(msg, HasSubstr("corrupt"));
  EXPECT_THAT(msg, HasSubstr("4 entries, expected 5"));
}

TEST(CheckpointDecode, RejectsAnUnknownRole) {
  Checkpoint c = sample();
  c.particles.role[2] = static_cast<Role>(3);
  const auto msg = decode_error(encode_checkpoint(c));
  EXPECT_THAT(msg, HasSubstr(kName));
  EXPECT_THAT(msg, HasSubstr("corrupt"));
  EXPECT_THAT(msg, HasSubstr("role 3"));
}

TEST(CheckpointDecode, RejectsIdsThatAreNotAPermutation) {
  for (const std::vector<std::uint32_t>& ids :
       {std::vector<std::uint32_t>{0, 1, 2, 3, 3}, std::vector<std::uint32_t>{0, 1, 2, 3, 5},
        std::vector<std::uint32_t>{0xFFFFFFFFu, 1, 2, 3, 4}}) {
    Checkpoint c = sample();
    c.particles.id = ids;
    const auto msg = decode_error(encode_checkpoint(c));
    EXPECT_THAT(msg, HasSubstr(kName));
    EXPECT_THAT(msg, HasSubstr("corrupt"));
    EXPECT_THAT(msg, HasSubstr("permutation"));
  }
}

// Whatever a (checksum-valid) payload byte says, decoding either succeeds or
// throws dragdem::Error: no crash, no std::bad_alloc, no other exception.
TEST(CheckpointDecode, ResealedBitFlipsNeverCrash) {
  const std::string good = encode_checkpoint(sample());
  const std::string p0 = payload_of(good);
  int rejected = 0, accepted = 0;
  for (std::size_t at = 0; at < p0.size(); ++at)
    for (int bit : {0, 6, 7}) {
      std::string p = p0;
      p[at] = static_cast<char>(p[at] ^ (1 << bit));
      try {
        decode_checkpoint(reseal(p, good), kName);
        ++accepted;
      } catch (const Error& e) {
        ++rejected;
        EXPECT_THAT(std::string(e.what()), HasSubstr(kName)) << "payload byte " << at << " bit " << bit;
      } catch (const std::exception& e) {
        ADD_FAILURE() << "payload byte " << at << " bit " << bit << ": non-dragdem exception " << e.what();
      }
    }
  EXPECT_GT(rejected, 0);
  EXPECT_GT(accepted, 0);  // flips inside plain doubles are content, not structure
}


// ------------------------------------------------- values the decoder refuses
// Each payload below is edited byte by byte and re-sealed with a valid CRC,
// so only the decoder's own checks stand between it and the engine.

// Replaces the metadata string of payload `p` by `text`.
std::string with_metadata(const std::string& p, const std::string& text) {
  const auto len = static_cast<std::size_t>(read_at<std::uint64_t>(p, 0));
  std::string out(8, '\0');
  write_at<std::uint64_t>(out, 0, text.size());
  return out + text + p.substr(8 + len);
}

TEST(CheckpointDecode, RejectsMetadataThatIsNotAJsonObject) {
  const std::string good = encode_checkpoint(sample());
  const std::string p = payload_of(good);
  // The control: the same edit with an object is accepted.
  EXPECT_EQ(decode_checkpoint(reseal(with_metadata(p, R"({"kind": "bed"})"), good), kName).meta["kind"], "bed");
  for (const auto& [text, type] : std::vector<std::pair<std::string, std::string>>{
           {"[1, 2]", "array"}, {"null", "null"}, {"3.5", "number"}, {R"("bed")", "string"}, {"true", "boolean"}}) {
    SCOPED_TRACE("metadata " + text);
    const auto msg = decode_error(reseal(with_metadata(p, text), good));
    EXPECT_THAT(msg, HasSubstr(kName));
    EXPECT_THAT(msg, HasSubstr("metadata is a JSON " + type + ", expected a JSON object"));
  }
}

TEST(CheckpointDecode, ADefaultCheckpointHasObjectMetadata) {
  // Writers that never touch meta (tests, tools) must still produce a
  // checkpoint the decoder accepts.
  Checkpoint c;
  c.dt = 1e-4;
  c.box_width = 2;
  EXPECT_TRUE(c.meta.is_object());
  EXPECT_TRUE(decode_checkpoint(encode_checkpoint(c), kName).meta.is_object());
}

// The largest single operator new of the code between start() and stop():
// tells whether the decoder allocated an array before checking that the
// payload holds it.
struct AllocationWatch {
  static inline std::atomic<bool> on{false};
  static inline std::atomic<std::size_t> largest{0};
  static void start() {
    largest = 0;
    on = true;
  }
  static std::size_t stop() {
    on = false;
    return largest;
  }
};

TEST(CheckpointDecode, ACountTheRemainingBytesCannotHoldIsRefusedBeforeAllocating) {
  const Checkpoint c = sample();
  const std::string good = encode_checkpoint(c);
  const std::string p0 = payload_of(good);
  const auto m = map_payload(p0, c.particles.size());
  // Counts no larger than the payload (so they pass the plain size check)
  // whose arrays do not fit in what is left of it: the particle count with
  // the first array's own count (x) set to agree with it, and the contact
  // count.
  struct Edit {
    const char* what;
    std::vector<std::size_t> at;
    std::uint64_t count;
  };
  for (const Edit& e : {Edit{"particle count", {m.n, m.n + 8}, p0.size() - 8},
                        Edit{"contact count", {m.contacts_count}, p0.size() - 8}}) {
    SCOPED_TRACE(std::string(e.what) + " " + std::to_string(e.count));
    std::string p = p0;
    for (std::size_t at : e.at) write_at<std::uint64_t>(p, at, e.count);
    const std::string bad = reseal(p, good);
    AllocationWatch::start();
    const auto msg = decode_error(bad);
    const std::size_t largest = AllocationWatch::stop();
    EXPECT_THAT(msg, HasSubstr(kName));
    EXPECT_THAT(msg, AnyOf(HasSubstr("truncated"), HasSubstr("corrupt")));
    EXPECT_THAT(msg, HasSubstr(std::to_string(e.count)));
    // Allocating the array first would take 8 (doubles) or 24 (contacts)
    // bytes per entry, several times the whole payload.
    EXPECT_LT(largest, p0.size()) << msg;
  }
}

// Payload offset of double `slot` of the per-particle array `field`
// (0 x, 1 y, 2 vx, 3 vy, 4 omega, 5 fx, 6 fy, 7 torque, 8 radius, 9 mass,
// 10 ref_x, 11 ref_y, 12 x_build, 13 y_build).
std::size_t particle_double_at(const std::string& p, std::size_t n_particles, int field, std::size_t slot) {
  return map_payload(p, n_particles).n + 8 + static_cast<std::size_t>(field) * (8 + 8 * n_particles) + 8 + 8 * slot;
}

std::string fmt_value(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream s;
  s << v;
  return s.str();
}

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

TEST(CheckpointDecode, RejectsADtOrBoxWidthThatIsNotPositiveAndFinite) {
  const Checkpoint c = sample();
  const std::string good = encode_checkpoint(c);
  const std::string p0 = payload_of(good);
  const std::size_t step_at = map_payload(p0, c.particles.size()).n - 24;
  ASSERT_EQ(read_at<std::int64_t>(p0, step_at), c.step);
  for (const auto& [field, at] : {std::pair<std::string, std::size_t>{"dt", step_at + 8},
                                  std::pair<std::string, std::size_t>{"box width", step_at + 16}}) {
    for (double v : {0.0, -0.0, -1e-4, kNaN, kInf, -kInf}) {
      SCOPED_TRACE(field + " = " + fmt_value(v));
      std::string p = p0;
      write_at<double>(p, at, v);
      const auto msg = decode_error(reseal(p, good));
      EXPECT_THAT(msg, HasSubstr(kName));
      EXPECT_THAT(msg, HasSubstr("corrupt: " + field + " = "));
      EXPECT_THAT(msg, HasSubstr("expected a positive finite number"));
      if (std::isnan(v) || std::isinf(v)) {
        EXPECT_THAT(msg, HasSubstr(field + " = " + fmt_value(v)));
      }
    }
    // The control: another positive value is accepted.
    std::string p = p0;
    write_at<double>(p, at, 0.25);
    EXPECT_NO_THROW(decode_checkpoint(reseal(p, good), kName)) << field;
  }
}

TEST(CheckpointDecode, RejectsARadiusOrMassThatIsNotPositiveAndFinite) {
  const Checkpoint c = sample();
  const std::string good = encode_checkpoint(c);
  const std::string p0 = payload_of(good);
  const std::size_t n = c.particles.size();
  for (const auto& [field, index] : {std::pair<std::string, int>{"radius", 8}, std::pair<std::string, int>{"mass", 9}}) {
    for (std::size_t slot : {std::size_t{0}, n - 1}) {
      const std::size_t at = particle_double_at(p0, n, index, slot);
      ASSERT_EQ(read_at<double>(p0, at), index == 8 ? c.particles.radius[slot] : c.particles.mass[slot]);
      for (double v : {0.0, -0.5, kNaN, kInf}) {
        SCOPED_TRACE(field + " of slot " + std::to_string(slot) + " = " + fmt_value(v));
        std::string p = p0;
        write_at<double>(p, at, v);
        const auto msg = decode_error(reseal(p, good));
        EXPECT_THAT(msg, HasSubstr(kName));
        EXPECT_THAT(msg, HasSubstr("corrupt: " + field + " of particle id " + std::to_string(c.particles.id[slot]) +
                                   " (slot " + std::to_string(slot) + ") = " + fmt_value(v)));
        EXPECT_THAT(msg, HasSubstr("expected a positive finite number"));
      }
    }
  }
}

TEST(CheckpointDecode, RejectsANonFinitePositionOrVelocity) {
  const Checkpoint c = sample();
  const std::string good = encode_checkpoint(c);
  const std::string p0 = payload_of(good);
  const std::size_t n = c.particles.size();
  const std::vector<std::pair<std::string, int>> fields = {
      {"x", 0},   {"y", 1},      {"vx", 2},    {"vy", 3},    {"omega", 4},
      {"fx", 5},  {"torque", 7}, {"ref_y", 11}, {"x at the last neighbour build", 12}};
  for (const auto& [field, index] : fields) {
    const std::size_t slot = 2;
    const std::size_t at = particle_double_at(p0, n, index, slot);
    for (double v : {kNaN, -kNaN, kInf, -kInf}) {
      SCOPED_TRACE(field + " = " + fmt_value(v));
      std::string p = p0;
      write_at<double>(p, at, v);
      const auto msg = decode_error(reseal(p, good));
      EXPECT_THAT(msg, HasSubstr(kName));
      EXPECT_THAT(msg, HasSubstr("corrupt: " + field + " of particle id " + std::to_string(c.particles.id[slot]) +
                                 " (slot 2) = "));
      EXPECT_THAT(msg, HasSubstr("expected a finite number"));
    }
    // The control: a negative finite value is content, not corruption.
    std::string p = p0;
    write_at<double>(p, at, -3.5);
    EXPECT_NO_THROW(decode_checkpoint(reseal(p, good), kName)) << field;
  }
}

TEST(CheckpointDecode, RejectsANonFiniteIntruderVelocityOrShearHistory) {
  const Checkpoint c = sample();
  const std::string good = encode_checkpoint(c);
  const std::string p0 = payload_of(good);
  const auto m = map_payload(p0, c.particles.size());
  const std::size_t motion_at = m.contacts_count - 24;
  ASSERT_EQ(read_at<double>(p0, motion_at), c.motion.vx);
  const std::size_t shear_at = m.contacts_count + 8 + 24 * 1 + 8;  // contact 1, s.x
  ASSERT_EQ(read_at<double>(p0, shear_at + 8), c.contacts[1].s.y);
  for (const auto& [what, at] : {std::pair<std::string, std::size_t>{"intruder velocity", motion_at + 8},
                                 std::pair<std::string, std::size_t>{"shear history of contact 1", shear_at}}) {
    SCOPED_TRACE(what);
    std::string p = p0;
    write_at<double>(p, at, kNaN);
    const auto msg = decode_error(reseal(p, good));
    EXPECT_THAT(msg, HasSubstr(kName));
    EXPECT_THAT(msg, HasSubstr("corrupt: " + what + " = "));
    EXPECT_THAT(msg, HasSubstr("nan"));
  }
}

}  // namespace
}  // namespace dragdem::io

// Replaces the global operator new of this test program so that
// AllocationWatch can see the size of every allocation (it forwards to
// malloc, as the default one does). Not inlined, so that the compiler does
// not see a free() of memory from operator new.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
[[gnu::noinline]] void* operator new(std::size_t size) {
  if (dragdem::io::AllocationWatch::on.load(std::memory_order_relaxed)) {
    std::size_t seen = dragdem::io::AllocationWatch::largest.load(std::memory_order_relaxed);
    while (size > seen && !dragdem::io::AllocationWatch::largest.compare_exchange_weak(seen, size)) {
    }
  }
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

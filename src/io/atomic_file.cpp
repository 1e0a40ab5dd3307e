#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/std.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <random>
#include <utility>

#include "core/error.hpp"

namespace dragdem::io {
namespace {

std::string errno_text(int err) { return std::strerror(err); }

// Writes all of `bytes` to `fd`, retrying on EINTR and short writes.
// Returns 0 or the errno of the failure.
int write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (n == 0) return ENOSPC;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return 0;
}

std::filesystem::path directory_of(const std::filesystem::path& path) {
  std::filesystem::path dir = path.parent_path();
  return dir.empty() ? std::filesystem::path(".") : dir;
}

std::filesystem::path temporary_name(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  static const unsigned salt = std::random_device{}();
  const std::string name = fmt::format(".{}.tmp-{}-{:x}-{}", path.filename().string(),
                                       static_cast<long>(::getpid()), salt, counter++);
  return directory_of(path) / name;
}

// A new, empty file under `path`, never an existing inode: it is created
// beside the target (O_EXCL) and renamed over it, so a symbolic or hard link
// already in the target's place is replaced, not written through (a link
// planted in a run directory cannot make a run overwrite its target).
int open_fresh_file(const std::filesystem::path& path) {
  if (path.empty() || path.filename().empty())
    throw Error(fmt::format("cannot open '{}' for writing: not a file name", path.string()));
  for (int attempt = 0; attempt < 100; ++attempt) {
    const std::filesystem::path tmp = temporary_name(path);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno == EEXIST) continue;
    if (fd < 0) {
      const int err = errno;
      throw Error(fmt::format("cannot open '{}' for writing: {}", path.string(), errno_text(err)));
    }
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw Error(fmt::format("cannot open '{}' for writing: {}", path.string(), errno_text(err)));
    }
    return fd;
  }
  throw Error(fmt::format("cannot open '{}' for writing: no free temporary file name in '{}'", path.string(),
                          directory_of(path).string()));
}

}  // namespace

void require_writable_directory(const std::filesystem::path& file) {
  const std::filesystem::path dir = file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(fmt::format("cannot create the directory '{}' for '{}': {}", dir.string(), file.string(), ec.message()));
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw Error(fmt::format("cannot write into '{}' (for '{}'): {}", dir.string(), file.string(), std::strerror(errno)));
}

void make_output_subdirectory(const std::filesystem::path& dir) {
  std::error_code ec;
  const auto st = std::filesystem::symlink_status(dir, ec);
  if (std::filesystem::is_symlink(st)) {
    // Replace the link, as a file's link is replaced: never write through it.
    if (::unlink(dir.c_str()) != 0) {
      const int err = errno;
      throw Error(fmt::format("cannot replace the symbolic link '{}' by a directory: {}", dir.string(), errno_text(err)));
    }
  } else if (std::filesystem::exists(st) && !std::filesystem::is_directory(st)) {
    throw Error(fmt::format("cannot make the directory '{}': a file of that name is in the way", dir.string()));
  }
  if (dir.has_parent_path()) std::filesystem::create_directories(dir.parent_path(), ec);
  if (::mkdir(dir.c_str(), 0777) != 0 && errno != EEXIST) {
    const int err = errno;
    throw Error(fmt::format("cannot make the directory '{}': {}", dir.string(), errno_text(err)));
  }
}

void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  if (path.empty() || path.filename().empty())
    throw Error(fmt::format("cannot write '{}': not a file name", path.string()));

  // Create a fresh temporary next to the target (O_EXCL: never reuse one).
  std::filesystem::path tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    tmp = temporary_name(path);
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) {
      const int err = errno;
      throw Error(fmt::format("cannot write '{}': cannot create a temporary file in '{}': {}",
                              path.string(), directory_of(path).string(), errno_text(err)));
    }
  }
  if (fd < 0)
    throw Error(fmt::format("cannot write '{}': no free temporary file name in '{}'", path.string(),
                            directory_of(path).string()));

  auto fail = [&](const char* what, int err) {
    if (fd >= 0) ::close(fd);
    ::unlink(tmp.c_str());
    throw Error(fmt::format("cannot write '{}': {} failed: {} (previous content kept)",
                            path.string(), what, errno_text(err)));
  };

  // Keep the permissions of the file we replace: lstat, so that a symbolic
  // link in the target's place lends nothing of what it points at (the
  // rename replaces the link itself, never its target).
  struct stat old {};
  if (::lstat(path.c_str(), &old) == 0 && S_ISREG(old.st_mode)) {
    if (::fchmod(fd, old.st_mode & 07777) != 0) fail("fchmod", errno);
  }
  if (const int err = write_all(fd, bytes.data(), bytes.size()); err != 0) fail("write", err);
  if (::fsync(fd) != 0) fail("fsync", errno);
  const int rc = ::close(fd);
  fd = -1;
  if (rc != 0) fail("close", errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("rename", errno);

  // Make the rename itself durable. Some file systems cannot fsync a
  // directory (EINVAL): the rename has happened, nothing more to do there.
  const std::filesystem::path dir = directory_of(path);
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) {
    const int err = errno;
    throw Error(fmt::format("wrote '{}' but cannot open its directory to sync it: {}",
                            path.string(), errno_text(err)));
  }
  if (::fsync(dfd) != 0 && errno != EINVAL) {
    const int err = errno;
    ::close(dfd);
    throw Error(fmt::format("wrote '{}' but fsync of its directory failed: {}", path.string(),
                            errno_text(err)));
  }
  ::close(dfd);
}

std::vector<std::string> remove_stale_temporaries(const std::filesystem::path& dir) {
  // ".<target>.tmp-<pid>-<hex salt>-<counter>", as temporary_name() makes them.
  std::vector<std::string> removed;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    const auto at = name.rfind(".tmp-");
    if (name.empty() || name[0] != '.' || at == std::string::npos || !e.is_regular_file(ec)) continue;
    const char* first = name.data() + at + 5;
    const char* last = name.data() + name.size();
    long pid = 0;
    const auto [end, err] = std::from_chars(first, last, pid);
    if (err != std::errc{} || end == last || *end != '-' || pid <= 0) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to ask)
    if (std::filesystem::remove(e.path(), ec)) removed.push_back(name);
  }
  return removed;
}

std::string read_file(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    throw Error(fmt::format("cannot read '{}': {}", path.string(), errno_text(err)));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || S_ISDIR(st.st_mode)) {
    const int err = S_ISDIR(st.st_mode) ? EISDIR : errno;
    ::close(fd);
    throw Error(fmt::format("cannot read '{}': {}", path.string(), errno_text(err)));
  }
  // A device or a pipe has no end to read to (/dev/zero would fill memory):
  // every file dragdem reads is a regular file of a known size.
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw Error(fmt::format("cannot read '{}': not a regular file (a device, a pipe or a socket)", path.string()));
  }
  std::string out;
  if (st.st_size > 0) out.reserve(static_cast<std::size_t>(st.st_size));
  char chunk[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      throw Error(fmt::format("cannot read '{}': {}", path.string(), errno_text(err)));
    }
    if (n == 0) break;
    out.append(chunk, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return out;
}

namespace {

bool is_gzip(std::string_view bytes) {
  return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
         static_cast<unsigned char>(bytes[1]) == 0x8b;
}

std::string gunzip(const std::filesystem::path& path, std::string_view in) {
  std::string out;
  out.reserve(in.size() * 4);
  z_stream zs{};
  if (inflateInit2(&zs, 16 + MAX_WBITS) != Z_OK)
    throw Error(fmt::format("cannot decompress '{}': zlib initialisation failed", path.string()));
  std::size_t pos = 0;
  char chunk[1 << 16];
  for (;;) {
    // Feed at most 1 GiB at a time so that the counts fit zlib's uInt.
    const std::size_t avail = std::min<std::size_t>(in.size() - pos, std::size_t{1} << 30);
    zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data() + pos));
    zs.avail_in = static_cast<uInt>(avail);
    zs.next_out = reinterpret_cast<Bytef*>(chunk);
    zs.avail_out = sizeof chunk;
    const int rc = inflate(&zs, Z_NO_FLUSH);
    pos += avail - zs.avail_in;
    out.append(chunk, sizeof chunk - zs.avail_out);
    if (rc == Z_STREAM_END) {
      if (pos == in.size()) break;
      if (!is_gzip(in.substr(pos))) {
        inflateEnd(&zs);
        throw Error(
            fmt::format("cannot decompress '{}': {} bytes of trailing data after the "
                        "gzip stream",
                        path.string(), in.size() - pos));
      }
      inflateReset(&zs);  // the next concatenated gzip member
      continue;
    }
    if (rc == Z_OK) continue;
    if (rc == Z_BUF_ERROR && pos == in.size()) {
      inflateEnd(&zs);
      throw Error(
          fmt::format("cannot decompress '{}': the gzip stream is truncated (was the "
                      "writer interrupted?)",
                      path.string()));
    }
    const std::string msg = zs.msg ? zs.msg : "error " + std::to_string(rc);
    inflateEnd(&zs);
    throw Error(fmt::format("cannot decompress '{}': corrupt gzip data: {}", path.string(), msg));
  }
  inflateEnd(&zs);
  return out;
}

}  // namespace

std::string read_text_file(const std::filesystem::path& path) {
  std::string bytes = read_file(path);
  if (!is_gzip(bytes)) return bytes;
  return gunzip(path, bytes);
}

bool has_gz_extension(const std::filesystem::path& path) { return path.extension() == ".gz"; }

// ---------------------------------------------------------------- OutputFile

namespace {
constexpr std::size_t kBufferLimit = std::size_t{1} << 20;

std::string gz_error_text(gzFile gz) {
  int errnum = 0;
  const char* msg = gzerror(gz, &errnum);
  if (errnum == Z_ERRNO) return errno_text(errno);
  return msg ? msg : "zlib error";
}
}  // namespace

OutputFile::OutputFile(std::filesystem::path path, Compression compression)
    : path_(std::move(path)), compression_(compression) {
  const int fd = open_fresh_file(path_);
  if (compression_ == Compression::none) {
    fd_ = fd;
  } else {
    gzFile gz = gzdopen(fd, "wb");
    if (gz == nullptr) {
      ::close(fd);
      throw Error(fmt::format("cannot open '{}' for writing: zlib could not start a gzip stream",
                              path_.string()));
    }
    gzbuffer(gz, 1 << 17);
    gz_ = gz;
  }
  buffer_.reserve(kBufferLimit + 4096);
}

OutputFile::~OutputFile() { close_quietly(); }

OutputFile::OutputFile(OutputFile&& other) noexcept
    : path_(std::move(other.path_)),
      compression_(other.compression_),
      fd_(std::exchange(other.fd_, -1)),
      gz_(std::exchange(other.gz_, nullptr)),
      buffer_(std::move(other.buffer_)) {}

OutputFile& OutputFile::operator=(OutputFile&& other) noexcept {
  if (this != &other) {
    close_quietly();
    path_ = std::move(other.path_);
    compression_ = other.compression_;
    fd_ = std::exchange(other.fd_, -1);
    gz_ = std::exchange(other.gz_, nullptr);
    buffer_ = std::move(other.buffer_);
  }
  return *this;
}

void OutputFile::write(std::string_view bytes) {
  if (!is_open()) throw Error(fmt::format("cannot write '{}': file is closed", path_.string()));
  buffer_.append(bytes);
  if (buffer_.size() >= kBufferLimit) drain();
}

void OutputFile::drain() {
  if (buffer_.empty()) return;
  if (fd_ >= 0) {
    if (const int err = write_all(fd_, buffer_.data(), buffer_.size()); err != 0)
      throw Error(fmt::format("cannot write '{}': {}", path_.string(), errno_text(err)));
  } else if (gz_ != nullptr) {
    auto gz = static_cast<gzFile>(gz_);
    std::size_t done = 0;
    while (done < buffer_.size()) {
      const auto n = static_cast<unsigned>(std::min<std::size_t>(buffer_.size() - done, 1u << 30));
      if (gzwrite(gz, buffer_.data() + done, n) != static_cast<int>(n))
        throw Error(fmt::format("cannot write '{}': {}", path_.string(), gz_error_text(gz)));
      done += n;
    }
  }
  buffer_.clear();
}

void OutputFile::flush() {
  if (!is_open()) return;
  drain();
  if (gz_ != nullptr) {
    auto gz = static_cast<gzFile>(gz_);
    if (gzflush(gz, Z_SYNC_FLUSH) != Z_OK)
      throw Error(fmt::format("cannot write '{}': {}", path_.string(), gz_error_text(gz)));
  }
}

void OutputFile::close() {
  if (!is_open()) return;
  try {
    drain();
  } catch (...) {
    close_quietly();
    throw;
  }
  if (fd_ >= 0) {
    const int rc = ::close(std::exchange(fd_, -1));
    if (rc != 0) {
      const int err = errno;
      throw Error(
          fmt::format("cannot write '{}': close failed: {}", path_.string(), errno_text(err)));
    }
  } else {
    auto gz = static_cast<gzFile>(std::exchange(gz_, nullptr));
    const int rc = gzclose(gz);
    if (rc != Z_OK)
      throw Error(fmt::format("cannot write '{}': closing the gzip stream failed ({})",
                              path_.string(), rc == Z_ERRNO ? errno_text(errno) : "zlib error"));
  }
}

void OutputFile::rename_to(const std::filesystem::path& target) {
  if (!is_open()) throw Error(fmt::format("cannot rename '{}': file is closed", path_.string()));
  flush();
  if (::rename(path_.c_str(), target.c_str()) != 0) {
    const int err = errno;
    throw Error(fmt::format("cannot rename '{}' to '{}': {}", path_.string(), target.string(), errno_text(err)));
  }
  path_ = target;
}

void OutputFile::close_quietly() noexcept {
  try {
    drain();
  } catch (...) {
  }
  buffer_.clear();
  if (fd_ >= 0) ::close(std::exchange(fd_, -1));
  if (gz_ != nullptr) gzclose(static_cast<gzFile>(std::exchange(gz_, nullptr)));
}

// ------------------------------------------------------------ number parsing

namespace {
// One sign at most: from_chars takes a '-' but no '+', so a '+' is removed
// first, and a sign after it ("+-2", "++1") is refused, not read as "-2".
bool one_leading_plus_removed(std::string_view& text) {
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
    if (!text.empty() && (text.front() == '+' || text.front() == '-')) return false;
  }
  return !text.empty();
}
}  // namespace

bool parse_double(std::string_view text, double& value) {
  if (!one_leading_plus_removed(text)) return false;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value, std::chars_format::general);
  return ec == std::errc() && ptr == end;
}

std::vector<std::string_view> split_ws(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != '\r') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

bool parse_int64(std::string_view text, std::int64_t& value) {
  if (!one_leading_plus_removed(text)) return false;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  return ec == std::errc() && ptr == end;
}

}  // namespace dragdem::io

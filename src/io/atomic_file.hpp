#pragma once
// Low-level file helpers of the io layer, every one checked: each failing
// system call becomes a dragdem::Error that names the path and strerror.
//
//  - write_file_atomically: replace a file so that readers (and a crash) see
//    either the whole old content or the whole new content, never a mix.
//  - read_file / read_text_file: a whole file into memory (the latter also
//    decompresses gzip, detected by its magic bytes, not by the name).
//  - OutputFile: a buffered, checked output stream, plain or gzip, used by
//    the CSV table writer and the dump writer.
//  - parse_double / parse_int64 / split_ws: the strict number parsing and the
//    word splitting all readers share.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace dragdem::io {

// Writes `bytes` to a new temporary file in the target's directory, flushes
// and fsyncs it, renames it over `path` and fsyncs the directory. The new
// file gets mode 0666 & ~umask, or the previous target's mode if it existed.
// On any failure (directory missing or unwritable, disk full, ...) throws
// Error naming the path and the system's reason, removes the temporary file
// and leaves the previous target untouched.
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

// Makes `dir`, a directory of outputs inside an output directory (vtk/,
// snapshots/), as a real directory: a symbolic link in its place is removed
// (its target is left alone), so nothing is written through it. Throws Error
// naming the directory when a file is in the way or it cannot be made.
void make_output_subdirectory(const std::filesystem::path& dir);

// Makes the directory that `file` will be written into (its parent; "." when
// it has none) and checks that it can be written, so that a long computation
// whose result goes there fails before it starts, not after. Throws Error
// naming the directory and the reason.
void require_writable_directory(const std::filesystem::path& file);

// Removes, in `dir`, the temporary files write_file_atomically left behind
// when its process was killed mid-write (SIGKILL, power loss): those named
// as it names them whose process id is not a running process. Returns the
// names removed. A temporary of a live process is never touched.
std::vector<std::string> remove_stale_temporaries(const std::filesystem::path& dir);

// The whole content of a file, byte for byte. Throws Error naming the path
// when it is missing, a directory or unreadable.
std::string read_file(const std::filesystem::path& path);

// Like read_file, but a file that starts with the gzip magic bytes is
// decompressed (several concatenated gzip members are read as one stream).
// A truncated or corrupt gzip stream throws Error.
std::string read_text_file(const std::filesystem::path& path);

// True when the name ends in ".gz".
bool has_gz_extension(const std::filesystem::path& path);

// A buffered output file that reports every failure. Opening replaces an
// existing file by a new one (created beside it and renamed over it): a
// symbolic or hard link in its place is replaced, its target never written. write() buffers; flush() hands the buffer to the operating
// system (for gzip: a Z_SYNC_FLUSH, so that everything written so far can
// be decompressed); close() flushes and closes, and throws if anything went
// wrong. The destructor closes too but cannot report errors: call close().
class OutputFile {
 public:
  enum class Compression { none, gzip };

  OutputFile(std::filesystem::path path, Compression compression);
  ~OutputFile();
  OutputFile(OutputFile&& other) noexcept;
  OutputFile& operator=(OutputFile&& other) noexcept;
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void write(std::string_view bytes);
  void flush();
  void close();
  // Flushes, renames the file to `target` (replacing it atomically; the same
  // file system) and goes on writing under that name: a file's new content
  // can be built beside it and swapped in only once it is complete.
  void rename_to(const std::filesystem::path& target);

  bool is_open() const { return fd_ >= 0 || gz_ != nullptr; }
  const std::filesystem::path& path() const { return path_; }

 private:
  void drain();  // buffer -> file descriptor or gzip stream
  void close_quietly() noexcept;

  std::filesystem::path path_;
  Compression compression_ = Compression::none;
  int fd_ = -1;
  void* gz_ = nullptr;  // gzFile
  std::string buffer_;
};

// Parses the whole of `text` as a number (one optional leading sign, '+' or
// '-', so "+-2" is refused; "nan" and "inf" parse, callers that need finite
// values check).
// Returns false when `text` is empty or not entirely a number.
bool parse_double(std::string_view text, double& value);
bool parse_int64(std::string_view text, std::int64_t& value);
// The words of a line, split at spaces, tabs and carriage returns.
std::vector<std::string_view> split_ws(std::string_view s);

}  // namespace dragdem::io

#include "run/bed_cache.hpp"

#include <fcntl.h>
#include <stdio.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/error.hpp"
#include "fmt/format.h"
#include "io/atomic_file.hpp"

namespace dragdem::run {
namespace fs = std::filesystem;

namespace {

// `file` renamed to the first free <name>.corrupt-<n> (never over another:
// RENAME_NOREPLACE); nothing when it is gone already (another process moved
// it). Throws Error when it cannot be moved.
std::optional<fs::path> move_aside(const fs::path& file, const std::string& why, const std::string& what) {
  for (int n = 1; n <= 1000; ++n) {
    const fs::path kept = file.string() + ".corrupt-" + std::to_string(n);
    int rc = ::renameat2(AT_FDCWD, file.c_str(), AT_FDCWD, kept.c_str(), RENAME_NOREPLACE);
    if (rc != 0 && errno == EINVAL) {
      // A file system without RENAME_NOREPLACE (some network ones): a look first, then a plain rename.
      std::error_code ec;
      if (fs::exists(fs::symlink_status(kept, ec))) continue;
      rc = std::rename(file.c_str(), kept.c_str());
    }
    if (rc == 0) return kept;
    if (errno == EEXIST) continue;
    if (errno == ENOENT) return std::nullopt;
    const int err = errno;
    throw Error(fmt::format("{}. It is a file of the bed cache ({}), which pouring makes again, but it cannot be moved "
                            "aside ({}): delete it (rm '{}') and run again",
                            why, what, std::strerror(err), file.string()));
  }
  throw Error(fmt::format("{}. It is a file of the bed cache ({}), and 1000 corrupt copies of it are kept beside it: "
                          "delete them and it (rm '{}'*) and run again",
                          why, what, file.string()));
}

}  // namespace

std::optional<io::Checkpoint> read_cache_entry(const fs::path& file, const std::string& what, Unusable unusable,
                                               const std::function<std::string(const io::Checkpoint&)>& problem) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(file, ec))) return std::nullopt;
  const std::string bytes = io::read_file(file);  // permissions, a directory: the user's to fix, named
  std::string why;
  try {
    auto ck = io::decode_checkpoint(bytes, file.string());
    if (problem) why = problem(ck);
    if (why.empty()) return ck;
    why = fmt::format("'{}' is not {}: {}", file.string(), what, why);
  } catch (const Error& e) {
    why = e.what();
  }
  if (unusable == Unusable::Skip) return std::nullopt;
  if (const auto kept = move_aside(file, why, what))
    std::fputs(fmt::format("[prepare] WARNING: {}. It is a file of the bed cache ({}), which pouring makes again: "
                           "moved aside as {} (kept for a look; delete it when done), and the bed is poured from the "
                           "start\n",
                           why, what, kept->string())
                   .c_str(),
               stderr);
  return std::nullopt;
}

fs::path cache_lock_of(const fs::path& file) {
  fs::path p = file;
  return p.replace_extension(".lock");
}

}  // namespace dragdem::run

#pragma once
// Reading back the files of the bed cache: a bed (bed-<key>.ckpt), a shared
// bed (bed-base-<key>.ckpt) and an interrupted pour (bed-<key>.pour.ckpt).
// They are the cache's own, made again by pouring, so one that cannot be
// used (corrupt, truncated, another bed's) is not an error that fails every
// case using it on every retry (issue 34, defect 20): it is moved aside as
// <name>.corrupt-<n>, kept for a look and never removed, the reader says so
// and pours the bed again. Where it cannot be moved, the error names it and
// says that it can be deleted.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "io/checkpoint.hpp"

namespace dragdem::run {

// What a reader does with an entry it cannot use.
enum class Unusable {
  Skip,      // leave it: read without the entry's lock, another process may be writing it
  SetAside,  // move it aside: read under the entry's lock (or by its only writer)
};

// The checkpoint in `file`, or nothing when there is none or it cannot be
// used: it does not decode, or `problem` (when given) says why it is not the
// entry it should be. `what` names the entry in the messages ("the cached
// bed"). An unreadable file (permissions, a directory) throws Error naming it.
std::optional<io::Checkpoint> read_cache_entry(const std::filesystem::path& file, const std::string& what,
                                               Unusable unusable,
                                               const std::function<std::string(const io::Checkpoint&)>& problem = {});

// The lock a pour of the entry `file` holds (<name>.lock beside it, waited
// for), so that the runs that need the same missing bed pour it once.
std::filesystem::path cache_lock_of(const std::filesystem::path& file);

}  // namespace dragdem::run

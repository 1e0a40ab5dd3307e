#pragma once
// An advisory lock on a file (flock), held for the life of the object: one
// process at a time does what the lock guards (writes a campaign's database,
// pours a bed that several beds are carved from). The lock file holds the
// holder's pid, for a person who wonders who holds it.
#include <filesystem>
#include <functional>

namespace dragdem::io {

class FileLock {
 public:
  enum class Mode { Try, Wait };
  // Try: throws Error (from `busy`'s message) when another process holds it.
  // Wait: calls `waiting` once, then blocks until the lock is free.
  FileLock(const std::filesystem::path& file, Mode mode, const std::function<std::string()>& busy,
           const std::function<void()>& waiting = {});
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_ = -1;
};

// True when another process (or another open of the file) holds the lock
// on `file` now; false when it is free or the file does not exist. Only a
// look: the lock is not kept.
bool lock_held(const std::filesystem::path& file);

}  // namespace dragdem::io

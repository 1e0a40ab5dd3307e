#pragma once
// A run directory as a whole: the files a run writes there, the refusal to
// replace a run without --force, --force emptying what it replaces, and the
// lock that keeps a second run (or resume, or Slurm task) out while one runs.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/file_lock.hpp"

namespace dragdem::run {

// The names a run writes in its directory (files and directories), and
// nothing else: --force removes these, never a file of the user's.
const std::vector<std::string>& run_outputs();

// A finished or interrupted run is not replaced without --force: throws Error
// naming what is there and what to do.
void refuse_to_overwrite(const std::filesystem::path& dir);

// For --force: removes every run output in `dir` (links as links, never their
// targets), the resume's leftovers and stale temporaries, so that nothing of
// the replaced run is read as this one's. Refuses (Error) when one of `inputs`
// (the bed to start from) is among them: it would be gone before it is read.
// Returns how many entries were removed.
int clear_run(const std::filesystem::path& dir, const std::vector<std::filesystem::path>& inputs);

// The directory's lock (run.lock, flock), held while a run, a resume or a
// Slurm task writes there. Creating the directory is part of taking it;
// release_if_unused() removes both again when the run never started, so a
// refused run leaves nothing behind.
class RunDirLock {
 public:
  // Throws Error naming the directory when another process holds the lock.
  explicit RunDirLock(const std::filesystem::path& dir);
  ~RunDirLock();
  RunDirLock(const RunDirLock&) = delete;
  RunDirLock& operator=(const RunDirLock&) = delete;
  void started() { made_.clear(); }  // the directory is the run's now: keep it

 private:
  void remove_if_unused() noexcept;

  std::filesystem::path dir_;
  std::vector<std::filesystem::path> made_;  // the directories the constructor made, innermost first
  std::unique_ptr<io::FileLock> lock_;
};

// True when a process holds `dir`'s run lock (a run is writing there now).
bool run_dir_busy(const std::filesystem::path& dir);

}  // namespace dragdem::run

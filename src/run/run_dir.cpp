#include "run/run_dir.hpp"

#include "core/error.hpp"
#include "fmt/format.h"
#include "io/atomic_file.hpp"
#include "io/output_guard.hpp"

namespace dragdem::run {
namespace fs = std::filesystem;

namespace {
constexpr const char* kLockName = "run.lock";

std::string busy_message(const fs::path& dir) {
  return fmt::format("{}: another dragdem run (or resume, or Slurm task) is writing there now ({} is locked); wait "
                     "for it to end, or choose another -o",
                     dir.string(), (dir / kLockName).string());
}
}  // namespace

const std::vector<std::string>& run_outputs() {
  static const std::vector<std::string> names = {
      "config.toml", "series.csv", "series.csv.gz", "summary.json", "profile_theta.csv", "final.ckpt",
      "checkpoint.ckpt", "dump.lammpstrj", "contacts.dump", "frames.pvd", "vtk", "snapshots"};
  return names;
}

void refuse_to_overwrite(const fs::path& dir) {
  if (fs::exists(dir / "checkpoint.ckpt"))
    throw Error(fmt::format("{} holds an interrupted run (checkpoint.ckpt): continue it with dragdem run --resume {}, "
                            "or pass --force to start again there",
                            dir.string(), dir.string()));
  if (fs::exists(dir / "summary.json") || fs::exists(dir / "final.ckpt"))
    throw Error(fmt::format("{} holds a run already (summary.json, final.ckpt): refusing to replace it; choose another "
                            "-o or run.output, remove it, or pass --force",
                            dir.string()));
}

int clear_run(const fs::path& dir, const std::vector<fs::path>& inputs) {
  std::vector<fs::path> doomed;
  std::error_code ec;
  for (const auto& name : run_outputs())
    if (fs::exists(fs::symlink_status(dir / name, ec))) doomed.push_back(dir / name);
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().filename().string().rfind(".resume-", 0) == 0) doomed.push_back(e.path());
  for (const auto& p : doomed)
    for (const auto& in : inputs) {
      const bool inside = !in.empty() && fs::is_directory(fs::symlink_status(p, ec)) &&
                          fs::weakly_canonical(in, ec).string().rfind(fs::weakly_canonical(p, ec).string() + "/", 0) == 0;
      if (io::same_file(p, in) || inside)
        throw Error(fmt::format("--force would remove '{}', which this run reads ('{}'); copy it elsewhere first",
                                p.string(), in.string()));
    }
  int removed = 0;
  for (const auto& p : doomed) {
    // remove_all removes a link itself, not what it points at.
    const auto n = fs::remove_all(p, ec);
    if (ec) throw Error(fmt::format("--force: cannot remove '{}' of the run it replaces: {}", p.string(), ec.message()));
    removed += static_cast<int>(n > 0);
  }
  removed += static_cast<int>(io::remove_stale_temporaries(dir).size());
  return removed;
}

RunDirLock::RunDirLock(const fs::path& dir) : dir_(dir) {
  std::error_code ec;
  // The directories this makes (runs/ and runs/<name>), innermost first, to remove again.
  for (fs::path p = dir.lexically_normal(); !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
    made_.push_back(p);
    if (p == p.parent_path()) break;
  }
  fs::create_directories(dir, ec);
  if (ec) throw Error(fmt::format("cannot create the run directory '{}': {}", dir.string(), ec.message()));
  try {
    lock_ = std::make_unique<io::FileLock>(dir / kLockName, io::FileLock::Mode::Try, [&] { return busy_message(dir); });
  } catch (...) {
    remove_if_unused();
    throw;
  }
}

void RunDirLock::remove_if_unused() noexcept {
  if (made_.empty()) return;
  lock_.reset();
  std::error_code ec;
  fs::remove(dir_ / kLockName, ec);
  // fs::remove takes only empty directories: what a refused run may have begun stays for a look.
  for (const auto& p : made_)
    if (!fs::remove(p, ec)) break;
  made_.clear();
}

RunDirLock::~RunDirLock() { remove_if_unused(); }

bool run_dir_busy(const fs::path& dir) { return io::lock_held(dir / kLockName); }

}  // namespace dragdem::run

#include "campaign/case_lock.hpp"

#include "core/error.hpp"
#include "fmt/format.h"
#include "run/run_dir.hpp"

namespace fs = std::filesystem;

namespace dragdem::campaign {

// Under locks/, not beside the case directories: whatever lists a series'
// directories (tools, a person) finds only cases there.
fs::path case_lock_file(const Campaign& cp, const Case& c) { return cp.output / "locks" / (c.dir + ".lock"); }

fs::path partial_dir_of(const Campaign& cp, const Case& c) { return cp.output / (c.dir + ".partial"); }

std::unique_ptr<io::FileLock> claim_case(const Campaign& cp, const Case& c) {
  const fs::path file = case_lock_file(cp, c);
  fs::create_directories(file.parent_path());
  std::unique_ptr<io::FileLock> lock;
  try {
    lock = std::make_unique<io::FileLock>(file, io::FileLock::Mode::Try, [&] {
      return fmt::format("case {}: another process runs it now (it holds {})", case_label(c), file.string());
    });
  } catch (const Error&) {
    // Held by another: not ours to run now. A lock file that cannot be opened is an error to report.
    if (!io::lock_held(file)) throw;
    return nullptr;
  }
  if (run::run_dir_busy(partial_dir_of(cp, c))) return nullptr;
  return lock;
}

bool running_elsewhere(const Campaign& cp, const Case& c) {
  return io::lock_held(case_lock_file(cp, c)) || run::run_dir_busy(partial_dir_of(cp, c));
}

}  // namespace dragdem::campaign

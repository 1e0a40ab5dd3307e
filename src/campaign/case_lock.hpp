#pragma once
// Who runs a case now. A case of a campaign may be run by a local sweep or
// by a Slurm task (`--run-case`), on this machine or another that shares the
// output directory; each takes the case's lock, <output>/locks/<case dir>.lock, for
// as long as it touches the case's directories (from before it clears
// <dir>.partial to after it renames it), so that no one starts a case that
// another is running, and no one removes or renames another's directory
// (issue 34, defect 5).
#include <filesystem>
#include <memory>

#include "campaign/campaign.hpp"
#include "io/file_lock.hpp"

namespace dragdem::campaign {

std::filesystem::path case_lock_file(const Campaign& cp, const Case& c);
// <output>/<case dir>.partial: where the case's run writes until it is done.
std::filesystem::path partial_dir_of(const Campaign& cp, const Case& c);

// The case's lock, taken to run the case here; nothing when another process
// holds it, or is running in the case's .partial directory (its run.lock is
// held: a run started by a dragdem that took no case lock).
std::unique_ptr<io::FileLock> claim_case(const Campaign& cp, const Case& c);

// Whether another process runs the case now (its lock or its run's lock is
// held); a look only, for a sweep deciding which directories are its own.
bool running_elsewhere(const Campaign& cp, const Case& c);

}  // namespace dragdem::campaign

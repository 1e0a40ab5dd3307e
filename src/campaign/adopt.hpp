#pragma once
// Finished runs in a campaign's case directories that its database does not
// record as done: the database was emptied, deleted or replaced by an older
// copy, or a sweep was killed between a case's rename and its record (issue
// 34, defect 21). A sweep never runs a case over a finished run: the run is
// recorded done when it is this case's, and refused, naming its directory,
// when it is not, before anything runs or is written.
#include <cstddef>
#include <filesystem>
#include <vector>

#include "campaign/campaign.hpp"
#include "campaign/database.hpp"

namespace dragdem::campaign {

// Every case the database does not record as done whose directory holds a
// finished run (summary.json, status "ok"): recorded done (event 'adopted')
// when its case.toml resolves to the case's physics (the rule of
// campaign.reuse: the same configuration but for run.name and bed.cache).
// Throws Error naming the directory, and the first difference, when one is
// not the case's (or has no case.toml). A case --rerun-unsteady asked to run
// again is left to run. Returns the indices of the cases adopted.
std::vector<std::size_t> adopt_finished_dirs(Database& db, const Campaign& cp);

}  // namespace dragdem::campaign

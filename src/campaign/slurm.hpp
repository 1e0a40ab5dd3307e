#pragma once
// A campaign on a Slurm cluster, from the submitting node:
//   dragdem sweep CAMPAIGN --slurm [...]   collect, then submit what is unfinished or failed
//   dragdem sweep CAMPAIGN --collect       merge the tasks' result files into the database
//   dragdem sweep CAMPAIGN --status        collect, then show every case's state
// The database is written here only (under campaign.lock); the tasks write
// their own result files (slurm_task.hpp). <output>/slurm/ holds the
// scripts, the tasks' logs and jobs.tsv (job id, task, case directory of
// every submitted task). See docs/campaigns.md, "On a cluster".
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "campaign/campaign.hpp"
#include "campaign/database.hpp"
#include "campaign/records.hpp"
#include "campaign/slurm_script.hpp"

namespace dragdem::campaign {

// A case's state as --status shows it.
enum class ClusterState { Pending, Queued, Running, Done, Failed };
const char* to_string(ClusterState s);

struct CollectCounts {
  int done = 0, failed = 0;  // newly recorded
};

// Merges the result files of the campaign's cases into the database (whose
// cases must be inserted): a task's done case is recorded done, a failed one
// failed; a case the database has as done is never changed, and a result
// already merged is not merged twice.
CollectCounts collect_results(const Campaign& cp, Database& db);

// The cases to submit: not done, failed only when campaign.retry_failed,
// and not queued or running in Slurm now (`active`: case directories).
std::vector<std::size_t> cases_to_submit(const Campaign& cp, const std::map<std::string, Row>& rows,
                                         const std::set<std::string>& active);

// The case directories of jobs.tsv and Slurm's state of each task still in
// squeue ("PENDING", "RUNNING", ...); nothing when squeue cannot be asked.
std::optional<std::map<std::string, std::string>> slurm_states(const Campaign& cp);

int submit_slurm(const std::filesystem::path& campaign_file, const SlurmOptions& opt);
int collect_slurm(const std::filesystem::path& campaign_file, bool show_status);

}  // namespace dragdem::campaign

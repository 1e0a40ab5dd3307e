#pragma once
// The Slurm job-array scripts of `dragdem sweep CAMPAIGN --slurm`: what to
// submit, written as text, without running anything (slurm.cpp submits).
//
//  - with bed.placement = "inserted", when shared beds the cases' beds are
//    carved from are missing: first an array that pours them (one task per
//    shared bed, `dragdem prepare --shared`), so that no carving pours one;
//  - one array that prepares the beds the cases lack (one task per bed);
//  - the cases, one array task per case, grouped into arrays by time limit:
//    each case's limit is its estimated run (grain-steps x ns per
//    grain-step / cpus, times a safety margin, plus a start-up allowance)
//    rounded up to a step of a ladder (10 min, 30 min, 1 h, 2 h, 4 h, ...)
//    and capped at --time; a case longer than its limit is warned
//    (--signal=B:USR1@warn), checkpoints and requeues itself.
// Every task runs `dragdem sweep CAMPAIGN --run-case DIR` (slurm_task.hpp).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "campaign/campaign.hpp"

namespace dragdem::campaign {

struct SlurmOptions {
  std::string partition, account;
  std::string extra;              // more sbatch options, e.g. "--qos=long --mem=4G"
  std::string time;               // the most a task may ask for (Slurm's formats); "" = 24:00:00
  int cpus_per_task = 0;          // 0: campaign.threads_per_case
  double ns_per_grain_step = 45;  // one thread's speed (the cost model of --estimate)
  double margin = 1.5;            // the estimate times this, plus kStartupSeconds
  int signal_before = 0;          // seconds of warning before the limit; 0: min(600, limit / 2)
  int max_requeues = 100;         // a task requeued this often stops requeueing itself
  bool dry_run = false;           // write the scripts, submit nothing
  std::filesystem::path program;  // the dragdem binary the tasks run
};

inline constexpr int kStartupSeconds = 120;

// One array job: its items (bed configurations or case directories), one per task.
struct ArrayJob {
  enum class Kind { SharedBeds, Beds, Cases };
  Kind kind = Kind::Cases;
  int time_limit = 0;  // seconds
  int warn = 0;        // seconds before the limit the warning signal comes
  std::vector<std::string> items;
  std::vector<std::size_t> cases;  // Kind::Cases: the campaign's case indices, in task order
  std::filesystem::path script;
  std::string text;
};

// In the order they are submitted, each after the one before (afterany).
struct SlurmPlan {
  std::optional<ArrayJob> shared;  // absent when no shared bed that a bed to prepare is carved from is missing
  std::optional<ArrayJob> beds;    // absent when every bed is prepared
  std::vector<ArrayJob> cases;   // shortest limit first
};

// Every value that reaches a script (issue 34, defect 3): those on #SBATCH
// lines (--partition, --account, each word of --extra, campaign.name, the
// log directory) may hold no control character, space or quote, the rest
// (paths, single-quoted) no control character. Throws Error naming the option
// or key; called before anything is written or submitted.
void check_script_values(const Campaign& cp, const SlurmOptions& opt);
void check_script_word(const std::string& value, const std::string& what);
// `s` in single quotes for a POSIX shell.
std::string shell_quote(const std::string& s);

// Slurm's time formats: "M", "M:S", "H:M:S", "D-H", "D-H:M", "D-H:M:S".
// Throws Error naming `what` (e.g. "--time") on anything else or on zero.
int parse_slurm_time(const std::string& text, const std::string& what);
std::string format_slurm_time(int seconds);  // "HH:MM:SS", or "D-HH:MM:SS" from a day on

// The estimated wall seconds of one case on `cpus` threads (no margin).
double case_seconds(const Case& c, double ns_per_grain_step, int cpus);
// The time limit a case's task asks for: the estimate with its margin, up the ladder, capped.
int case_time_limit(const Case& c, const SlurmOptions& opt, int cpus);

// The configuration a bed task prepares `bed_file` from: <name>.toml beside it.
std::filesystem::path bed_config_file(const std::string& bed_file);
// Whether the case's bed is to be carved from a shared bed that is missing too.
bool needs_shared_pour(const Case& c);

// The scripts for the given cases (indices into cp.cases), in `dir`
// (named <campaign>-<stamp>-shared-beds.sh, <campaign>-<stamp>-beds.sh,
// <campaign>-<stamp>-cases-<limit>.sh). A bed (and a shared bed) is listed
// once however many cases use it, and only if its file is missing. Writes nothing.
SlurmPlan plan_slurm(const Campaign& cp, const std::vector<std::size_t>& cases, const SlurmOptions& opt,
                     const std::filesystem::path& dir, const std::string& stamp);

}  // namespace dragdem::campaign

#pragma once
// One case of a campaign run as one Slurm array task (`dragdem sweep
// CAMPAIGN --run-case DIR`), and the result file through which it reports
// to the submitting node: <output>/<case dir>.result.json, written
// atomically, by this task only. No task opens the database: `--collect`
// on the submitting node merges the result files into it.
#include <filesystem>
#include <optional>
#include <string>

#include "campaign/campaign.hpp"

namespace dragdem::campaign {

// What a task last reported about its case.
enum class TaskOutcome { Running, Interrupted, Done, Failed };
const char* to_string(TaskOutcome o);

struct TaskResult {
  TaskOutcome outcome = TaskOutcome::Running;
  std::string dir;         // the case directory, relative to the campaign output
  std::string job;         // Slurm's job id of the task ("123_4"), "" outside Slurm
  int restarts = 0;        // SLURM_RESTART_COUNT of the last attempt
  int attempts = 0;        // starts of the case by tasks (a requeue is one more)
  double started = 0;      // Unix time of the first start
  double finished = 0;     // of the last end (0 while running)
  double wall = 0;         // seconds the case ran, over every attempt
  bool checkpoint = false; // Interrupted: a checkpoint to continue from is kept
  std::string error;       // Failed: why, with the tail of the run's log
};

std::filesystem::path result_file(const Campaign& cp, const Case& c);
// The result file of a case, nothing when it has none; throws Error naming
// the file when it is unreadable or malformed.
std::optional<TaskResult> read_result(const std::filesystem::path& file);
void write_result(const std::filesystem::path& file, const TaskResult& r);

// Exit codes of --run-case besides 0 (done) and the run's own 1 / 2 (failed).
inline constexpr int kTaskInterrupted = 3;  // stopped by a signal; its checkpoint kept

// Runs the case `dir` of the campaign with `threads` threads (a child
// `program run`), or continues it from its checkpoint. SIGUSR1 (Slurm's
// warning, passed on by the task's shell) is passed on to the run as
// SIGTERM: it stops with a checkpoint. SIGTERM and SIGINT are not passed on:
// Slurm and the terminal signal the run itself. Writes the result file at the start and
// at the end. Holds the case's lock (case_lock.hpp) throughout: a case that
// another process runs now is left alone, its result file unwritten.
// Returns 0 (done, or already done), kTaskInterrupted (also when the case
// runs elsewhere), or the failed run's exit code.
int run_slurm_task(const Campaign& cp, const std::string& dir, int threads, const std::filesystem::path& program);

}  // namespace dragdem::campaign

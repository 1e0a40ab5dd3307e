#pragma once
// A campaign: a grid of drag runs (shapes x frictions x velocities x depths
// x replicas) described by a TOML file, run side by side as child
// processes, its state in an SQLite database that makes it resumable.
#include <filesystem>
#include <optional>
#include <string>

namespace dragdem::campaign {

struct SweepOptions {
  int jobs = 0;          // cases at once (0: from the campaign file, else the number of cores)
  bool quiet = false;
  bool rerun_unsteady = false;    // done cases without a steady state run again
  std::filesystem::path program;  // the dragdem binary that runs each case
};

// How far a bed's pour is, from its log's last line ("[prepare] settling:
// t = 85.5, ..."): the simulated time, for the sweep's status line; none
// before the first such line.
std::optional<double> pour_time_of(const std::string& last_log_line);

// The exit code of a sweep that left cases to the other processes running
// them (Slurm tasks, a sweep on another machine): every other case is done.
inline constexpr int kRunningElsewhere = 3;

// Runs (or resumes) the campaign; returns the process exit code: 0 when every
// case is done, 2 when one failed, kRunningElsewhere, 128 + a signal.
int run_sweep(const std::filesystem::path& campaign_file, const SweepOptions& opt);

}  // namespace dragdem::campaign

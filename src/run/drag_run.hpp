#pragma once
// A drag run from a configuration: prepare (or reuse) a settled bed, drag
// the intruder at constant velocity, sample it, and write the run directory:
//   config.toml          the resolved configuration (every default filled in)
//   series.csv[.gz]      t, x, F_D, F_L, torque, N every sampling interval
//   summary.json         steady-state means with standard errors, dt, timing
//   profile_theta.csv    drag, lift and contacts per contact angle (steady state)
//   final.ckpt           the final state (checkpoint.ckpt while running)
//   dump.lammpstrj       LAMMPS text dump frames, if output.dump_every > 0
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "config/config.hpp"
#include "core/error.hpp"
#include "nlohmann/json.hpp"

namespace dragdem::run {

struct RunProgress {
  std::int64_t step = 0, total_steps = 0;  // drag steps done, and at the maximum travel
  double travel = 0;                       // d travelled
  double wall_seconds = 0;                 // since this invocation's drag started
};

struct RunOptions {
  std::optional<std::filesystem::path> bed;     // overrides bed.file
  std::optional<std::filesystem::path> output;  // overrides run.output
  // Continue the interrupted run in this directory from its checkpoint.ckpt
  // (the configuration comes from the checkpoint).
  std::optional<std::filesystem::path> resume;
  bool quiet = false;
  bool force = false;  // replace a run already in the output directory
  // For tests: stop (as on SIGINT) or die without a word (as on SIGKILL) after this step.
  std::optional<std::int64_t> stop_at_step, crash_at_step;
  // Called on the running thread about every callback_every seconds of the
  // drag, and once at its end: for a caller's progress display, and for a
  // binding to notice Ctrl-C in its own way and call request_stop() (the
  // run then writes its checkpoint and throws Interrupted, as on SIGINT).
  std::function<void(const RunProgress&)> on_progress;
  double callback_every = 0.2;
};

// A run stopped by SIGINT/SIGTERM after writing its checkpoint; what() says how to resume.
class Interrupted : public Error {
 public:
  using Error::Error;
};
// Thrown by RunOptions::crash_at_step: leaves everything as a SIGKILL would.
class SimulatedCrash : public std::exception {};

// Runs the drag and writes the run directory; returns the summary.
nlohmann::json run_drag(const config::Config& c, const RunOptions& opt);

}  // namespace dragdem::run

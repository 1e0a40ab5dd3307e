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
#include "engine/engine.hpp"
#include "io/checkpoint.hpp"
#include "nlohmann/json.hpp"
#include "scene/scene.hpp"

namespace dragdem::run {

// The Hertz contact duration of a head-on impact at speed v for effective
// mass m and effective radius R: t_c = 2.943 (5 m v^2 / (4 kn sqrt(R)))^(2/5) / v.
double hertz_contact_time(double meff, double reff, double kn, double v);

struct TimeStep {
  double dt = 0;
  double contact_time = 0;  // t_c at impact_speed (computed also when dt was set by the user)
  double impact_speed = 0;
  std::int64_t steps_per_sample = 1;
  std::string source;  // how dt was chosen, for the log and the summary
};
// dt from [time] (or from the Hertz contact time of the heaviest grain
// against the intruder), adjusted down so the sampling interval is a whole
// number of steps.
TimeStep choose_time_step(const config::Config& c, double impact_speed);

// The most steps one run may take (1e10: some 40 days of a 6500-grain bed on
// two cores); a longer one is a mistake in dt, density, stiffness or travel.
inline constexpr double kMaxSteps = 1e10;
// A time step longer than t_c / 5 cannot resolve a contact (time.contact_steps
// itself may not go below 5).
inline constexpr double kMinContactSteps = 5;
// Refuses (dragdem::Error naming the keys) a drag whose step count is below
// one or above kMaxSteps, or whose samples are too few for any statistics:
// checked before a bed is poured or anything is written.
void check_run_length(const config::Config& c, const TimeStep& ts);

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

// The scene a configuration describes: the bed to pour and where the intruder goes.
scene::BedParams bed_params(const config::Config& c);
scene::Placement placement(const config::Config& c);

// Pours and settles a bed for this configuration; returns it as a checkpoint
// (meta.kind = "bed", with the intruder, the free surface and the achieved depth).
io::Checkpoint prepare_bed(const config::Config& c, bool quiet);
// The bed a run uses: the given file, else the cache (by a hash of the
// bed-defining keys), else a freshly prepared one (saved to the cache).
io::Checkpoint obtain_bed(const config::Config& c, const RunOptions& opt, std::string& origin);
// When the bed's metadata says it did not settle: a warning if
// bed.allow_unsettled, else the bed is written beside bed_file as
// <name>.unsettled.ckpt for inspection and SimulationError names it: an
// unsettled bed is not a bed to drag through.
void require_settled(const io::Checkpoint& bed, const config::Config& c, const std::filesystem::path& bed_file);

// A LAMMPS data file imported as a bed checkpoint.
io::Checkpoint import_bed(const std::filesystem::path& data, const scene::TypeRoles& roles, bool quiet);

// The engine parameters a configuration asks for, with this dt and box width.
engine::EngineParams engine_params(const config::Config& c, double dt, double width);
// An engine that continues a checkpoint exactly (see Engine::resume).
std::unique_ptr<engine::Engine> engine_from(io::Checkpoint ck, const engine::EngineParams& p);

// Runs the drag and writes the run directory; returns the summary.
nlohmann::json run_drag(const config::Config& c, const RunOptions& opt);

// The key under which a bed is cached: a hash of every key that shapes the bed.
std::string bed_key(const config::Config& c);

}  // namespace dragdem::run

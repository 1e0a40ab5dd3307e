#pragma once
// The few functions of the run layer the engine bindings need, under one
// name whichever shape src/run/ has: while src/run is being split (bed.hpp,
// engine_setup.hpp, config/time_step.hpp), this builds against both the old
// drag_run.hpp and the new headers. Once the split is in, the first branch is
// all that is needed.
#include <algorithm>
#include <filesystem>
#include <optional>
#include <string>

#if __has_include("run/engine_setup.hpp")
#include "config/time_step.hpp"
#include "run/bed.hpp"
#include "run/engine_setup.hpp"
#define DRAGDEM_RUN_SPLIT 1
#else
#include "run/drag_run.hpp"
#define DRAGDEM_RUN_SPLIT 0
#endif

namespace dragdem::python::api {

// The time step a drag of this configuration uses (as run_drag chooses it).
inline double drag_dt(const config::Config& c) {
#if DRAGDEM_RUN_SPLIT
  return config::choose_time_step(c, c.intruder.velocity + c.time.impact_margin).dt;
#else
  return run::choose_time_step(c, c.intruder.velocity + c.time.impact_margin).dt;
#endif
}

// The bed a run of this configuration starts from: the file, else the cache,
// else a freshly poured one; origin says which.
inline io::Checkpoint obtain_bed(const config::Config& c, const std::optional<std::filesystem::path>& file,
                                 bool quiet, std::string& origin) {
#if DRAGDEM_RUN_SPLIT
  return run::obtain_bed(c, file, quiet, origin);
#else
  run::RunOptions o;
  o.bed = file;
  o.quiet = quiet;
  return run::obtain_bed(c, o, origin);
#endif
}

// The guard above the bed a drag run sets (room for grains thrown up).
inline double ceiling_for(const Particles& ps, double v, double g) {
#if DRAGDEM_RUN_SPLIT
  return run::ceiling_for(ps, v, g);
#else
  double top = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) top = std::max(top, ps.y[i] + ps.radius[i]);
  return top + 100 + (g > 0 ? 2 * (v + 1) * (v + 1) / g : 1000);
#endif
}

// The engine's state as a checkpoint, with this metadata.
inline io::Checkpoint checkpoint_of(const engine::Engine& e, nlohmann::json meta) {
#if DRAGDEM_RUN_SPLIT
  return run::checkpoint_of(e, std::move(meta));
#else
  io::Checkpoint ck;
  ck.meta = std::move(meta);
  ck.step = e.step_count();
  ck.dt = e.params().dt;
  ck.box_width = e.params().box_width;
  ck.particles = e.particles();
  ck.x_build = e.x_build();
  ck.y_build = e.y_build();
  ck.motion = e.intruder_motion();
  ck.contacts = e.contacts();
  return ck;
#endif
}

}  // namespace dragdem::python::api

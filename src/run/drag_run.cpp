#include "run/drag_run.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include "analysis/statistics.hpp"
#include "analysis/steady_window.hpp"
#include "config/time_step.hpp"
#include "core/error.hpp"
#include "core/version.hpp"
#include "engine/engine.hpp"
#include "fmt/format.h"
#include "fmt/ranges.h"
#include "io/atomic_file.hpp"
#include "io/lammps_dump.hpp"
#include "io/table.hpp"
#include "body/shapes.hpp"
#include "observe/bed_drift.hpp"
#include "observe/contact_forces.hpp"
#include "observe/field_recorder.hpp"
#include "observe/intruder_probe.hpp"
#include "observe/recorder.hpp"
#include "observe/void_measure.hpp"
#include "run/bed.hpp"
#include "run/engine_setup.hpp"
#include "run/frames.hpp"
#include "run/progress.hpp"
#include "run/run_checks.hpp"
#include "run/run_dir.hpp"
#include "run/run_length.hpp"
#include "run/stop.hpp"

namespace dragdem::run {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kFirstCheckpointSeconds = 30;

// The error reported is the autocorrelation estimate; blocking's is kept beside it.
json estimate_json(const analysis::Estimate& e, const analysis::Estimate& blocked) {
  return {{"mean", e.mean},
          {"stderr", e.std_error},
          {"stderr_uncertainty", e.std_error_uncertainty},
          {"tau_int_points", e.tau_int},
          {"effective_samples", e.effective_samples},
          {"reliable", e.reliable},
          {"points", e.samples},
          {"stderr_blocking", blocked.std_error},
          {"block_points", blocked.block_size},
          {"plateau", blocked.plateau_found}};
}

void write_dump(io::DumpWriter& w, const engine::Engine& e) {
  const Particles& ps = e.particles();
  std::vector<std::int64_t> ids(ps.size());
  std::vector<int> types(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ids[i] = ps.id[i] + 1;
    types[i] = static_cast<int>(ps.role[i]) + 1;
  }
  double ylo = 0, yhi = top_of(ps);
  io::DumpFrame f{e.step_count(), 0.0, e.params().box_width, ylo, yhi, ids, types, ps.x, ps.y, ps.vx, ps.vy,
                  ps.radius, ps.omega, ps.fx, ps.fy};
  w.write(f);
}

// Everything one drag run holds while it runs.
struct Drag {
  config::Config c;
  fs::path dir;
  config::TimeStep ts;
  std::unique_ptr<engine::Engine> e;
  std::unique_ptr<observe::IntruderProbe> probe;
  observe::Recorder rec;
  std::unique_ptr<observe::FieldRecorder> fields;  // [fields] every > 0
  std::unique_ptr<io::DumpWriter> dump;
  std::unique_ptr<VtkFrames> vtk;
  std::unique_ptr<ContactsDump> contacts;
  // Frames each file had at the checkpoint a resumed run starts from.
  std::size_t dump_frames_before = 0, vtk_frames_before = 0, contact_frames_before = 0;
  json meta;  // carried into every checkpoint of the run
  std::string origin;
  std::int64_t step0 = 0, total_steps = 0;  // total_steps: the maximum travel's
  RunLength length;                         // when to check the errors, and against what
  std::int64_t checks = 0;                  // error checks made (this invocation and before)
  int checkpoints = 0;                      // periodic checkpoints written by this invocation
  std::size_t grains = 0;
  int resumes = 0;                          // times this run was continued from a checkpoint
  double wall_before = 0;                   // drag seconds of the invocations before, up to their last checkpoint
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();  // this invocation's drag start

  double wall_seconds() const {
    return wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  std::int64_t done() const { return e->step_count() - step0; }
  fs::path series_path() const {
    return dir / (c.output.gzip == config::Gzip::Yes || (c.output.gzip == config::Gzip::Auto && total_steps / ts.steps_per_sample > 200000)
                      ? "series.csv.gz"
                      : "series.csv");
  }
  void save(const fs::path& file) {
    rec.series->flush();
    if (dump) dump->flush();
    if (contacts) contacts->flush();
    meta["run_state"] = {{"step0", step0}, {"total_steps", total_steps}, {"config", config::to_toml(c)},
                         {"recorder", rec.state()}, {"dump_frames", dump ? dump->frames_written() : 0},
                         {"vtk_frames", vtk ? vtk->frames() : 0}, {"contact_frames", contacts ? contacts->frames() : 0},
                         {"checks", checks}, {"wall_seconds", wall_seconds()}, {"resumes", resumes}};
    if (fields) meta["run_state"]["fields"] = fields->state();
    io::write_checkpoint(file, checkpoint_of(*e, meta));
  }
};

const std::vector<std::string> kSeriesColumns{"t", "x", "F_D", "F_L", "torque", "N"};

// The fields' recorder a configuration asks for ([fields] every > 0), its
// blocks spread over the `expected` samples of the maximum travel (0: restored later).
std::unique_ptr<observe::FieldRecorder> field_recorder(const config::Config& c, std::int64_t expected) {
  const auto& f = c.fields;
  if (f.every <= 0) return nullptr;
  auto r = std::make_unique<observe::FieldRecorder>();
  r->grid = {f.x_min, f.x_max, f.y_min, f.y_max, f.spacing,
             f.kernel == config::FieldKernel::Gaussian ? observe::CgKernel::Gaussian : observe::CgKernel::Lucy, f.width};
  observe::validate(r->grid, fmt::format("{}: [fields]", c.source));
  r->every = f.every;
  r->block_samples = std::max<std::int64_t>(1, expected / f.blocks + 1);
  return r;
}

// A frame file of a resumed run keeps the frames its checkpoint had seen:
// they are written to a new file beside it, which replaces it whole.
template <class Writer>
std::unique_ptr<Writer> reopen_frames(const fs::path& file, std::size_t keep) {
  if (keep == 0) return std::make_unique<Writer>(file);
  const std::string kept = io::first_frames(io::read_text_file(file), keep, file);
  auto w = std::make_unique<Writer>(file.parent_path() / (".resume-" + file.filename().string()));
  w->write_raw(kept, keep);
  w->rename_to(file);
  return w;
}

void open_outputs(Drag& d, std::int64_t keep_rows) {
  // On resume the series keeps exactly the rows the checkpoint had seen:
  // rows written after it are dropped and will be written again, identically.
  std::optional<io::Table> old;
  if (keep_rows > 0) old = io::read_table(d.series_path());
  if (old && static_cast<std::int64_t>(old->rows()) < keep_rows)
    throw Error(fmt::format("{}: has {} rows but the checkpoint saw {}: the outputs do not belong to this checkpoint",
                            d.series_path().string(), old->rows(), keep_rows));
  const bool gz = io::has_gz_extension(d.series_path());
  if (!old) {
    d.rec.series = std::make_unique<io::TableWriter>(d.series_path(), kSeriesColumns, gz, 10);
  } else {
    // The kept rows go to a new file beside the old one, which replaces it
    // only once they are all written: a resume that fails here (disk full, a
    // file size limit, no permission) leaves the series as it was, and the
    // run can be resumed again.
    const fs::path tmp = d.dir / (".resume-" + d.series_path().filename().string());
    try {
      auto w = std::make_unique<io::TableWriter>(tmp, kSeriesColumns, gz, 10);
      for (std::int64_t r = 0; r < keep_rows; ++r) {
        std::vector<double> row;
        for (const auto& col : old->data) row.push_back(col[static_cast<std::size_t>(r)]);
        w->row(row);
      }
      w->rename_to(d.series_path());
      d.rec.series = std::move(w);
    } catch (const Error& e) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw Error(fmt::format("{}: cannot rewrite its first {} rows for the resume ({}); the checkpoint and the "
                              "outputs are unchanged",
                              d.series_path().string(), keep_rows, e.what()));
    }
  }
  const auto& out = d.c.output;
  if (out.dump_every > 0) d.dump = reopen_frames<io::DumpWriter>(d.dir / "dump.lammpstrj", d.dump_frames_before);
  if (out.contacts_every > 0)
    d.contacts = reopen_frames<ContactsDump>(d.dir / "contacts.dump", d.contact_frames_before);
  if (out.vtk_every > 0) d.vtk = std::make_unique<VtkFrames>(d.dir, out.vtk_every, d.ts.dt, d.vtk_frames_before);
}

Drag start_fresh(config::Config c, const RunOptions& opt) {
  Drag d;
  d.dir = c.run.output;
  auto bed = obtain_bed(c, opt.bed, opt.quiet, d.origin);
  const auto intruder = usable_intruder(bed, d.origin);
  if (!bed.meta.value("settled", true))
    say(opt.quiet, fmt::format("[run] WARNING: bed '{}' did not settle when it was prepared (kinetic energy per grain "
                               "{:.3g}); the run goes on, and summary.json records bed_settled = false",
                               d.origin, bed.meta.value("ke_per_grain", 0.0)));
  check_bed_matches(intruder, c, d.origin);
  // config.toml records what ran: the bed's own size, not the keys it overrides.
  if (bed.box_width != c.bed.width) {
    say(opt.quiet, fmt::format("[run] note: the bed is {} d wide; bed.width = {} is ignored", bed.box_width, c.bed.width));
    c.bed.width = bed.box_width;
  }
  if (const auto grains = static_cast<int>(bed.particles.count(Role::Grain)); grains != c.bed.grains) {
    say(opt.quiet, fmt::format("[run] note: the bed has {} grains; bed.grains = {} is ignored", grains, c.bed.grains));
    c.bed.grains = grains;
  }
  fs::create_directories(d.dir);
  io::write_file_atomically(d.dir / "config.toml", config::to_toml(c));
  d.c = c;
  d.ts = config::choose_time_step(c, c.intruder.velocity + c.time.impact_margin);
  auto ep = engine_params(c, d.ts.dt, bed.box_width);
  ep.y_ceiling = ceiling_for(bed.particles, c.intruder.velocity, c.time.gravity);
  d.meta = bed.meta;
  d.meta["kind"] = "run";
  d.meta["bed_origin"] = d.origin;
  d.e = engine_from(std::move(bed), ep);
  d.e->set_intruder_velocity(c.intruder.velocity, 0.0);
  d.step0 = d.e->step_count();
  d.total_steps = static_cast<std::int64_t>(std::llround(c.intruder.travel / c.intruder.velocity / d.ts.dt));
  d.probe = std::make_unique<observe::IntruderProbe>(intruder, d.e->particles().size(), c.output.theta_bins);
  d.rec.stats_bin = c.output.stats_bin;
  const std::int64_t expected = d.total_steps / d.ts.steps_per_sample;
  d.rec.chunk_samples = std::max<std::int64_t>(d.rec.stats_bin, (expected / 200 / d.rec.stats_bin + 1) * d.rec.stats_bin);
  d.fields = field_recorder(c, expected);
  d.length = run_length(c.intruder, d.ts.dt, d.ts.steps_per_sample, d.rec.stats_bin);
  open_outputs(d, 0);
  return d;
}

// Why there is nothing to resume, and what to do instead.
std::string nothing_to_resume(const fs::path& dir) {
  if (fs::exists(dir / "final.ckpt"))
    return "it finished (final.ckpt is there): there is nothing to resume";
  if (fs::exists(dir / "config.toml"))
    return fmt::format("the run left no checkpoint: it ended before its first one (written every "
                       "output.checkpoint_every seconds, the first after at most 30 s, or output.checkpoint_steps), "
                       "or it reached its end and could not write final.ckpt (a full disk?), so it cannot be "
                       "continued: start it again with dragdem run {} -o {} --force",
                       (dir / "config.toml").string(), dir.string());
  return "it is not a run directory (no config.toml, no checkpoint.ckpt)";
}

// A resume continues the checkpoint's run exactly and cannot take edits:
// a config.toml changed since is refused, naming the keys (issue 34, defect 13).
void refuse_edited_config(const fs::path& dir, const config::Config& ran) {
  const fs::path file = dir / "config.toml";
  if (!fs::exists(file)) return;
  auto on_disk = config::load_config(file);
  // What does not change the results: where the directory is now, the threads,
  // how often progress is printed (a quiet resume sets it to 0 in its checkpoints).
  on_disk.run.output = ran.run.output;
  on_disk.run.threads = ran.run.threads;
  on_disk.output.progress_every = ran.output.progress_every;
  const auto keys = config::differing_keys(ran, on_disk);
  if (keys.empty()) return;
  throw Error(fmt::format("--resume {}: {} was edited since the run started ({} differ{} from the checkpoint's "
                          "configuration); a resume continues the checkpoint's run exactly and takes no edits: restore "
                          "it, or start a new run with: dragdem run {} -o {} --force",
                          dir.string(), file.string(), fmt::join(keys, ", "), keys.size() == 1 ? "s" : "",
                          file.string(), dir.string()));
}

Drag start_resume(const fs::path& dir, const RunOptions& opt) {
  const fs::path file = dir / "checkpoint.ckpt";
  if (!fs::exists(file))
    throw Error(fmt::format("--resume {}: there is no checkpoint.ckpt in that directory; {}", dir.string(),
                            nothing_to_resume(dir)));
  auto ck = io::read_checkpoint(file);
  // A run killed while writing leaves its temporary file behind; no one
  // else will remove it.
  for (const auto& name : io::remove_stale_temporaries(dir))
    say(opt.quiet, fmt::format("[run] removed {}, left by an interrupted write", (dir / name).string()));
  if (ck.meta.value("kind", "") != "run" || !ck.meta.contains("run_state"))
    throw Error(fmt::format("{}: not a checkpoint of a drag run", file.string()));
  Drag d;
  d.dir = dir;
  const json rs = ck.meta.at("run_state");
  d.c = config::parse_config(rs.at("config").get<std::string>(), file.string() + " (its configuration)");
  refuse_edited_config(dir, d.c);
  d.c.run.output = dir.string();
  if (opt.quiet) d.c.output.progress_every = 0;
  d.origin = ck.meta.value("bed_origin", std::string("?"));
  d.ts = config::choose_time_step(d.c, d.c.intruder.velocity + d.c.time.impact_margin);
  if (d.ts.dt != ck.dt) throw Error(fmt::format("{}: the checkpoint's dt {} differs from its configuration's {}", file.string(), ck.dt, d.ts.dt));
  const auto intruder = usable_intruder(ck, file.string());
  auto ep = engine_params(d.c, d.ts.dt, ck.box_width);
  ep.y_ceiling = ceiling_for(ck.particles, d.c.intruder.velocity, d.c.time.gravity);
  d.meta = ck.meta;
  d.step0 = rs.at("step0");
  d.total_steps = rs.at("total_steps");
  d.e = engine_from(std::move(ck), ep);
  d.probe = std::make_unique<observe::IntruderProbe>(intruder, d.e->particles().size(), d.c.output.theta_bins);
  d.rec.restore(rs.at("recorder"));
  d.fields = field_recorder(d.c, 0);
  if (d.fields) d.fields->restore(rs.at("fields"));
  d.length = run_length(d.c.intruder, d.ts.dt, d.ts.steps_per_sample, d.rec.stats_bin);
  d.checks = rs.value("checks", std::int64_t{0});
  d.dump_frames_before = rs.value("dump_frames", std::size_t{0});
  d.vtk_frames_before = rs.value("vtk_frames", std::size_t{0});
  d.contact_frames_before = rs.value("contact_frames", std::size_t{0});
  d.wall_before = rs.value("wall_seconds", 0.0);
  d.resumes = rs.value("resumes", 0) + 1;
  open_outputs(d, d.rec.samples);
  say(opt.quiet, fmt::format("[run] resuming {} at step {} of {} ({} samples kept)", dir.string(), d.done(),
                             d.total_steps, d.rec.samples));
  return d;
}

// The engine counts every step of its life, the bed's pour and settling
// included; a user wants the drag's own step and time.
std::string drag_failure(const Drag& d, std::string what) {
  if (what.rfind("step ", 0) == 0) {
    const auto colon = what.find(": ");
    if (colon != std::string::npos) what = what.substr(colon + 2);
  }
  return fmt::format("at drag step {} of {} (t = {:.4g} into the drag, x = {:.4g} d travelled; engine step {} with "
                     "the bed's preparation): {}",
                     d.done(), d.total_steps, static_cast<double>(d.done()) * d.ts.dt,
                     static_cast<double>(d.done()) * d.ts.dt * d.c.intruder.velocity, d.e->step_count(), what);
}

bool finished(StopReason r) { return r == StopReason::TargetReached || r == StopReason::MaxTravel; }

// At a check step: whether the errors are small enough to stop now.
bool target_reached(Drag& d, std::int64_t k) {
  const auto& L = d.length;
  if (L.check_steps <= 0 || k % L.check_steps != 0 || k < L.min_steps || k >= d.total_steps) return false;
  ++d.checks;
  const auto w = analysis::steady_window(d.rec.points());
  return w && check(*w, L.target_error).stop;
}

RunProgress run_progress(const Drag& d, const Progress& p) {
  return {d.done(), d.total_steps, static_cast<double>(d.done()) * d.ts.dt * d.c.intruder.velocity, p.elapsed()};
}

StopReason drag_loop(Drag& d, const RunOptions& opt, std::string& failure, double& output_seconds) {
  const auto& c = d.c;
  Progress progress("drag", d.total_steps, d.ts.dt, d.grains, opt.quiet ? 0.0 : c.output.progress_every);
  auto last_ckpt = std::chrono::steady_clock::now();
  double next_callback = 0;
  const std::int64_t first = d.done() + 1;
  try {
    for (std::int64_t k = first; k <= d.total_steps; ++k) {
      d.e->step();
      if (k % d.ts.steps_per_sample == 0) {
        const auto t0 = std::chrono::steady_clock::now();
        const auto chunk = static_cast<std::size_t>(d.rec.samples / d.rec.chunk_samples);
        if (chunk >= d.rec.chunks.size()) d.rec.chunks.emplace_back(c.output.theta_bins);
        auto s = d.probe->measure(*d.e, d.rec.chunks[chunk]);
        s.t = static_cast<double>(k) * d.ts.dt;
        d.rec.add(s);
        if (d.fields && d.fields->due(d.rec.samples - 1)) {
          const Vec2 centre = d.probe->centre(*d.e);
          const double W = d.e->params().box_width;
          const auto near = observe::cg_window(d.fields->grid, d.e->particles(), centre, W);
          d.fields->add(d.rec.samples - 1, d.e->particles(), observe::contact_forces(*d.e, &near), centre, W);
        }
        output_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
      if (target_reached(d, k)) {
        progress.finish(k - first + 1);
        return StopReason::TargetReached;
      }
      if (d.dump && k % c.output.dump_every == 0) write_dump(*d.dump, *d.e);
      if (d.contacts && k % c.output.contacts_every == 0) d.contacts->write(*d.e);
      if (d.vtk && k % c.output.vtk_every == 0) d.vtk->write(*d.e, *d.probe);
      const bool by_steps = c.output.checkpoint_steps > 0 && k % c.output.checkpoint_steps == 0;
      // The first checkpoint comes early, so a run killed in its first minutes can still resume.
      const double every = d.checkpoints == 0 ? std::min(kFirstCheckpointSeconds, c.output.checkpoint_every)
                                              : c.output.checkpoint_every;
      const bool by_time = c.output.checkpoint_every > 0 &&
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - last_ckpt).count() > every;
      if ((by_steps || by_time) && k < d.total_steps) {
        d.save(d.dir / "checkpoint.ckpt");
        ++d.checkpoints;
        last_ckpt = std::chrono::steady_clock::now();
      }
      if (opt.crash_at_step && k == *opt.crash_at_step) throw SimulatedCrash();
      if (stop_requested() || (opt.stop_at_step && k == *opt.stop_at_step)) {
        if (k < d.total_steps) {
          d.save(d.dir / "checkpoint.ckpt");
          return StopReason::Interrupted;
        }
      }
      progress.update(k - first + 1);
      if (opt.on_progress && k % 64 == 0 && progress.elapsed() >= next_callback) {
        next_callback = progress.elapsed() + opt.callback_every;
        opt.on_progress(run_progress(d, progress));
      }
    }
  } catch (const SimulationError& err) {
    failure = drag_failure(d, err.what());
    return StopReason::Failed;
  }
  progress.finish(d.total_steps - first + 1);
  return StopReason::MaxTravel;
}

// The body's nominal outline about its centre, for drawing it over the fields.
json outline_json(const body::ShapeSpec& s) {
  json pts = json::array();
  for (const auto& p : body::outline(s, 2)) pts.push_back({p.x, p.y});
  return pts;
}

// The steady state's fields, written beside the profile, and what summary.json says of them.
json fields_json(const Drag& d, std::int64_t first_sample) {
  const auto f = observe::steady_fields(*d.fields, first_sample, d.c.intruder.velocity);
  observe::write_fields(d.dir, *d.fields, f);
  const auto& g = d.fields->grid;
  const auto& shape = d.probe->intruder().shape;
  return {{"files", {"fields.csv", "fields.vti"}}, {"field_samples", f.field_samples}, {"blocks", f.blocks},
          {"void", observe::void_json_or_error(g, f.mean.packing, shape)},
          {"grid", {{"x_min", g.x_min}, {"x_max", g.x_max}, {"y_min", g.y_min}, {"y_max", g.y_max},
                    {"spacing", g.spacing}, {"nx", g.nx()}, {"ny", g.ny()}}},
          {"kernel", g.kernel == observe::CgKernel::Gaussian ? "gaussian" : "lucy"}, {"width", g.width},
          {"outline", outline_json(shape)},
          {"frame", "x, y relative to the intruder's centre; vx, vy in the lab frame, vx_rel, vy_rel relative to the "
                    "intruder; stresses compressive positive"}};
}

json stop_json(const Drag& d, StopReason reason, const std::optional<analysis::SteadyWindow>& w) {
  const auto& in = d.c.intruder;
  json j = {{"reason", to_string(reason)}, {"travel", static_cast<double>(d.done()) * d.ts.dt * in.velocity},
            {"max_travel", in.travel}, {"target_error", in.target_error}, {"checks", d.checks}};
  if (in.target_error > 0) {
    j["min_travel"] = in.min_travel;
    j["check_travel"] = static_cast<double>(d.length.check_steps) * d.ts.dt * in.velocity;
  }
  if (w) {
    j["rel_error_F_D"] = relative_error(w->drag);
    j["rel_error_N"] = relative_error(w->contacts);
  }
  return j;
}

// The grains above and below the intruder at the end of the run, in units of
// its speed: where the overburden is carried, the box is too narrow for this drag.
json bed_drift_json(Drag& d) {
  const double v = d.c.intruder.velocity;
  const auto b = observe::measure_bed_drift(d.e->particles(), d.probe->centre(*d.e).y);
  return {{"overburden_vx_over_v", b.over_vx / v}, {"base_vx_over_v", b.base_vx / v},
          {"overburden_grains", b.over}, {"base_grains", b.base},
          {"carried", b.over_vx / v > observe::kCarriedShare},
          {"method", fmt::format("mean x-velocity at the end of the run of the grains more than {} d above the "
                                 "intruder's centre (overburden) and of those between y = {} and {} d below it (base); "
                                 "carried: the overburden moves at more than {} of the intruder's speed",
                                 observe::kOverburdenClear, observe::kBaseAboveWall, observe::kOverburdenClear,
                                 observe::kCarriedShare)}};
}

json summarize(Drag& d, StopReason outcome, const std::string& failure, double wall, std::int64_t steps_run,
               double output_seconds) {
  const auto& c = d.c;
  const auto& rec = d.rec;
  const auto& ts = d.ts;
  json summary;
  summary["dragdem_version"] = kVersion;
  summary["name"] = c.run.name;
  summary["shape"] = d.probe->intruder().shape.id;
  summary["mu"] = c.material.contact.mu;
  summary["velocity"] = c.intruder.velocity;
  summary["depth"] = d.meta.value("depth", 0.0);
  summary["depth_requested"] = c.intruder.y ? json(nullptr) : json(c.intruder.depth);
  summary["surface_height"] = d.meta.value("surface_height", 0.0);
  summary["bed"] = d.origin;
  summary["bed_settled"] = d.meta.value("settled", true);
  if (d.meta.contains("settle_time")) summary["bed_settle_time"] = d.meta["settle_time"];
  if (d.meta.contains("ke_per_grain")) summary["bed_ke_per_grain"] = d.meta["ke_per_grain"];
  // How the intruder got into its bed (bed.placement): "inserted" beds say which shared bed they were carved from.
  summary["bed_placement"] = d.meta.value("placement", std::string("poured"));
  if (d.meta.contains("base_bed")) summary["bed_base"] = d.meta["base_bed"];
  summary["grains"] = d.grains;
  summary["particles"] = d.e->particles().size();
  summary["dt"] = ts.dt;
  summary["dt_source"] = ts.source;
  summary["inertia"] = integrate::to_string(c.material.inertia);
  summary["steps"] = d.done();
  summary["samples"] = rec.samples;
  summary["sample_interval"] = static_cast<double>(ts.steps_per_sample) * ts.dt;
  summary["stats_bin_samples"] = rec.stats_bin;
  summary["threads"] = omp_get_max_threads();
  // A resumed run: the wall time of all its parts (each up to its last
  // checkpoint), the speed of this part alone.
  summary["wall_seconds"] = d.wall_before + wall;
  summary["resumed"] = d.resumes;
  if (d.resumes > 0) summary["wall_seconds_since_resume"] = wall;
  summary["ns_per_grain_step"] =
      steps_run > 0 ? wall * 1e9 / (static_cast<double>(steps_run) * static_cast<double>(d.grains)) : 0.0;
  const auto& pr = d.e->profile();
  summary["profile_seconds"] = {{"integrate", pr.integrate}, {"neighbor", pr.neighbor}, {"pair", pr.pair},
                                {"gather", pr.gather}, {"output", output_seconds}, {"neighbor_builds", pr.builds}};
  summary["status"] = finished(outcome) ? "ok" : outcome == StopReason::Interrupted ? "interrupted" : "failed";
  if (!failure.empty()) summary["error"] = failure;
  json stats;
  const auto w = analysis::steady_window(rec.points());
  if (w) {
    const std::int64_t first_sample = static_cast<std::int64_t>(w->start) * rec.stats_bin;
    const auto time_of = [&](std::int64_t sample) {
      return static_cast<double>(sample * ts.steps_per_sample) * ts.dt;
    };
    const std::int64_t mser_sample = static_cast<std::int64_t>(w->mser_start) * rec.stats_bin;
    summary["steady_state"] = {{"reached", w->reached}, {"drift_z", w->drift_z}, {"start_sample", first_sample},
                               {"start_time", time_of(first_sample)}, {"mser_start_time", time_of(mser_sample)},
                               {"end_time", time_of(rec.samples)},
                               {"method", "MSER-5 on the drag and a Geweke drift test (|z| <= 3) on what it keeps; where "
                                          "the test fails, the start moves on by tenths of the series, up to half, until "
                                          "it passes (Heidelberger-Welch); means with standard errors from the "
                                          "autocorrelation function (Geyer's initial monotone sequence); "
                                          "stderr_blocking: the block-averaged error, for comparison"}};
    stats["F_D"] = estimate_json(w->drag, w->drag_blocked);
    stats["F_L"] = estimate_json(w->lift, w->lift_blocked);
    stats["N"] = estimate_json(w->contacts, w->contacts_blocked);
    stats["torque"] = estimate_json(w->torque, w->torque_blocked);
    observe::write_profile(d.dir / "profile_theta.csv", rec.chunks, rec.chunk_samples, first_sample, c.output.theta_bins);
    if (d.fields) summary["fields"] = fields_json(d, first_sample);
  } else {
    summary["steady_state"] = {{"reached", false}, {"reason", "fewer than 8 statistics points: run longer"}};
  }
  summary["stop"] = stop_json(d, outcome, w);
  summary["bed_drift"] = bed_drift_json(d);
  summary["means"] = stats;
  return summary;
}

// A write of the run's end (final.ckpt, summary.json): when it fails (a full
// disk), the message says that the drag itself ended and what brings its
// results back, a resume from the last checkpoint, or a run again.
template <class Write>
void keep_the_end(const Drag& d, Write write) {
  try {
    write();
  } catch (const SimulationError&) {
    throw;
  } catch (const Error& e) {
    const fs::path ckpt = d.dir / "checkpoint.ckpt";
    throw Error(fmt::format(
        "{}. The drag reached its end, but its results are not all written: once there is room, {}", e.what(),
        fs::exists(ckpt) ? fmt::format("continue from its last checkpoint with dragdem run --resume {}", d.dir.string())
                         : fmt::format("run it again (it left no checkpoint) with dragdem run {} -o {} --force",
                                       (d.dir / "config.toml").string(), d.dir.string())));
  }
}

}  // namespace

nlohmann::json run_drag(const config::Config& c0, const RunOptions& opt) {
  Drag d;
  // Held to the end: one run writes a directory at a time (issue 34, defect 5).
  std::optional<RunDirLock> lock;
  if (opt.resume) {
    if (opt.output || opt.bed)
      throw Error("run --resume DIR takes its configuration from the checkpoint: give no CONFIG, --set, --bed or -o");
    lock.emplace(*opt.resume);
    d = start_resume(*opt.resume, opt);
  } else {
    config::Config c = c0;
    if (opt.output) c.run.output = opt.output->string();
    if (c.run.output.empty()) c.run.output = (fs::path("runs") / c.run.name).string();
    if (opt.bed) c.bed.file = opt.bed->string();
    check_drag_config(c);
    lock.emplace(c.run.output);
    if (!opt.force) refuse_to_overwrite(c.run.output);
    // --force empties what it replaces: nothing of the old run is read as this one's.
    else if (const int n = clear_run(c.run.output, {c.bed.file}); n > 0)
      say(opt.quiet, fmt::format("[run] --force: removed {} file{} of the run in {}", n, n == 1 ? "" : "s",
                                 c.run.output));
    set_threads(c.run.threads);
    d = start_fresh(c, opt);
  }
  lock->started();
  set_threads(d.c.run.threads);
  d.grains = d.e->particles().count(Role::Grain);
  say(opt.quiet, fmt::format("[run] {}: {} at v = {}, mu = {}, depth h = {:.2f}, travel {} d: {} steps of dt = {:.4g} "
                             "({}); bed: {}",
                             d.c.run.name, d.probe->intruder().shape.id, d.c.intruder.velocity,
                             d.c.material.contact.mu, d.meta.value("depth", 0.0), d.c.intruder.travel, d.total_steps,
                             d.ts.dt, d.ts.source, d.origin));
  if (d.length.target_error > 0)
    say(opt.quiet, fmt::format("[run] the travel is a maximum: the run stops at the first check (every {:.3g} d) after "
                               "{} d where F_D and N are steady with relative errors <= {}",
                               static_cast<double>(d.length.check_steps) * d.ts.dt * d.c.intruder.velocity,
                               d.c.intruder.min_travel, d.c.intruder.target_error));

  const auto t0 = std::chrono::steady_clock::now();
  d.t0 = t0;
  const std::int64_t done_before = d.done();
  std::string failure;
  double output_seconds = 0;
  const StopReason outcome = drag_loop(d, opt, failure, output_seconds);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (opt.on_progress)
    opt.on_progress({d.done(), d.total_steps, static_cast<double>(d.done()) * d.ts.dt * d.c.intruder.velocity, wall});
  d.rec.series->close();
  if (d.dump) d.dump->close();
  if (d.contacts) d.contacts->close();
  auto summary = summarize(d, outcome, failure, wall, d.done() - done_before, output_seconds);
  if (outcome == StopReason::TargetReached)
    say(opt.quiet, fmt::format("[run] target reached after {:.4g} d of {} d: relative errors F_D {:.3g}, N {:.3g}",
                               summary["stop"]["travel"].get<double>(), d.c.intruder.travel,
                               summary["stop"].value("rel_error_F_D", 0.0), summary["stop"].value("rel_error_N", 0.0)));
  if (summary["bed_drift"]["carried"].get<bool>())
    say(opt.quiet, fmt::format("[run] note: the grains above the intruder move at {:.2f} of its speed at the end: the "
                               "bed is carried along, and the drag is partly the strength of the layer below; a wider "
                               "box (bed.width) holds it (summary.json: bed_drift)",
                               summary["bed_drift"]["overburden_vx_over_v"].get<double>()));
  const auto write_summary = [&] { io::write_file_atomically(d.dir / "summary.json", summary.dump(2) + "\n"); };
  if (finished(outcome)) {
    keep_the_end(d, [&] { d.save(d.dir / "final.ckpt"); });
    fs::remove(d.dir / "checkpoint.ckpt");
    keep_the_end(d, write_summary);
  } else {
    write_summary();
  }
  if (outcome == StopReason::Interrupted)
    throw Interrupted(fmt::format("interrupted at step {} of {}; the state is saved in {}. Resume with:\n  dragdem run "
                                  "--resume {}",
                                  d.done(), d.total_steps, (d.dir / "checkpoint.ckpt").string(), d.dir.string()));
  if (outcome == StopReason::Failed)
    throw SimulationError(failure + fmt::format("\nThe outputs so far are in {}; the last good checkpoint (if any) is "
                                                "{}.",
                                                d.dir.string(), (d.dir / "checkpoint.ckpt").string()));
  return summary;
}

}  // namespace dragdem::run


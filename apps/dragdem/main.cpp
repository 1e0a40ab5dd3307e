// The dragdem command line: prepare a bed, run a drag, import a LAMMPS data
// file. Library errors arrive as exceptions and leave here as a message and
// a non-zero exit code (1: bad input, 2: the simulation failed).
#include <omp.h>

#include <csignal>

#include <filesystem>
#include <optional>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "CLI/CLI.hpp"
#include "config/config.hpp"
#include "core/error.hpp"
#include "fmt/format.h"
#include "fmt/ranges.h"
#include "io/checkpoint.hpp"
#include "campaign/estimate.hpp"
#include "campaign/sweep.hpp"
#include "report/report.hpp"
#include "config/time_step.hpp"
#include "run/bed.hpp"
#include "run/drag_run.hpp"
#include "run/engine_setup.hpp"
#include "run/export_lammps.hpp"
#include "run/stop.hpp"
#include "render/snapshot.hpp"

namespace fs = std::filesystem;
using namespace dragdem;

namespace {

struct Common {
  std::string config;
  std::vector<std::string> sets;
  int threads = -1;
  bool quiet = false;
};

void add_common(CLI::App* app, Common& c) {
  app->add_option("config", c.config, "configuration file (TOML); see examples/demo.toml")->required()->check(CLI::ExistingFile);
  app->add_option("--set", c.sets, "override one key, e.g. --set intruder.velocity=5 (repeatable)");
  app->add_option("-j,--threads", c.threads, "OpenMP threads (default: run.threads, 0 = all cores)")
      ->check(CLI::Range(0, 1024));
  app->add_flag("-q,--quiet", c.quiet, "no progress lines");
}

config::Config load(const Common& c) {
  auto cfg = config::load_config(c.config);
  config::apply_overrides(cfg, c.sets);
  if (c.threads >= 0) cfg.run.threads = c.threads;
  return cfg;
}

void print_summary(const nlohmann::json& s, const std::string& dir) {
  const auto& m = s.at("means");
  const auto& ss = s.at("steady_state");
  fmt::print("\n{} {} at v = {}, mu = {}, depth h = {:.2f}: {} steps, {:.1f} ns per grain-step ({} thread{})\n",
             s.at("name").get<std::string>(), s.at("shape").get<std::string>(), s.at("velocity").get<double>(),
             s.at("mu").get<double>(), s.at("depth").get<double>(), s.at("steps").get<long>(),
             s.at("ns_per_grain_step").get<double>(), s.at("threads").get<int>(), s.at("threads").get<int>() == 1 ? "" : "s");
  if (!m.contains("F_D")) {
    fmt::print("no statistics: {}\n", ss.value("reason", "run too short"));
    return;
  }
  fmt::print("steady state: t = {:.3g} .. {:.3g}{}\n", ss.at("start_time").get<double>(),
             ss.at("end_time").get<double>(),
             ss.at("reached").get<bool>() ? "" : "  (WARNING: not reached; the means below include the transient)");
  auto line = [&](const char* name, const char* key) {
    const auto& e = m.at(key);
    fmt::print("  {:<12} {:>10.4g} ± {:.2g}{}\n", name, e.at("mean").get<double>(), e.at("stderr").get<double>(),
               e.value("reliable", false) ? "" : "  (fewer than 50 effective samples: the error may be underestimated; run longer)");
  };
  line("drag F_D", "F_D");
  line("lift F_L", "F_L");
  line("contacts N", "N");
  fmt::print("(mean ± standard error from the autocorrelation function; forces in rho g d^2)\n");
  fmt::print("outputs in {}/: config.toml, series.csv{}, summary.json, profile_theta.csv, final.ckpt\n", dir,
             fs::exists(fs::path(dir) / "series.csv.gz") ? ".gz" : "");
}

// CLI11 answers a mistyped subcommand with "A subcommand is required".
std::optional<std::string> unknown_subcommand(CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return std::nullopt;
  std::vector<std::string> names;
  for (const auto* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    if (sub->get_name() == argv[1]) return std::nullopt;
    names.push_back(sub->get_name());
  }
  return fmt::format("dragdem: error: unknown subcommand '{}'; the subcommands are {}\nRun with --help for more "
                     "information.\n",
                     argv[1], fmt::join(names, ", "));
}

}  // namespace

int main(int argc, char** argv) {
  // Past a file size limit (ulimit -f) the kernel would kill us with SIGXFSZ,
  // mid-write and without a word; ignored, the write fails with EFBIG and the
  // run stops as on a full disk: a message, exit 1, the last checkpoint intact.
  ::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"dragdem: 2D granular DEM (LAMMPS gran/hertz/history contacts) of a shaped intruder dragged "
               "through a bed of disks"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "dragdem 0.1.0");

  Common run_opts;
  std::string run_bed, run_out, run_resume;
  auto* run = app.add_subcommand("run", "drag an intruder through a bed (pours and settles one when none is given "
                                        "or cached) and write a run directory; Ctrl-C stops it with a checkpoint");
  run->add_option("config", run_opts.config, "configuration file (TOML); see examples/demo.toml")->check(CLI::ExistingFile);
  run->add_option("--set", run_opts.sets, "override one key, e.g. --set intruder.velocity=5 (repeatable)");
  run->add_option("-j,--threads", run_opts.threads, "OpenMP threads (default: run.threads, 0 = all cores)")
      ->check(CLI::Range(0, 1024));
  run->add_flag("-q,--quiet", run_opts.quiet, "no progress lines");
  run->add_option("--resume", run_resume,
                  "continue the interrupted run in this directory from its checkpoint.ckpt, exactly as if it had "
                  "not stopped (no CONFIG needed)")
      ->check(CLI::ExistingDirectory);
  run->add_option("--bed", run_bed, "settled bed checkpoint to start from (overrides bed.file)")->check(CLI::ExistingFile);
  bool run_force = false;
  run->add_flag("--force", run_force, "replace the run already in the output directory (refused without it)");
  run->add_option("-o,--output", run_out, "run directory (overrides run.output; default runs/<run.name>)");

  Common prep_opts;
  std::string prep_out;
  auto* prep = app.add_subcommand("prepare", "pour and settle a bed around the intruder and save it as a checkpoint");
  add_common(prep, prep_opts);
  prep->add_option("-o,--output", prep_out, "bed checkpoint to write (default: the bed cache, bed.cache)");

  std::string imp_file, imp_out;
  std::vector<int> grain_types, wall_types, intruder_types;
  bool imp_quiet = false;
  auto* imp = app.add_subcommand("import", "turn a LAMMPS data file (atom_style sphere, 2D) into a bed checkpoint");
  imp->add_option("data", imp_file, "LAMMPS data file")->required()->check(CLI::ExistingFile);
  imp->add_option("-o,--output", imp_out, "bed checkpoint to write")->required();
  imp->add_option("--grain-types", grain_types, "LAMMPS atom types that are mobile grains")->required();
  imp->add_option("--wall-types", wall_types, "atom types that are fixed wall disks");
  imp->add_option("--intruder-types", intruder_types, "atom types that are the intruder's surface disks")->required();
  imp->add_flag("-q,--quiet", imp_quiet, "no messages");

  std::string sweep_file;
  campaign::SweepOptions sweep_opt;
  auto* sweep = app.add_subcommand("sweep", "run or resume a campaign of drag runs (a grid of shapes, frictions, "
                                            "velocities, depths), its state in an SQLite database");
  sweep->add_option("campaign", sweep_file, "campaign file (TOML); see examples/smoke.toml")->required()->check(CLI::ExistingFile);
  sweep->add_option("-j,--jobs", sweep_opt.jobs, "cases run at once (default: campaign.jobs, else all cores)")
      ->check(CLI::Range(0, 1024));
  sweep->add_flag("-q,--quiet", sweep_opt.quiet, "no progress lines");
  bool sweep_estimate = false;
  campaign::EstimateOptions est_opt;
  sweep->add_flag("--estimate", sweep_estimate,
                  "print what the campaign (what is left of it) will cost, in grain-steps and hours, and run nothing");
  sweep->add_option("--ns-per-grain-step", est_opt.ns_per_grain_step,
                    "speed of one case on one thread for --estimate (default 45, measured on the reference bed)")
      ->check(CLI::PositiveNumber);

  std::string an_db, an_out;
  auto* analyze = app.add_subcommand("analyze", "the paper's tables and fits from a campaign database");
  analyze->add_option("db", an_db, "campaign database (campaign.sqlite)")->required()->check(CLI::ExistingFile);
  analyze->add_option("-o,--output", an_out, "directory for the tables (default: beside the database)");

  std::string pl_db, pl_out;
  auto* plot = app.add_subcommand("plot", "the paper's figures (PNG and PDF) from a campaign database");
  plot->add_option("db", pl_db, "campaign database (campaign.sqlite)")->required()->check(CLI::ExistingFile);
  plot->add_option("-o,--output", pl_out, "directory for the figures (default: beside the database)");

  std::string re_db, re_out;
  report::ReproduceOptions re_opt;
  auto* repro = app.add_subcommand("reproduce", "REPRODUCTION.md: the paper's tables, claims and figures beside the "
                                                "campaign's (run `dragdem plot DB -o DIR/figures` first for the images)");
  repro->add_option("db", re_db, "campaign database (campaign.sqlite)")->required()->check(CLI::ExistingFile);
  repro->add_option("-o,--out", re_out, "directory for REPRODUCTION.md")->required();
  repro->add_option("--figures", re_opt.figures, "where the figures are, relative to --out (default: figures)");
  repro->add_option("--tables", re_opt.tables, "where analyze's tables are written, relative to --out (default: tables)");

  Common exp_opts;
  std::string exp_bed, exp_out;
  std::int64_t exp_steps = -1;
  auto* exp = app.add_subcommand("export-lammps", "write a LAMMPS data file and input script that run the same drag "
                                                  "in LAMMPS (same grains, wall, intruder, contact law, dt, skin)");
  add_common(exp, exp_opts);
  exp->add_option("--bed", exp_bed, "bed checkpoint (default: bed.file, the cache, or a freshly prepared bed)")
      ->check(CLI::ExistingFile);
  exp->add_option("-o,--output", exp_out, "directory for bed.data and in.drag")->required();
  exp->add_option("--steps", exp_steps, "steps of the LAMMPS run (default: the whole travel)");

  Common show_opts;
  auto* show = app.add_subcommand("config", "print the fully resolved configuration (every default filled in)");
  add_common(show, show_opts);

  render::SnapshotRequest snap_req;
  std::string snap_dir, snap_out;
  double snap_window = 0, snap_vmax = 0;
  auto* snap = app.add_subcommand("snapshot", "PNG images of the bed around the intruder, grains coloured by speed "
                                              "(the final state, or dump frames with --time)");
  snap->add_option("run_dir", snap_dir, "run directory written by dragdem run")->required();
  snap->add_option("-o,--out", snap_out, "directory for the images (default: RUN_DIR/snapshots)");
  snap->add_option("--time", snap_req.times,
                   "render the dump frame nearest this time in sqrt(d/g) since the drag started into "
                   "snapshot_t<T>.png (repeatable; needs output.dump_every > 0)");
  auto* snap_window_opt = snap->add_option("--window", snap_window,
                                           "half-width in d of the region around the intruder (default: 30, at "
                                           "most half the box width)");
  snap->add_option("--width", snap_req.options.width_px, "image width in pixels (default 1200)");
  snap->add_flag("--forces", snap_req.options.forces,
                 "draw the force chains over the bed, line width by normal force (the final state only)");
  auto* snap_vmax_opt = snap->add_option("--vmax", snap_vmax,
                                         "speed at the top of the colour scale in sqrt(g d) (default: the "
                                         "intruder speed, else the grains' 99th percentile)");

  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return fmt::format("dragdem: error: {}\nRun with --help for more information.\n", e.what());
  });
  if (const auto unknown = unknown_subcommand(app, argc, argv)) {
    std::fputs(unknown->c_str(), stderr);
    return 1;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0; everything else is bad input.
    const int code = app.exit(e);
    return code == 0 ? 0 : 1;
  }
  try {
    if (*run) {
      run::RunOptions o;
      if (!run_bed.empty()) o.bed = run_bed;
      if (!run_out.empty()) o.output = run_out;
      o.quiet = run_opts.quiet;
      o.force = run_force;
      run::install_stop_handlers();
      config::Config cfg;
      if (!run_resume.empty()) {
        if (!run_opts.config.empty() || !run_opts.sets.empty() || o.bed || o.output)
          throw Error("run --resume DIR takes its configuration from the checkpoint: give no CONFIG, --set, --bed or -o");
        o.resume = run_resume;
      } else {
        if (run_opts.config.empty()) throw Error("run: a configuration file (CONFIG) is required, or --resume DIR");
        cfg = load(run_opts);
      }
      const auto summary = run::run_drag(cfg, o);
      print_summary(summary, o.resume   ? o.resume->string()
                             : o.output ? o.output->string()
                                        : (cfg.run.output.empty() ? (fs::path("runs") / cfg.run.name).string()
                                                                  : cfg.run.output));
    } else if (*prep) {
      const auto cfg = load(prep_opts);
      fs::path out = prep_out.empty() ? fs::path(cfg.bed.cache.empty() ? "." : cfg.bed.cache) /
                                            fmt::format("bed-{}.ckpt", run::bed_key(cfg))
                                      : fs::path(prep_out);
      io::require_writable_directory(out);  // before the pour, which may take minutes
      const auto ck = run::prepare_bed(cfg, prep_opts.quiet);
      run::require_settled(ck, cfg, out);
      io::write_checkpoint(out, ck);
      fmt::print("bed written to {}\n", out.string());
    } else if (*imp) {
      const auto ck = run::import_bed(imp_file, {grain_types, wall_types, intruder_types}, imp_quiet);
      io::write_checkpoint(imp_out, ck);
      fmt::print("bed written to {}\n", imp_out);
    } else if (*exp) {
      const auto cfg = load(exp_opts);
      run::RunOptions o;
      if (!exp_bed.empty()) o.bed = exp_bed;
      o.quiet = exp_opts.quiet;
      std::string origin;
      const auto bed = run::obtain_bed(cfg, o.bed, o.quiet, origin);
      const auto ex = run::export_lammps(cfg, bed, exp_out, exp_steps);
      fmt::print("LAMMPS input written: {} and {} ({} grains, {} wall and {} intruder disks; dt = {:.6g}, {} steps); "
                 "run it with: cd {} && lmp -in {}\n",
                 ex.data.string(), ex.script.string(), ex.grains, ex.wall, ex.intruder, ex.dt, ex.steps, exp_out,
                 ex.script.filename().string());
    } else if (*sweep && sweep_estimate) {
      const auto cp = campaign::load_campaign(sweep_file);
      std::ostringstream os;
      campaign::print_estimate(os, cp, campaign::done_case_dirs(cp.database()), est_opt);
      fmt::print("{}", os.str());
    } else if (*sweep) {
      sweep_opt.program = fs::canonical("/proc/self/exe");
      return campaign::run_sweep(sweep_file, sweep_opt);
    } else if (*analyze) {
      return report::analyze(an_db, an_out.empty() ? fs::path(an_db).parent_path() : fs::path(an_out));
    } else if (*plot) {
      return report::plot(pl_db, pl_out.empty() ? fs::path(pl_db).parent_path() : fs::path(pl_out));
    } else if (*repro) {
      re_opt.db_arg = re_db;
      re_opt.out_arg = re_out;
      return report::reproduce(re_db, re_out, re_opt);
    } else if (*snap) {
      snap_req.run_dir = snap_dir;
      if (!snap_out.empty()) snap_req.out = snap_out;
      if (*snap_window_opt) snap_req.options.window = snap_window;
      if (*snap_vmax_opt) snap_req.options.vmax = snap_vmax;
      for (const auto& w : render::snapshot(snap_req))
        fmt::print("wrote {} ({}x{} px, t = {:.6g}, x = {:.4g} .. {:.4g}, y = {:.4g} .. {:.4g}, vmax = {:.4g})\n",
                   w.png.string(), w.size.width, w.size.height, w.time, w.region.x0, w.region.x1, w.region.y0,
                   w.region.y1, w.vmax);
    } else if (*show) {
      fmt::print("{}", config::to_toml(load(show_opts)));
    }
  } catch (const run::Interrupted& e) {
    // std::fputs, not fmt::print: when stderr cannot be written either (a
    // full disk under a redirected stderr), fmt::print would throw from here
    // and turn the exit code into an abort.
    std::fputs(fmt::format("dragdem: {}\n", e.what()).c_str(), stderr);
    return 130;
  } catch (const SimulationError& e) {
    std::fputs(fmt::format("dragdem: simulation stopped: {}\n", e.what()).c_str(), stderr);
    return 2;
  } catch (const std::exception& e) {
    std::fputs(fmt::format("dragdem: error: {}\n", e.what()).c_str(), stderr);
    return 1;
  }
  return 0;
}

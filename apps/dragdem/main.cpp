// The dragdem command line: run, prepare, import, sweep, analyze, plot,
// reproduce, export-lammps, config and snapshot, each a struct of its options
// (add: declares them to CLI11) and its action (act). Library errors arrive as
// exceptions and leave here as a message and a non-zero exit code (1: bad
// input, 2: the simulation failed, 130: interrupted; sweep, analyze, plot and
// reproduce return their own).
#include <omp.h>

#include <csignal>

#include <filesystem>
#include <optional>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "CLI/CLI.hpp"
#include "config/cli_numbers.hpp"
#include "config/config.hpp"
#include "core/error.hpp"
#include "core/printable.hpp"
#include "core/version.hpp"
#include "fmt/format.h"
#include "fmt/ranges.h"
#include "io/checkpoint.hpp"
#include "io/output_guard.hpp"
#include "campaign/estimate.hpp"
#include "campaign/reuse.hpp"
#include "campaign/slurm.hpp"
#include "campaign/slurm_task.hpp"
#include "campaign/sweep.hpp"
#include "report/fields_maps.hpp"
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

// An option checked by one of config/cli_numbers' parsers before CLI11
// converts it, so its message is theirs (CLI11 puts the option's name in
// front: the parser is given none).
template <class Parse>
CLI::Validator checked_by(Parse parse, const std::string& what) {
  return CLI::Validator(
      [parse](std::string& text) {
        try {
          parse(text);
          return std::string();
        } catch (const Error& e) {
          return std::string(e.what()).substr(1);  // the space after the empty name
        }
      },
      what);
}

CLI::Validator number_in(double lo, double hi) {
  return checked_by([lo, hi](const std::string& t) { config::parse_number_option(t, "", lo, hi); },
                    fmt::format("in [{}, {}]", lo, hi));
}

struct Common {
  std::string config;
  std::vector<std::string> sets;
  std::optional<long long> threads;  // checked by config::set_run_threads, as Python's threads= is
  bool quiet = false;
};

void add_common(CLI::App* app, Common& c) {
  app->add_option("config", c.config, "configuration file (TOML); see examples/demo.toml")->required()->check(CLI::ExistingFile);
  app->add_option("--set", c.sets, "override one key, e.g. --set intruder.velocity=5 (repeatable)");
  app->add_option("-j,--threads", c.threads, "OpenMP threads (default: run.threads, 0 = all cores)");
  app->add_flag("-q,--quiet", c.quiet, "no progress lines");
}

config::Config load(const Common& c) {
  auto cfg = config::load_config(c.config);
  config::apply_overrides(cfg, c.sets);
  if (c.threads) config::set_run_threads(cfg, *c.threads, "-j");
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
                     printable(argv[1], 200), fmt::join(names, ", "));
}

struct RunCommand {
  CLI::App* app = nullptr;
  Common opts;
  std::string bed, out, resume;
  bool force = false;

  void add(CLI::App& parent) {
    app = parent.add_subcommand("run", "drag an intruder through a bed (pours and settles one when none is given "
                                       "or cached) and write a run directory; Ctrl-C stops it with a checkpoint");
    // CONFIG is optional here (--resume needs none), so not add_common.
    app->add_option("config", opts.config, "configuration file (TOML); see examples/demo.toml")->check(CLI::ExistingFile);
    app->add_option("--set", opts.sets, "override one key, e.g. --set intruder.velocity=5 (repeatable)");
    app->add_option("-j,--threads", opts.threads, "OpenMP threads (default: run.threads, 0 = all cores)");
    app->add_flag("-q,--quiet", opts.quiet, "no progress lines");
    app->add_option("--resume", resume,
                    "continue the interrupted run in this directory from its checkpoint.ckpt, exactly as if it had "
                    "not stopped (no CONFIG needed)")
        ->check(CLI::ExistingDirectory);
    app->add_option("--bed", bed, "settled bed checkpoint to start from (overrides bed.file)")->check(CLI::ExistingFile);
    app->add_flag("--force", force, "replace the run already in the output directory (refused without it)");
    app->add_option("-o,--output", out, "run directory (overrides run.output; default runs/<run.name>)");
  }

  int act() const {
    run::RunOptions o;
    if (!bed.empty()) o.bed = bed;
    if (!out.empty()) o.output = out;
    o.quiet = opts.quiet;
    o.force = force;
    run::install_stop_handlers();
    config::Config cfg;
    if (!resume.empty()) {
      if (!opts.config.empty() || !opts.sets.empty() || o.bed || o.output)
        throw Error("run --resume DIR takes its configuration from the checkpoint: give no CONFIG, --set, --bed or -o");
      o.resume = resume;
    } else {
      if (opts.config.empty()) throw Error("run: a configuration file (CONFIG) is required, or --resume DIR");
      cfg = load(opts);
    }
    const auto summary = run::run_drag(cfg, o);
    print_summary(summary, o.resume   ? o.resume->string()
                           : o.output ? o.output->string()
                                      : (cfg.run.output.empty() ? (fs::path("runs") / cfg.run.name).string()
                                                                : cfg.run.output));
    return 0;
  }
};

struct PrepareCommand {
  CLI::App* app = nullptr;
  Common opts;
  std::string out;
  bool force = false, shared = false, no_shared_pour = false;

  void add(CLI::App& parent) {
    app = parent.add_subcommand("prepare", "pour and settle a bed around the intruder and save it as a checkpoint");
    add_common(app, opts);
    app->add_option("-o,--output", out, "bed checkpoint to write (default: the bed cache, bed.cache)");
    app->add_flag("--force", force, "replace the file -o names if it exists (refused without it)");
    auto* sh = app->add_flag("--shared", shared,
                             "bed.placement = \"inserted\": prepare only the shared bed its beds are carved from "
                             "(poured without an intruder), as bed-base-<key>.ckpt in the bed cache; when it is "
                             "there already, nothing is done");
    app->add_flag("--no-shared-pour", no_shared_pour,
                  "bed.placement = \"inserted\": carve from the cached shared bed only, and fail naming it when "
                  "it is missing instead of pouring it (what a Slurm carving task runs after the shared beds' job)")
        ->excludes(sh);
  }

  // --shared: the shared bed goes where the carvings look for it, the cache, never to -o.
  int act_shared(const config::Config& cfg) const {
    if (!out.empty() || force)
      throw Error(fmt::format("prepare --shared: {} given, but the shared bed goes into the bed cache (bed.cache), "
                              "where its carvings look for it, never to a file of its own: give neither -o nor --force",
                              out.empty() ? std::string("--force") : "-o " + out));
    run::PrepareOptions po;
    po.quiet = opts.quiet;
    const auto state = run::prepare_shared_bed(cfg, po);
    const auto file = run::base_bed_file(cfg).string();
    if (state == run::SharedBedState::Cached)
      fmt::print("the shared bed {} (base bed key {}) is in the cache already: nothing to do\n", file,
                 run::base_bed_key(cfg));
    else
      fmt::print("shared bed written to {}\n", file);
    return 0;
  }

  int act() const {
    const auto cfg = load(opts);
    if (shared) return act_shared(cfg);
    fs::path file = out.empty() ? fs::path(cfg.bed.cache.empty() ? "." : cfg.bed.cache) /
                                      fmt::format("bed-{}.ckpt", run::bed_key(cfg))
                                : fs::path(out);
    // The cache's own entry is the cache's to replace; a file the user names is theirs.
    if (!out.empty()) io::check_output(file, {opts.config, cfg.bed.file}, force, "--force");
    io::require_writable_directory(file);  // before the pour, which may take minutes
    run::PrepareOptions po;
    po.quiet = opts.quiet;
    po.pour_file = run::pour_file_of(file);
    po.no_shared_pour = no_shared_pour;
    run::store_bed(run::prepare_bed(cfg, po), cfg, file);
    fmt::print("bed written to {}\n", file.string());
    return 0;
  }
};

struct ImportCommand {
  CLI::App* app = nullptr;
  std::string file, out;
  std::vector<int> grain_types, wall_types, intruder_types;
  bool quiet = false, force = false;

  void add(CLI::App& parent) {
    app = parent.add_subcommand("import", "turn a LAMMPS data file (atom_style sphere, 2D) into a bed checkpoint");
    app->add_option("data", file, "LAMMPS data file")->required()->check(CLI::ExistingFile);
    app->add_option("-o,--output", out, "bed checkpoint to write")->required();
    app->add_option("--grain-types", grain_types, "LAMMPS atom types that are mobile grains")->required();
    app->add_option("--wall-types", wall_types, "atom types that are fixed wall disks");
    app->add_option("--intruder-types", intruder_types, "atom types that are the intruder's surface disks")->required();
    app->add_flag("-q,--quiet", quiet, "no messages");
    app->add_flag("--force", force, "replace the checkpoint -o names if it exists (refused without it)");
  }

  int act() const {
    io::check_output(out, {file}, force, "--force");
    const auto ck = run::import_bed(file, {grain_types, wall_types, intruder_types}, quiet);
    io::write_checkpoint(out, ck);
    fmt::print("bed written to {}\n", out);
    return 0;
  }
};

struct SweepCommand {
  CLI::App* app = nullptr;
  std::string file;
  campaign::SweepOptions opt;
  bool estimate = false;
  campaign::EstimateOptions est_opt;
  bool slurm = false, status = false, collect = false;
  campaign::SlurmOptions slurm_opt;
  std::string run_case;

  void add(CLI::App& parent) {
    app = parent.add_subcommand("sweep", "run or resume a campaign of drag runs (a grid of shapes, frictions, "
                                         "velocities, depths), its state in an SQLite database");
    app->add_option("campaign", file, "campaign file (TOML); see examples/smoke.toml")->required()->check(CLI::ExistingFile);
    app->add_option("-j,--jobs", opt.jobs, "cases run at once (default: campaign.jobs, else all cores)")
        ->check(CLI::Range(0, 1024));
    app->add_flag("-q,--quiet", opt.quiet, "no progress lines");
    app->add_flag("--rerun-unsteady", opt.rerun_unsteady,
                  "run again the done cases that found no steady state (steady = 0), after a change to the "
                  "steady-state rule for example; their old summaries stay in the database's events");
    app->add_flag("--estimate", estimate,
                  "print what the campaign (what is left of it) will cost, in grain-steps and hours, and run nothing");
    app->add_option("--ns-per-grain-step", est_opt.ns_per_grain_step,
                    "speed of one case on one thread for --estimate and --slurm's time limits (default 45, measured "
                    "on the reference bed)")
        ->check(number_in(1e-6, 1e9));
    add_slurm(app);
  }

  void add_slurm(CLI::App* a) {
    const char* g = "Slurm (docs/campaigns.md, On a cluster)";
    a->add_flag("--slurm", slurm, "submit the unfinished and failed cases as Slurm job arrays (one task per case, "
                                  "the beds in a job before them) and print the job ids")->group(g);
    a->add_option("--partition", slurm_opt.partition, "--slurm: sbatch --partition")->group(g);
    a->add_option("--account", slurm_opt.account, "--slurm: sbatch --account")->group(g);
    a->add_option("--time", slurm_opt.time, "--slurm: the longest time limit a task asks for (default 24:00:00); "
                                            "longer cases checkpoint and requeue themselves")
        ->check(checked_by([](const std::string& t) { config::parse_duration_option(t, ""); }, "a Slurm time"))
        ->group(g);
    a->add_option("--cpus-per-task", slurm_opt.cpus_per_task, "--slurm: threads of each case (default: "
                                                               "campaign.threads_per_case)")
        ->check(CLI::Range(1, 1024))->group(g);
    a->add_option("--extra", slurm_opt.extra, "--slurm: more sbatch options, e.g. '--qos=long --mem=4G'")->group(g);
    a->add_option("--margin", slurm_opt.margin, "--slurm: the estimated run times this is the time limit (default 1.5)")
        ->check(number_in(1.0, 100.0))->group(g);
    a->add_option("--signal-before", slurm_opt.signal_before, "--slurm: seconds before the time limit a task is "
                                                               "warned to checkpoint (default: half the limit, at most 600)")
        ->check(CLI::Range(1, 86400))->group(g);
    a->add_option("--max-requeues", slurm_opt.max_requeues, "--slurm: a task requeues itself at most this often "
                                                             "(default 100)")->check(CLI::Range(0, 100000))->group(g);
    a->add_flag("--dry-run", slurm_opt.dry_run, "--slurm: write the scripts, submit nothing")->group(g);
    a->add_flag("--collect", collect, "merge the Slurm tasks' results into the database")->group(g);
    a->add_flag("--status", status, "--collect, then show every case: pending, queued, running, done, failed")->group(g);
    // Run by the array tasks, not by hand.
    a->add_option("--run-case", run_case, "run one case (a Slurm task)")->group("");
  }

  int act() {
    if (opt.rerun_unsteady && (estimate || status || collect || slurm || !run_case.empty()))
      throw Error("sweep: --rerun-unsteady goes with a local sweep only, not with --estimate, --slurm, --collect or "
                  "--status");
    if (estimate) {
      const auto cp = campaign::load_campaign(file);
      std::ostringstream os;
      auto done = campaign::done_case_dirs(cp.database());
      const auto reusable = campaign::find_reusable(cp);
      for (std::size_t i = 0; i < cp.cases.size(); ++i)
        if (reusable[i]) done.push_back(cp.cases[i].dir);  // a sweep takes it, not runs it
      campaign::print_estimate(os, cp, done, est_opt, campaign::measured_pace(cp.database()));
      fmt::print("{}", os.str());
      return 0;
    }
    if (status || collect) return campaign::collect_slurm(file, status);
    opt.program = fs::canonical("/proc/self/exe");
    if (!run_case.empty())
      return campaign::run_slurm_task(campaign::load_campaign(file), run_case, opt.jobs > 0 ? opt.jobs : 1, opt.program);
    if (slurm) {
      slurm_opt.program = opt.program;
      slurm_opt.ns_per_grain_step = est_opt.ns_per_grain_step;
      return campaign::submit_slurm(file, slurm_opt);
    }
    const campaign::SlurmOptions d;
    if (slurm_opt.dry_run || !slurm_opt.partition.empty() || !slurm_opt.account.empty() || !slurm_opt.time.empty() ||
        !slurm_opt.extra.empty() || slurm_opt.cpus_per_task > 0 || slurm_opt.margin != d.margin ||
        slurm_opt.signal_before != d.signal_before || slurm_opt.max_requeues != d.max_requeues)
      throw Error("sweep: --partition, --account, --time, --cpus-per-task, --extra, --margin, --signal-before, "
                  "--max-requeues and --dry-run go with --slurm");
    return campaign::run_sweep(file, opt);
  }
};

// analyze and plot: a database in, a directory out (beside the database by default).
struct DatabaseCommand {
  CLI::App* app = nullptr;
  std::string db, out;
  int (*action)(const fs::path&, const fs::path&) = nullptr;

  void add(CLI::App& parent, const char* name, const char* what, const char* out_what,
           int (*act_with)(const fs::path&, const fs::path&)) {
    action = act_with;
    app = parent.add_subcommand(name, what);
    app->add_option("db", db, "campaign database (campaign.sqlite)")->required()->check(CLI::ExistingFile);
    app->add_option("-o,--output", out, out_what);
  }

  int act() const { return action(db, out.empty() ? fs::path(db).parent_path() : fs::path(out)); }
};

struct ReproduceCommand {
  CLI::App* app = nullptr;
  std::string db, out;
  report::ReproduceOptions opt;

  void add(CLI::App& parent) {
    app = parent.add_subcommand("reproduce", "REPRODUCTION.md: the paper's tables, claims and figures beside the "
                                             "campaign's (run `dragdem plot DB -o DIR/figures` first for the images)");
    app->add_option("db", db, "campaign database (campaign.sqlite)")->required()->check(CLI::ExistingFile);
    app->add_option("-o,--out", out, "directory for REPRODUCTION.md")->required();
    app->add_option("--figures", opt.figures, "where the figures are, relative to --out (default: figures)");
    app->add_option("--tables", opt.tables, "where analyze's tables are written, relative to --out (default: tables)");
    app->add_option("--beside", opt.beside,
                    "another campaign database (e.g. results/quick's): its claim verdicts in a column beside ours")
        ->check(CLI::ExistingFile);
  }

  int act() {
    opt.db_arg = db;
    opt.out_arg = out;
    return report::reproduce(db, out, opt);
  }
};

struct ExportCommand {
  CLI::App* app = nullptr;
  Common opts;
  std::string bed, out;
  std::int64_t steps = -1;
  bool force = false;

  void add(CLI::App& parent) {
    app = parent.add_subcommand("export-lammps", "write a LAMMPS data file and input script that run the same drag "
                                                 "in LAMMPS (same grains, wall, intruder, contact law, dt, skin)");
    add_common(app, opts);
    app->add_option("--bed", bed, "bed checkpoint (default: bed.file, the cache, or a freshly prepared bed)")
        ->check(CLI::ExistingFile);
    app->add_option("-o,--output", out, "directory for bed.data and in.drag")->required();
    app->add_option("--steps", steps, "steps of the LAMMPS run (default: the whole travel)");
    app->add_flag("--force", force, "replace bed.data, bed.mass and in.drag if the directory has them (refused "
                                    "without it)");
  }

  int act() const {
    const auto cfg = load(opts);
    // Refused before a bed is poured, which may take minutes.
    if (cfg.intruder.surface == body::SurfaceKind::Exact)
      throw Error("export-lammps: intruder.surface = \"exact\": LAMMPS's granular pair styles cannot represent an "
                  "exact surface; export a configuration with intruder.surface = \"particles\"");
    for (const char* name : {"bed.data", "bed.mass", "in.drag"})
      io::check_output(fs::path(out) / name, {opts.config, bed, cfg.bed.file}, force, "--force");
    run::RunOptions o;
    if (!bed.empty()) o.bed = bed;
    o.quiet = opts.quiet;
    std::string origin;
    const auto ck = run::obtain_bed(cfg, o.bed, o.quiet, origin);
    const auto ex = run::export_lammps(cfg, ck, out, steps);
    fmt::print("LAMMPS input written: {} and {} ({} grains, {} wall and {} intruder disks; dt = {:.6g}, {} steps); "
               "run it with: cd {} && lmp -in {}\n",
               ex.data.string(), ex.script.string(), ex.grains, ex.wall, ex.intruder, ex.dt, ex.steps, out,
               ex.script.filename().string());
    return 0;
  }
};

struct ConfigCommand {
  CLI::App* app = nullptr;
  Common opts;

  void add(CLI::App& parent) {
    app = parent.add_subcommand("config", "print the fully resolved configuration (every default filled in)");
    add_common(app, opts);
  }

  int act() const {
    fmt::print("{}", config::to_toml(load(opts)));
    return 0;
  }
};

struct SnapshotCommand {
  CLI::App* app = nullptr;
  render::SnapshotRequest req;
  std::string dir, out;
  double window = 0, vmax = 0;
  CLI::Option *window_opt = nullptr, *vmax_opt = nullptr;

  void add(CLI::App& parent) {
    app = parent.add_subcommand("snapshot", "PNG images of the bed around the intruder, grains coloured by speed "
                                            "(the final state, or dump frames with --time)");
    app->add_option("run_dir", dir, "run directory written by dragdem run")->required();
    app->add_option("-o,--out", out, "directory for the images (default: RUN_DIR/snapshots)");
    app->add_option("--time", req.times,
                    "render the dump frame nearest this time in sqrt(d/g) since the drag started into "
                    "snapshot_t<T>.png (repeatable; needs output.dump_every > 0)");
    window_opt = app->add_option("--window", window,
                                 "half-width in d of the region around the intruder (default: 30, at "
                                 "most half the box width)");
    app->add_option("--width", req.options.width_px, "image width in pixels (default 1200)");
    app->add_flag("--forces", req.options.forces,
                  "draw the force chains over the bed, line width by normal force (the final state only)");
    vmax_opt = app->add_option("--vmax", vmax,
                               "speed at the top of the colour scale in sqrt(g d) (default: the "
                               "intruder speed, else the grains' 99th percentile)");
  }

  int act() {
    req.run_dir = dir;
    if (!out.empty()) req.out = out;
    // Only a given option overrides: the defaults depend on the run.
    if (*window_opt) req.options.window = window;
    if (*vmax_opt) req.options.vmax = vmax;
    for (const auto& w : render::snapshot(req))
      fmt::print("wrote {} ({}x{} px, t = {:.6g}, x = {:.4g} .. {:.4g}, y = {:.4g} .. {:.4g}, vmax = {:.4g})\n",
                 w.png.string(), w.size.width, w.size.height, w.time, w.region.x0, w.region.x1, w.region.y0,
                 w.region.y1, w.vmax);
    return 0;
  }
};

// fields: a run's coarse-grained fields as maps, and the void behind its body.
struct FieldsCommand {
  CLI::App* app = nullptr;
  std::vector<std::string> runs;
  std::string out;
  report::FieldsMapsRequest req;
  bool no_maps = false;

  void add(CLI::App& parent) {
    app = parent.add_subcommand("fields", "maps of a run's coarse-grained fields (packing, speed with streamlines, "
                                          "pressure; [fields] every > 0) and the void behind the body (void.csv)");
    app->add_option("run_dirs", runs, "run directories written by dragdem run")->required();
    app->add_option("-o,--out", out, "directory for the maps and void.csv (default: RUN_DIR/fields-maps for one run)");
    app->add_option("--void", req.share, "the void: packing below this share of the bulk packing (default 0.5)")
        ->check(number_in(1e-6, 1 - 1e-6));
    app->add_flag("--no-maps", no_maps, "void.csv only (no matplotlib needed)");
  }

  int act() {
    for (const auto& r : runs) req.runs.emplace_back(r);
    if (out.empty() && runs.size() > 1) throw Error("dragdem fields: several runs need -o DIR for their maps");
    req.out = out.empty() ? fs::path(runs.front()) / "fields-maps" : fs::path(out);
    req.maps = !no_maps;
    for (const auto& f : report::fields_maps(req)) fmt::print("wrote {}\n", f.string());
    return 0;
  }
};

struct Commands {
  RunCommand run;
  PrepareCommand prepare;
  ImportCommand import_bed;
  SweepCommand sweep;
  DatabaseCommand analyze, plot;
  ReproduceCommand reproduce;
  ExportCommand export_lammps;
  ConfigCommand config;
  SnapshotCommand snapshot;
  FieldsCommand fields;

  // In the order --help lists them.
  void add(CLI::App& app) {
    run.add(app);
    prepare.add(app);
    import_bed.add(app);
    sweep.add(app);
    analyze.add(app, "analyze", "the paper's tables and fits from a campaign database",
                "directory for the tables (default: beside the database)", report::analyze);
    plot.add(app, "plot", "the paper's figures (PNG and PDF) from a campaign database",
             "directory for the figures (default: beside the database)", report::plot);
    reproduce.add(app);
    export_lammps.add(app);
    config.add(app);
    snapshot.add(app);
    fields.add(app);
  }

  // The chosen subcommand's action (require_subcommand(1): there is one).
  int act() {
    if (*run.app) return run.act();
    if (*prepare.app) return prepare.act();
    if (*import_bed.app) return import_bed.act();
    if (*sweep.app) return sweep.act();
    if (*analyze.app) return analyze.act();
    if (*plot.app) return plot.act();
    if (*reproduce.app) return reproduce.act();
    if (*export_lammps.app) return export_lammps.act();
    if (*snapshot.app) return snapshot.act();
    if (*fields.app) return fields.act();
    if (*config.app) return config.act();
    return 0;
  }
};

}  // namespace

int main(int argc, char** argv) {
  // Past a file size limit (ulimit -f) the kernel would kill us with SIGXFSZ,
  // mid-write and without a word; ignored, the write fails with EFBIG and the
  // run stops as on a full disk: a message, exit 1, the last checkpoint intact.
  ::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"dragdem: 2D granular DEM (LAMMPS gran/hertz/history contacts) of a shaped intruder dragged "
               "through a bed of disks"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("dragdem ") + kVersion);
  Commands commands;
  commands.add(app);
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return fmt::format("dragdem: error: {}\nRun with --help for more information.\n", printable(e.what()));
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
    return commands.act();
  } catch (const run::Interrupted& e) {
    // std::fputs, not fmt::print: when stderr cannot be written either (a
    // full disk under a redirected stderr), fmt::print would throw from here
    // and turn the exit code into an abort.
    std::fputs(fmt::format("dragdem: {}\n", printable(e.what())).c_str(), stderr);
    return 130;
  } catch (const SimulationError& e) {
    std::fputs(fmt::format("dragdem: simulation stopped: {}\n", printable(e.what())).c_str(), stderr);
    return 2;
  } catch (const std::exception& e) {
    // Messages quote files (a dump's line, a result file's error): shown escaped, never raw.
    std::fputs(fmt::format("dragdem: error: {}\n", printable(e.what())).c_str(), stderr);
    return 1;
  }
}

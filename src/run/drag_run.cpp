#include "run/drag_run.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <span>

#include "analysis/statistics.hpp"
#include "analysis/steady_window.hpp"
#include "body/shapes.hpp"
#include "core/error.hpp"
#include "core/random.hpp"
#include "engine/engine.hpp"
#include "fmt/format.h"
#include "fmt/ranges.h"
#include "io/atomic_file.hpp"
#include "io/lammps_dump.hpp"
#include "io/table.hpp"
#include "observe/intruder_probe.hpp"
#include "run/progress.hpp"
#include "run/run_length.hpp"
#include "run/stop.hpp"

namespace dragdem::run {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

void say(bool quiet, const std::string& s) {
  if (!quiet) fmt::print(stderr, "{}\n", s);
}

body::ShapeSpec shape_of(const config::Config& c) {
  auto s = body::default_shape(c.intruder.shape);
  if (!c.intruder.length_x && !c.intruder.length_y) return s;
  try {
    return body::with_size(s, c.intruder.length_x.value_or(s.length_x), c.intruder.length_y.value_or(s.length_y));
  } catch (const Error& e) {
    throw Error(fmt::format("{}: intruder.length_x / intruder.length_y: {}", c.source, e.what()));
  }
}

double top_of(const Particles& ps) {
  double top = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) top = std::max(top, ps.y[i] + ps.radius[i]);
  return top;
}

// Room above the bed for grains thrown up by a fast intruder.
double ceiling_for(const Particles& ps, double v, double g) {
  return top_of(ps) + 100 + (g > 0 ? 2 * (v + 1) * (v + 1) / g : 1000);
}

io::Checkpoint checkpoint_of(const engine::Engine& e, json meta) {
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
}

void set_threads(int threads) {
  if (threads > 0) omp_set_num_threads(threads);
}

json surface_meta(const Particles& ps, double width, const scene::Intruder& in) {
  const auto s = scene::free_surface(ps, width);
  return {{"surface_height", s.height}, {"bulk_packing", s.bulk_packing}, {"depth", s.height - in.centre.y}};
}

}  // namespace

engine::EngineParams engine_params(const config::Config& c, double dt, double width) {
  engine::EngineParams p;
  p.contact = c.material.contact;
  p.dt = dt;
  p.inertia = c.material.inertia;
  p.gravity = c.time.gravity;
  p.box_width = width;
  p.skin = c.time.skin;
  p.max_overlap_fraction = c.time.max_overlap;
  return p;
}

std::unique_ptr<engine::Engine> engine_from(io::Checkpoint ck, const engine::EngineParams& p) {
  auto e = std::make_unique<engine::Engine>(std::move(ck.particles), p);
  e->set_step_count(ck.step);
  e->set_intruder_motion(ck.motion);
  e->resume(std::move(ck.x_build), std::move(ck.y_build), std::move(ck.contacts));
  return e;
}

double hertz_contact_time(double meff, double reff, double kn, double v) {
  const double xi = std::pow(5.0 * meff * v * v / (4.0 * kn * std::sqrt(reff)), 0.4);
  return 2.943 * xi / v;
}

TimeStep choose_time_step(const config::Config& c, double impact_speed) {
  TimeStep ts;
  ts.impact_speed = impact_speed;
  double dt = c.time.dt;
  {
    const double rho = c.material.density, kn = c.material.contact.kn;
    const double rmin = 0.5 * c.bed.diameter_min, rmax = 0.5 * c.bed.diameter_max;
    const double rs = 0.5 * c.intruder.surface_diameter;
    // The shortest contacts: two of the smallest grains, or the heaviest
    // grain on the (infinitely massive) intruder or wall.
    const double t_gg = hertz_contact_time(0.5 * disc_mass(rmin, rho), 0.5 * rmin, kn, impact_speed);
    const double t_gi = hertz_contact_time(disc_mass(rmax, rho), rmax * rs / (rmax + rs), kn, impact_speed);
    ts.contact_time = std::min(t_gg, t_gi);
  }
  if (dt <= 0) dt = ts.contact_time / c.time.contact_steps;
  // Every key the time step comes from is named, so that a refusal built on
  // it tells the user what to change.
  const std::string keys = c.time.dt > 0 ? "set as time.dt"
                                         : fmt::format("= t_c / {} with the Hertz contact time t_c = {:.4g} at impact "
                                                       "speed {:.3g}, from material.kn, material.density, "
                                                       "bed.diameter_min and bed.diameter_max",
                                                       c.time.contact_steps, ts.contact_time, impact_speed);
  const double per_sample = std::ceil(c.output.sample_interval / dt - 1e-9);
  if (!(per_sample <= kMaxSteps)) {
    // Absurd (check_run_length refuses it), but the cast must not overflow.
    ts.steps_per_sample = static_cast<std::int64_t>(kMaxSteps);
    ts.dt = dt;
  } else {
    ts.steps_per_sample = std::max<std::int64_t>(1, static_cast<std::int64_t>(per_sample));
    ts.dt = c.output.sample_interval / static_cast<double>(ts.steps_per_sample);
  }
  const bool shortened = c.time.dt <= 0 && ts.steps_per_sample == 1 && ts.dt < dt * (1 - 1e-12);
  ts.source = fmt::format("dt = {:.6g} {}{}", dt, keys,
                          shortened ? fmt::format("; shortened to output.sample_interval = {}", c.output.sample_interval)
                                    : "");
  if (c.time.dt > 0 && ts.dt != c.time.dt) {
    // Respect the user's dt; sample at the nearest whole number of steps.
    ts.dt = c.time.dt;
    ts.steps_per_sample = std::max<std::int64_t>(1, std::llround(c.output.sample_interval / c.time.dt));
  }
  return ts;
}

std::string bed_key(const config::Config& c) {
  // Every key that changes the poured bed, and nothing that does not.
  const auto& b = c.bed;
  const auto& m = c.material;
  const auto s = shape_of(c);
  const std::string text = fmt::format(
      "v1|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}", b.width, b.grains,
      b.diameter_min, b.diameter_max, b.wall_diameter, b.packing_fraction, b.pour_spacing, b.settle_ke, b.settle_check,
      b.settle_max_time, m.contact.kn, m.contact.kt, m.contact.gamma_n, m.contact.gamma_t, m.contact.mu,
      m.contact.limit_damping, m.density, integrate::to_string(m.inertia), s.id, s.length_x, s.length_y,
      c.intruder.surface_diameter, c.intruder.depth, c.intruder.y.value_or(-1), c.intruder.x.value_or(-1), c.run.seed,
      c.time.dt, c.time.contact_steps);
  std::uint64_t h = 0;
  for (unsigned char ch : text) h = mix64(h ^ ch);
  return fmt::format("{:016x}", h);
}

scene::BedParams bed_params(const config::Config& c) {
  scene::BedParams bp;
  bp.width = c.bed.width;
  bp.grains = c.bed.grains;
  bp.diameter_min = c.bed.diameter_min;
  bp.diameter_max = c.bed.diameter_max;
  bp.wall_diameter = c.bed.wall_diameter;
  bp.density = c.material.density;
  bp.packing_fraction = c.bed.packing_fraction;
  bp.pour_spacing = c.bed.pour_spacing;
  bp.seed = c.run.seed;
  return bp;
}

scene::Placement placement(const config::Config& c) {
  scene::Placement pl;
  pl.shape = shape_of(c);
  pl.surface_diameter = c.intruder.surface_diameter;
  pl.x = c.intruder.x;
  pl.y = c.intruder.y;
  pl.depth = c.intruder.depth;
  try {
    (void)body::build_surface_disks(pl.shape, pl.surface_diameter);  // refused here, it names its key
  } catch (const Error& e) {
    throw Error(fmt::format("{}: intruder.surface_diameter = {}: {}", c.source, pl.surface_diameter, e.what()));
  }
  return pl;
}

void check_run_length(const config::Config& c, const TimeStep& ts) {
  const auto& in = c.intruder;
  const double steps = in.travel / in.velocity / ts.dt;
  const std::string how = fmt::format("intruder.travel = {} at intruder.velocity = {} with dt = {:.4g} ({})", in.travel,
                                      in.velocity, ts.dt, ts.source);
  if (!(steps >= 1))
    throw Error(fmt::format("{}: {} is {:.3g} steps, less than one: nothing would run", c.source, how, steps));
  if (c.time.dt > 0 && c.time.dt > ts.contact_time / kMinContactSteps)
    throw Error(fmt::format("{}: time.dt = {} is longer than 1/{} of the Hertz contact time t_c = {:.4g} (at impact "
                            "speed {:.3g}): contacts could not be resolved and the run would blow up; use time.dt <= "
                            "{:.3g}, or leave it unset for t_c / time.contact_steps",
                            c.source, c.time.dt, kMinContactSteps, ts.contact_time, ts.impact_speed,
                            ts.contact_time / kMinContactSteps));
  if (steps > kMaxSteps)
    throw Error(fmt::format("{}: {} is {:.3g} steps, more than the {:.0e} a run may take; check time.dt, "
                            "material.density, material.kn and intruder.travel",
                            c.source, how, steps, kMaxSteps));
  if (steps / static_cast<double>(ts.steps_per_sample) < analysis::kMinSteadyPoints * c.output.stats_bin)
    throw Error(fmt::format("{}: output.sample_interval = {} with output.stats_bin = {} gives {:.3g} samples over {}: "
                            "fewer than the {} a steady state needs; shorten output.sample_interval or lengthen the run",
                            c.source, c.output.sample_interval, c.output.stats_bin,
                            std::floor(steps / static_cast<double>(ts.steps_per_sample)), how,
                            analysis::kMinSteadyPoints * c.output.stats_bin));
}

io::Checkpoint prepare_bed(const config::Config& c, bool quiet) {
  set_threads(c.run.threads);
  const auto bp = bed_params(c);
  const auto pl = placement(c);
  auto sc = scene::pour(bp, pl);

  // Grains land on the bed at about the free-fall speed from the top of the pour.
  const double fall = std::max(0.0, top_of(sc.particles) - sc.expected_surface);
  const double impact = std::max(1.0, std::sqrt(2 * c.time.gravity * fall)) + c.time.impact_margin;
  const auto ts = choose_time_step(c, impact);
  if (c.bed.settle_max_time / ts.dt > kMaxSteps)
    throw Error(fmt::format("{}: bed.settle_max_time = {} with dt = {:.4g} ({}) is {:.3g} steps, more than the {:.0e} a "
                            "preparation may take; check time.dt, material.density and material.kn",
                            c.source, c.bed.settle_max_time, ts.dt, ts.source, c.bed.settle_max_time / ts.dt, kMaxSteps));
  auto ep = engine_params(c, ts.dt, c.bed.width);
  ep.y_ceiling = top_of(sc.particles) + 100;
  say(quiet, fmt::format("[prepare] pouring {} grains into a {} d wide box around {} (expected surface y = {:.2f}); {}",
                         c.bed.grains, c.bed.width, pl.shape.id, sc.expected_surface, ts.source));
  engine::Engine e(std::move(sc.particles), ep);
  e.setup();
  scene::SettleParams sp;
  sp.ke_per_grain = c.bed.settle_ke;
  sp.check_interval = c.bed.settle_check;
  sp.max_time = c.bed.settle_max_time;
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0;
  const auto res = scene::settle(e, sp, [&](double t, double ke) {
    const auto now = std::chrono::steady_clock::now();
    if (quiet || c.output.progress_every <= 0 ||
        std::chrono::duration<double>(now - last).count() < c.output.progress_every)
      return;
    last = now;
    say(false, fmt::format("[prepare] settling: t = {:.1f}, kinetic energy per grain {:.3g} (target {:.3g})", t, ke,
                           c.bed.settle_ke));
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json meta = {{"kind", "bed"}, {"intruder", scene::to_json(sc.intruder)}, {"bed_key", bed_key(c)},
               {"settled", res.settled}, {"settle_time", res.time}, {"ke_per_grain", res.ke_per_grain},
               {"grains", c.bed.grains}, {"seed", c.run.seed}, {"expected_surface", sc.expected_surface},
               {"mu", c.material.contact.mu}, {"prepare_wall_seconds", wall}};
  meta.update(surface_meta(e.particles(), c.bed.width, sc.intruder));
  say(quiet, fmt::format("[prepare] {} after t = {:.1f} ({:.0f} s): kinetic energy per grain {:.3g}; free surface at y = "
                         "{:.2f}, bulk packing {:.3f}, intruder depth h = {:.2f} (asked {})",
                         res.settled ? "settled" : "NOT settled (settle_max_time reached)", res.time, wall,
                         res.ke_per_grain, meta["surface_height"].get<double>(), meta["bulk_packing"].get<double>(),
                         meta["depth"].get<double>(), c.intruder.y ? "absolute y" : fmt::format("{}", c.intruder.depth)));
  return checkpoint_of(e, meta);
}

void require_settled(const io::Checkpoint& bed, const config::Config& c, const fs::path& bed_file) {
  if (bed.meta.value("settled", true)) return;
  if (c.bed.allow_unsettled) {
    fmt::print(stderr, "[prepare] WARNING: the bed did not settle within bed.settle_max_time = {} (kinetic energy per "
                       "grain {:.3g}); used anyway, as bed.allow_unsettled = true asks\n",
               c.bed.settle_max_time, bed.meta.value("ke_per_grain", 0.0));
    return;
  }
  // Kept beside where the bed would have gone, never under the usable bed's name.
  fs::path kept = bed_file;
  kept.replace_extension(".unsettled.ckpt");
  if (kept.has_parent_path()) fs::create_directories(kept.parent_path());
  io::write_checkpoint(kept, bed);
  throw SimulationError(fmt::format(
      "the bed did not settle within bed.settle_max_time = {} (kinetic energy per grain {:.3g} after t = {:.4g}; "
      "bed.settle_ke = {:.3g}). It is kept for inspection as {}, not as a usable bed: raise bed.settle_max_time, "
      "bed.settle_ke, or set bed.allow_unsettled = true to use it anyway",
      c.bed.settle_max_time, bed.meta.value("ke_per_grain", 0.0), bed.meta.value("settle_time", 0.0), c.bed.settle_ke,
      kept.string()));
}

io::Checkpoint obtain_bed(const config::Config& c, const RunOptions& opt, std::string& origin) {
  fs::path file = opt.bed ? *opt.bed : fs::path(c.bed.file);
  if (!file.empty()) {
    origin = file.string();
    auto ck = io::read_checkpoint(file);
    if (!ck.meta.contains("intruder"))
      throw Error(fmt::format("bed '{}' has no intruder in its metadata (not a dragdem bed?)", file.string()));
    return ck;
  }
  fs::path cached;
  if (!c.bed.cache.empty()) {
    cached = fs::path(c.bed.cache) / fmt::format("bed-{}.ckpt", bed_key(c));
    if (fs::exists(cached)) {
      origin = cached.string() + " (cached)";
      return io::read_checkpoint(cached);
    }
  }
  if (!cached.empty()) io::require_writable_directory(cached);  // before the pour, which may take minutes
  auto ck = prepare_bed(c, opt.quiet);
  require_settled(ck, c, cached.empty() ? fs::path(fmt::format("bed-{}.ckpt", bed_key(c))) : cached);
  if (!cached.empty()) {
    io::write_checkpoint(cached, ck);
    origin = cached.string() + " (prepared now)";
  } else {
    origin = "prepared now (not cached)";
  }
  return ck;
}

io::Checkpoint import_bed(const fs::path& data, const scene::TypeRoles& roles, bool quiet) {
  const auto d = io::read_lammps_data(data);
  auto sc = scene::from_lammps(d, roles, data.string());
  const double width = d.xhi - d.xlo;
  engine::EngineParams ep;
  ep.box_width = width;
  ep.dt = 1e-4;  // only to build the state; the run chooses its own dt
  ep.y_floor = d.ylo - 1;
  ep.y_ceiling = d.yhi + 1000;
  engine::Engine e(std::move(sc.particles), ep);
  try {
    e.setup();
  } catch (const SimulationError& err) {
    // Particle k of the store is atom k of the file's Atoms section.
    std::vector<std::int64_t> ids;
    for (auto k : err.particles()) ids.push_back(d.atoms.at(k).id);
    const std::string atoms = ids.size() == 2 ? fmt::format("atoms {} and {}", ids[0], ids[1])
                                              : fmt::format("atoms {}", fmt::join(ids, ", "));
    throw Error(fmt::format("{}: {} (LAMMPS ids) overlap by more than {} of the smaller radius; a bed to import must "
                            "be free of such overlaps (is it settled?)",
                            data.string(), atoms, ep.max_overlap_fraction));
  }
  json meta = {{"kind", "bed"}, {"intruder", scene::to_json(sc.intruder)}, {"imported_from", data.string()},
               {"grains", e.particles().count(Role::Grain)}, {"settled", true}};
  meta.update(surface_meta(e.particles(), width, sc.intruder));
  say(quiet, fmt::format("[import] {}: {} grains, {} wall disks, {} intruder disks, box width {}; free surface at y = "
                         "{:.2f}, intruder depth {:.2f}",
                         data.string(), e.particles().count(Role::Grain), e.particles().count(Role::Wall),
                         e.particles().count(Role::Intruder), width, meta["surface_height"].get<double>(),
                         meta["depth"].get<double>()));
  return checkpoint_of(e, meta);
}

namespace {

// The bed's intruder, checked against its particles so that a damaged or
// foreign checkpoint is refused with its name instead of misbehaving later.
scene::Intruder usable_intruder(const io::Checkpoint& bed, const std::string& origin) {
  scene::Intruder in;
  try {
    in = scene::intruder_from_json(bed.meta.at("intruder"));
  } catch (const std::exception& e) {
    throw Error(fmt::format("bed '{}': unreadable intruder metadata ({})", origin, e.what()));
  }
  const Particles& ps = bed.particles;
  if (in.disk_ids.empty() || in.disk_ids.size() != ps.count(Role::Intruder))
    throw Error(fmt::format("bed '{}': its metadata lists {} intruder disks but it holds {}", origin,
                            in.disk_ids.size(), ps.count(Role::Intruder)));
  for (auto id : in.disk_ids)
    if (id >= ps.size() || ps.role[ps.index_of_id(id)] != Role::Intruder)
      throw Error(fmt::format("bed '{}': intruder disk id {} is not an intruder disk of this bed", origin, id));
  if (!(bed.box_width > 0) || !std::isfinite(bed.box_width))
    throw Error(fmt::format("bed '{}': box width = {}: expected a positive finite number", origin, bed.box_width));
  return in;
}

constexpr double kFirstCheckpointSeconds = 30;

// Per-run sampling state: the time series file, the coarse-grained series
// for statistics and the theta histograms in chunks of samples. Everything
// but the file handle goes into run checkpoints, so a resumed run continues
// its statistics exactly.
struct Recorder {
  std::unique_ptr<io::TableWriter> series;
  int stats_bin = 10;
  std::vector<double> drag, lift, contacts, torque;  // one point per stats_bin samples
  std::vector<double> acc = std::vector<double>(4, 0.0);
  int in_bin = 0;
  std::int64_t samples = 0;
  std::int64_t chunk_samples = 1;
  std::vector<observe::ThetaHistogram> chunks;

  analysis::DragSeries points() const { return {drag, lift, contacts, torque}; }

  void add(const observe::Sample& s) {
    series->row({s.t, s.x, s.drag, s.lift, s.torque, static_cast<double>(s.contacts)});
    acc[0] += s.drag;
    acc[1] += s.lift;
    acc[2] += s.contacts;
    acc[3] += s.torque;
    ++samples;
    if (++in_bin == stats_bin) {
      drag.push_back(acc[0] / stats_bin);
      lift.push_back(acc[1] / stats_bin);
      contacts.push_back(acc[2] / stats_bin);
      torque.push_back(acc[3] / stats_bin);
      std::fill(acc.begin(), acc.end(), 0.0);
      in_bin = 0;
    }
  }

  json state() const {
    json ch = json::array();
    for (const auto& h : chunks) ch.push_back({{"drag", h.drag}, {"lift", h.lift}, {"contacts", h.contacts}, {"samples", h.samples}});
    return {{"stats_bin", stats_bin}, {"drag", drag}, {"lift", lift}, {"contacts", contacts}, {"torque", torque},
            {"acc", acc}, {"in_bin", in_bin}, {"samples", samples}, {"chunk_samples", chunk_samples}, {"chunks", ch}};
  }
  void restore(const json& j) {
    stats_bin = j.at("stats_bin");
    drag = j.at("drag").get<std::vector<double>>();
    lift = j.at("lift").get<std::vector<double>>();
    contacts = j.at("contacts").get<std::vector<double>>();
    torque = j.at("torque").get<std::vector<double>>();
    acc = j.at("acc").get<std::vector<double>>();
    in_bin = j.at("in_bin");
    samples = j.at("samples");
    chunk_samples = j.at("chunk_samples");
    chunks.clear();
    for (const auto& h : j.at("chunks")) {
      observe::ThetaHistogram t(static_cast<int>(h.at("drag").size()));
      t.drag = h.at("drag").get<std::vector<double>>();
      t.lift = h.at("lift").get<std::vector<double>>();
      t.contacts = h.at("contacts").get<std::vector<double>>();
      t.samples = h.at("samples");
      chunks.push_back(std::move(t));
    }
  }
};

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

void write_profile(const fs::path& file, const std::vector<observe::ThetaHistogram>& chunks,
                   std::int64_t chunk_samples, std::int64_t first_sample, int bins) {
  observe::ThetaHistogram sum(bins);
  for (std::size_t k = 0; k < chunks.size(); ++k)
    if (static_cast<std::int64_t>(k) * chunk_samples >= first_sample) sum.add(chunks[k]);
  io::TableWriter t(file, {"theta_lo", "theta_hi", "theta", "drag", "lift", "contacts", "drag_fraction"}, false, 10);
  double total = 0;
  for (double d : sum.drag) total += d;
  const double n = static_cast<double>(std::max<std::int64_t>(1, sum.samples));
  for (int b = 0; b < bins; ++b) {
    const double lo = -std::numbers::pi + 2 * std::numbers::pi * b / bins, hi = lo + 2 * std::numbers::pi / bins;
    t.row({lo, hi, 0.5 * (lo + hi), sum.drag[b] / n, sum.lift[b] / n, sum.contacts[b] / n,
           total != 0 ? sum.drag[b] / total : 0.0});
  }
  t.close();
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
  TimeStep ts;
  std::unique_ptr<engine::Engine> e;
  std::unique_ptr<observe::IntruderProbe> probe;
  Recorder rec;
  std::unique_ptr<io::DumpWriter> dump;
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
    return dir / (c.output.gzip == "yes" || (c.output.gzip == "auto" && total_steps / ts.steps_per_sample > 200000)
                      ? "series.csv.gz"
                      : "series.csv");
  }
  void save(const fs::path& file) {
    rec.series->flush();
    if (dump) dump->flush();
    meta["run_state"] = {{"step0", step0}, {"total_steps", total_steps}, {"config", config::to_toml(c)},
                         {"recorder", rec.state()}, {"dump_frames", dump ? dump->frames_written() : 0},
                         {"checks", checks}, {"wall_seconds", wall_seconds()}, {"resumes", resumes}};
    io::write_checkpoint(file, checkpoint_of(*e, meta));
  }
};

const std::vector<std::string> kSeriesColumns{"t", "x", "F_D", "F_L", "torque", "N"};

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
  if (d.c.output.dump_every > 0) d.dump = std::make_unique<io::DumpWriter>(d.dir / "dump.lammpstrj");
}

Drag start_fresh(config::Config c, const RunOptions& opt) {
  Drag d;
  d.dir = c.run.output;
  auto bed = obtain_bed(c, opt, d.origin);
  const auto intruder = usable_intruder(bed, d.origin);
  if (!bed.meta.value("settled", true))
    say(opt.quiet, fmt::format("[run] WARNING: bed '{}' did not settle when it was prepared (kinetic energy per grain "
                               "{:.3g}); the run goes on, and summary.json records bed_settled = false",
                               d.origin, bed.meta.value("ke_per_grain", 0.0)));
  if (intruder.shape.id != "imported" && intruder.shape.id != shape_of(c).id)
    throw Error(fmt::format("bed '{}' was prepared for intruder {}, but intruder.shape = \"{}\"", d.origin,
                            intruder.shape.id, c.intruder.shape));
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
  d.ts = choose_time_step(c, c.intruder.velocity + c.time.impact_margin);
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
  d.length = run_length(c.intruder, d.ts.dt, d.ts.steps_per_sample, d.rec.stats_bin);
  open_outputs(d, 0);
  return d;
}

// A finished or interrupted run is not replaced without --force.
void refuse_to_overwrite(const fs::path& dir) {
  if (fs::exists(dir / "checkpoint.ckpt"))
    throw Error(fmt::format("{} holds an interrupted run (checkpoint.ckpt): continue it with dragdem run --resume {}, "
                            "or pass --force to start again there",
                            dir.string(), dir.string()));
  if (fs::exists(dir / "summary.json") || fs::exists(dir / "final.ckpt"))
    throw Error(fmt::format("{} holds a run already (summary.json, final.ckpt): refusing to replace it; choose another "
                            "-o or run.output, remove it, or pass --force",
                            dir.string()));
}

// Why there is nothing to resume, and what to do instead.
std::string nothing_to_resume(const fs::path& dir) {
  if (fs::exists(dir / "final.ckpt"))
    return "it finished (final.ckpt is there): there is nothing to resume";
  if (fs::exists(dir / "config.toml"))
    return fmt::format("the run was stopped before its first checkpoint (written every output.checkpoint_every "
                       "seconds, the first after at most 30 s, or output.checkpoint_steps), so it cannot be "
                       "continued: start it again with dragdem run {} -o {} --force",
                       (dir / "config.toml").string(), dir.string());
  return "it is not a run directory (no config.toml, no checkpoint.ckpt)";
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
  d.c.run.output = dir.string();
  if (opt.quiet) d.c.output.progress_every = 0;
  d.origin = ck.meta.value("bed_origin", std::string("?"));
  d.ts = choose_time_step(d.c, d.c.intruder.velocity + d.c.time.impact_margin);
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
  d.length = run_length(d.c.intruder, d.ts.dt, d.ts.steps_per_sample, d.rec.stats_bin);
  d.checks = rs.value("checks", std::int64_t{0});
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
        output_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
      if (target_reached(d, k)) {
        progress.finish(k - first + 1);
        return StopReason::TargetReached;
      }
      if (d.dump && k % c.output.dump_every == 0) write_dump(*d.dump, *d.e);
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

json summarize(Drag& d, StopReason outcome, const std::string& failure, double wall, std::int64_t steps_run,
               double output_seconds) {
  const auto& c = d.c;
  const auto& rec = d.rec;
  const auto& ts = d.ts;
  json summary;
  summary["dragdem_version"] = "0.1.0";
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
    summary["steady_state"] = {{"reached", w->reached}, {"drift_z", w->drift_z}, {"start_sample", first_sample},
                               {"start_time", static_cast<double>(first_sample * ts.steps_per_sample) * ts.dt},
                               {"end_time", static_cast<double>(rec.samples * ts.steps_per_sample) * ts.dt},
                               {"method", "MSER-5 on the drag and a Geweke drift test (|z| <= 3) on what it keeps; means "
                                          "with standard errors from the autocorrelation function (Geyer's initial "
                                          "monotone sequence); stderr_blocking: the block-averaged error, for comparison"}};
    stats["F_D"] = estimate_json(w->drag, w->drag_blocked);
    stats["F_L"] = estimate_json(w->lift, w->lift_blocked);
    stats["N"] = estimate_json(w->contacts, w->contacts_blocked);
    stats["torque"] = estimate_json(w->torque, w->torque_blocked);
    write_profile(d.dir / "profile_theta.csv", rec.chunks, rec.chunk_samples, first_sample, c.output.theta_bins);
  } else {
    summary["steady_state"] = {{"reached", false}, {"reason", "fewer than 8 statistics points: run longer"}};
  }
  summary["stop"] = stop_json(d, outcome, w);
  summary["means"] = stats;
  return summary;
}

}  // namespace

nlohmann::json run_drag(const config::Config& c0, const RunOptions& opt) {
  Drag d;
  if (opt.resume) {
    d = start_resume(*opt.resume, opt);
  } else {
    config::Config c = c0;
    if (opt.output) c.run.output = opt.output->string();
    if (c.run.output.empty()) c.run.output = (fs::path("runs") / c.run.name).string();
    if (!(c.intruder.velocity > 0))
      throw Error(fmt::format("{}: intruder.velocity = {}: a drag run needs a velocity > 0", c.source,
                              c.intruder.velocity));
    if (opt.bed) c.bed.file = opt.bed->string();
    if (!opt.force) refuse_to_overwrite(c.run.output);
    check_run_length(c, choose_time_step(c, c.intruder.velocity + c.time.impact_margin));
    set_threads(c.run.threads);
    d = start_fresh(c, opt);
  }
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
  auto summary = summarize(d, outcome, failure, wall, d.done() - done_before, output_seconds);
  if (outcome == StopReason::TargetReached)
    say(opt.quiet, fmt::format("[run] target reached after {:.4g} d of {} d: relative errors F_D {:.3g}, N {:.3g}",
                               summary["stop"]["travel"].get<double>(), d.c.intruder.travel,
                               summary["stop"].value("rel_error_F_D", 0.0), summary["stop"].value("rel_error_N", 0.0)));
  if (finished(outcome)) {
    d.save(d.dir / "final.ckpt");
    fs::remove(d.dir / "checkpoint.ckpt");
  }
  io::write_file_atomically(d.dir / "summary.json", summary.dump(2) + "\n");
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

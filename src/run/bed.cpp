#include "run/bed.hpp"

#include <chrono>
#include <cmath>

#include "core/error.hpp"
#include "core/random.hpp"
#include "config/time_step.hpp"
#include "engine/engine.hpp"
#include "fmt/format.h"
#include "fmt/ranges.h"
#include "io/atomic_file.hpp"
#include "nlohmann/json.hpp"
#include "run/drag_run.hpp"
#include "run/engine_setup.hpp"
#include "run/stop.hpp"

namespace dragdem::run {
namespace fs = std::filesystem;
using nlohmann::json;
using config::choose_time_step;
using config::kMaxSteps;

namespace {

json surface_meta(const Particles& ps, double width, const scene::Intruder& in) {
  const auto s = scene::free_surface(ps, width);
  return {{"surface_height", s.height}, {"bulk_packing", s.bulk_packing}, {"depth", s.height - in.centre.y}};
}

scene::SettleParams settle_params(const config::Config& c) {
  scene::SettleParams sp;
  sp.ke_per_grain = c.bed.settle_ke;
  sp.check_interval = c.bed.settle_check;
  sp.window = c.bed.settle_window;
  sp.max_time = c.bed.settle_max_time;
  return sp;
}

}  // namespace

body::ShapeSpec shape_of(const config::Config& c) {
  auto s = body::default_shape(c.intruder.shape);
  if (!c.intruder.length_x && !c.intruder.length_y) return s;
  try {
    return body::with_size(s, c.intruder.length_x.value_or(s.length_x), c.intruder.length_y.value_or(s.length_y));
  } catch (const Error& e) {
    throw Error(fmt::format("{}: intruder.length_x / intruder.length_y: {}", c.source, e.what()));
  }
}

body::ExactOutline exact_outline_of(const config::Config& c) {
  try {
    return body::ExactOutline::of(shape_of(c), c.intruder.corner_radius, "intruder.corner_radius");
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", c.source, e.what()));
  }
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
  // Exact bodies add their surface, and a settle window itself: the beds poured
  // before either existed keep the keys they always had.
  std::string keyed =
      c.intruder.surface == body::SurfaceKind::Particles
          ? text
          : fmt::format("{}|{}|{}", text, body::surface_name(c.intruder.surface), c.intruder.corner_radius);
  if (b.settle_window > 0) keyed += fmt::format("|window {}", b.settle_window);
  std::uint64_t h = 0;
  for (unsigned char ch : keyed) h = mix64(h ^ ch);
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
  pl.surface = c.intruder.surface;
  pl.corner_radius = c.intruder.corner_radius;
  pl.surface_diameter = c.intruder.surface_diameter;
  pl.x = c.intruder.x;
  pl.y = c.intruder.y;
  pl.depth = c.intruder.depth;
  if (pl.surface == body::SurfaceKind::Exact) {
    (void)exact_outline_of(c);  // refused here, it names its key
    return pl;
  }
  try {
    (void)body::build_surface_disks(pl.shape, pl.surface_diameter);  // refused here, it names its key
  } catch (const Error& e) {
    throw Error(fmt::format("{}: intruder.surface_diameter = {}: {}", c.source, pl.surface_diameter, e.what()));
  }
  return pl;
}

namespace {

// The pour laid out and its engine at step 0, or continued from the pour
// checkpoint `opt.pour_file` when there is one: the layout is laid again (it
// is cheap and deterministic) for the intruder, the time step and the guards,
// and the engine takes the checkpoint's state.
struct Pour {
  scene::Scene scene;
  std::unique_ptr<engine::Engine> engine;
  std::optional<scene::SettleState> resume;  // of a continued settle
  double wall_before = 0;                    // seconds spent by the invocations before
};

Pour start_pour(const config::Config& c, const PrepareOptions& opt) {
  Pour p;
  const auto pl = placement(c);
  p.scene = scene::pour(bed_params(c), pl);
  auto& sc = p.scene;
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
  if (!opt.pour_file.empty() && fs::exists(opt.pour_file)) {
    auto ck = io::read_checkpoint(opt.pour_file);
    if (ck.meta.value("kind", "") != "pour" || ck.meta.value("bed_key", "") != bed_key(c) || ck.dt != ts.dt)
      throw Error(fmt::format("{}: not an interrupted pour of this bed (its kind, bed key or dt differ); remove it to "
                              "pour the bed from the start",
                              opt.pour_file.string()));
    p.resume = scene::SettleState{ck.meta.at("last_height").get<double>(), std::nullopt};
    if (ck.meta.contains("quiet_since")) p.resume->quiet_since = ck.meta.at("quiet_since").get<std::int64_t>();
    p.wall_before = ck.meta.value("prepare_wall_seconds", 0.0);
    say(opt.quiet, fmt::format("[prepare] continuing the interrupted pour {} from t = {:.1f}", opt.pour_file.string(),
                               static_cast<double>(ck.step) * ck.dt));
    p.engine = engine_from(std::move(ck), ep);
    return p;
  }
  say(opt.quiet, fmt::format("[prepare] pouring {} grains into a {} d wide box around {} (expected surface y = {:.2f}); {}",
                             c.bed.grains, c.bed.width, pl.shape.id, sc.expected_surface, ts.source));
  p.engine = std::make_unique<engine::Engine>(std::move(sc.particles), ep);
  p.engine->setup();
  return p;
}

void save_pour(const config::Config& c, const fs::path& file, const engine::Engine& e, const scene::SettleResult& r,
               double wall) {
  json meta = {{"kind", "pour"}, {"bed_key", bed_key(c)}, {"last_height", r.state.last_height},
               {"prepare_wall_seconds", wall}};
  if (r.state.quiet_since) meta["quiet_since"] = *r.state.quiet_since;
  io::write_checkpoint(file, checkpoint_of(e, meta));
}

const char* outcome_text(scene::SettleOutcome o) {
  switch (o) {
    case scene::SettleOutcome::Settled: return "settled";
    case scene::SettleOutcome::TimeUp: return "NOT settled (settle_max_time reached)";
    case scene::SettleOutcome::Stopped: return "stopped";
  }
  return "?";
}

}  // namespace

fs::path pour_file_of(const fs::path& bed_file) {
  fs::path p = bed_file;
  return p.replace_extension(".pour.ckpt");
}

io::Checkpoint prepare_bed(const config::Config& c, const PrepareOptions& opt) {
  set_threads(c.run.threads);
  install_stop_handlers();
  auto pour = start_pour(c, opt);
  engine::Engine& e = *pour.engine;
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds_since = [](auto t) { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count(); };
  auto last_progress = t0, last_save = t0;
  scene::SettleHooks hooks;
  hooks.resume = pour.resume;
  hooks.stop = [&] { return stop_requested() || (opt.stop_at_step && e.step_count() == *opt.stop_at_step); };
  hooks.at_check = [&](const scene::SettleResult& r) {
    if (!opt.pour_file.empty() && c.output.checkpoint_every > 0 && seconds_since(last_save) > c.output.checkpoint_every) {
      save_pour(c, opt.pour_file, e, r, pour.wall_before + seconds_since(t0));
      last_save = std::chrono::steady_clock::now();
    }
    if (opt.quiet || c.output.progress_every <= 0 || seconds_since(last_progress) < c.output.progress_every) return;
    last_progress = std::chrono::steady_clock::now();
    say(false, fmt::format("[prepare] settling: t = {:.1f}, kinetic energy per grain {:.3g} (target {:.3g})", r.time,
                           r.ke_per_grain, c.bed.settle_ke));
  };
  const auto res = scene::settle(e, settle_params(c), hooks);
  const double wall = pour.wall_before + seconds_since(t0);
  if (res.outcome == scene::SettleOutcome::Stopped) {
    if (opt.pour_file.empty()) throw Interrupted(fmt::format("the pour was stopped at t = {:.1f}", res.time));
    save_pour(c, opt.pour_file, e, res, wall);
    throw Interrupted(fmt::format("the pour was stopped at t = {:.1f} and kept as {}: preparing the same bed again "
                                  "continues it",
                                  res.time, opt.pour_file.string()));
  }
  const auto& sc = pour.scene;
  const bool settled = res.outcome == scene::SettleOutcome::Settled;
  json meta = {{"kind", "bed"}, {"intruder", scene::to_json(sc.intruder)}, {"bed_key", bed_key(c)},
               {"settled", settled}, {"settle_time", res.time}, {"ke_per_grain", res.ke_per_grain},
               {"grains", c.bed.grains}, {"seed", c.run.seed}, {"expected_surface", sc.expected_surface},
               {"mu", c.material.contact.mu}, {"prepare_wall_seconds", wall}};
  meta.update(surface_meta(e.particles(), c.bed.width, sc.intruder));
  say(opt.quiet, fmt::format("[prepare] {} after t = {:.1f} ({:.0f} s): kinetic energy per grain {:.3g}; free surface at "
                             "y = {:.2f}, bulk packing {:.3f}, intruder depth h = {:.2f} (asked {})",
                             outcome_text(res.outcome), res.time, wall, res.ke_per_grain,
                             meta["surface_height"].get<double>(), meta["bulk_packing"].get<double>(),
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

void store_bed(const io::Checkpoint& bed, const config::Config& c, const fs::path& file) {
  // The pour checkpoint goes only once the bed (or the unsettled one) is on disk.
  std::error_code ec;
  try {
    require_settled(bed, c, file);
  } catch (const SimulationError&) {
    fs::remove(pour_file_of(file), ec);
    throw;
  }
  io::write_checkpoint(file, bed);
  fs::remove(pour_file_of(file), ec);
}

io::Checkpoint obtain_bed(const config::Config& c, const std::optional<fs::path>& bed, bool quiet, std::string& origin) {
  fs::path file = bed ? *bed : fs::path(c.bed.file);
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
  PrepareOptions po;
  po.quiet = quiet;
  if (!cached.empty()) po.pour_file = pour_file_of(cached);
  auto ck = prepare_bed(c, po);
  if (!cached.empty()) {
    store_bed(ck, c, cached);
    origin = cached.string() + " (prepared now)";
  } else {
    require_settled(ck, c, fs::path(fmt::format("bed-{}.ckpt", bed_key(c))));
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

}  // namespace dragdem::run

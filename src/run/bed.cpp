#include "run/bed.hpp"

#include <chrono>
#include <cmath>

#include "body/geometry.hpp"
#include "core/error.hpp"
#include "core/random.hpp"
#include "config/time_step.hpp"
#include "engine/engine.hpp"
#include "fmt/format.h"
#include "fmt/ranges.h"
#include "io/atomic_file.hpp"
#include "io/file_lock.hpp"
#include "nlohmann/json.hpp"
#include "run/bed_cache.hpp"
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
  sp.damping = c.bed.settle_damping;
  sp.damping_from = c.bed.settle_damping_from;
  sp.damping_until = c.bed.settle_damping_until;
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
  const auto s = shape_of(c);
  // The engine lets a grain overlap the body by up to time.max_overlap of its
  // radius; a body thinner than that on each side lets a grain reach its
  // middle, where the nearest surface flips and the grain is pushed through (a
  // 1e-6 d wide exact S5 was accepted and failed mid-pour, blaming dt).
  const double half =
      body::geom::is_polygon(s.kind) ? body::geom::inradius(s) : 0.5 * std::min(s.length_x, s.length_y);
  const double overlap = c.time.max_overlap * 0.5 * c.bed.diameter_max;
  if (!(half >= overlap))
    throw Error(fmt::format("{}: intruder.length_x / intruder.length_y: the exact {} ({:.4g} x {:.4g}) is {:.3g} d "
                            "thick at its narrowest, under twice the {:.3g} d a grain may overlap it (time.max_overlap "
                            "= {} of the largest grain radius, bed.diameter_max / 2): a grain would reach its middle "
                            "and be pushed through; make it at least {:.3g} d thick",
                            c.source, s.id, s.length_x, s.length_y, 2 * half, overlap, c.time.max_overlap, 2 * overlap));
  try {
    return body::ExactOutline::of(s, c.intruder.corner_radius, "intruder.corner_radius");
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", c.source, e.what()));
  }
}

namespace {

// A damped preparation makes another bed; the beds prepared before damping existed keep their keys.
std::string damping_key(const config::Config& c) {
  if (c.bed.settle_damping <= 0) return "";
  return fmt::format("|damping {} from {} until {}", c.bed.settle_damping, c.bed.settle_damping_from,
                     c.bed.settle_damping_until);
}

// Likewise the damping of a carving's settle: part of the carved bed's key only when set.
std::string insert_damping_key(const config::Config& c) {
  if (c.bed.insert_damping <= 0) return "";
  return fmt::format("|insert damping {} from {} until {}", c.bed.insert_damping, c.bed.insert_damping_from,
                     c.bed.insert_damping_until);
}

std::string hash_key(const std::string& text) {
  std::uint64_t h = 0;
  for (unsigned char ch : text) h = mix64(h ^ ch);
  return fmt::format("{:016x}", h);
}

// The configuration a shared bed is poured with: no intruder's key may shape
// it (the time step's intruder terms included), so every shape and depth
// finds the same bed.
config::Config base_config(const config::Config& c) {
  config::Config b = c;
  b.intruder = config::IntruderSection{};
  b.bed.placement = config::Placement::Poured;
  return b;
}

}  // namespace

std::string base_bed_key(const config::Config& c) {
  // Every key that changes a bed poured without an intruder, and nothing that does not.
  const auto& b = c.bed;
  const auto& m = c.material;
  return hash_key(fmt::format(
      "base v1|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}", b.width, b.grains,
      b.diameter_min, b.diameter_max, b.wall_diameter, b.packing_fraction, b.pour_spacing, b.settle_ke, b.settle_check,
      b.settle_window, b.settle_max_time, m.contact.kn, m.contact.kt, m.contact.gamma_n, m.contact.gamma_t,
      m.contact.mu, m.contact.limit_damping, m.density, integrate::to_string(m.inertia), c.run.seed, c.time.dt,
      c.time.contact_steps, c.time.impact_margin, c.time.gravity, c.output.sample_interval, c.time.skin) + damping_key(c));
}

fs::path base_bed_file(const config::Config& c) {
  return fs::path(c.bed.cache) / fmt::format("bed-base-{}.ckpt", base_bed_key(c));
}

std::string bed_key(const config::Config& c) {
  if (c.bed.placement == config::Placement::Inserted) {
    // The shared bed's key and where and what was carved into it.
    const auto s = shape_of(c);
    return hash_key(fmt::format("inserted v1|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}", base_bed_key(c), s.id, s.length_x,
                                s.length_y, body::surface_name(c.intruder.surface), c.intruder.corner_radius,
                                c.intruder.surface_diameter, c.intruder.depth, c.intruder.y.value_or(-1),
                                c.intruder.x.value_or(-1)) +
                    insert_damping_key(c));
  }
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
  keyed += damping_key(c);
  return hash_key(keyed);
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

// `sc`, the scene to pour (with its intruder or without), laid out again
// for a continued pour; `key` is the bed's key, `what` names it in the log.
Pour start_pour(const config::Config& c, scene::Scene sc, const std::string& key, const std::string& what,
                const PrepareOptions& opt) {
  Pour p;
  p.scene = std::move(sc);
  // Grains land on the bed at about the free-fall speed from the top of the pour.
  const double fall = std::max(0.0, top_of(p.scene.particles) - p.scene.expected_surface);
  const double impact = std::max(1.0, std::sqrt(2 * c.time.gravity * fall)) + c.time.impact_margin;
  const auto ts = choose_time_step(c, impact);
  if (c.bed.settle_max_time / ts.dt > kMaxSteps)
    throw Error(fmt::format("{}: bed.settle_max_time = {} with dt = {:.4g} ({}) is {:.3g} steps, more than the {:.0e} a "
                            "preparation may take; check time.dt, material.density and material.kn",
                            c.source, c.bed.settle_max_time, ts.dt, ts.source, c.bed.settle_max_time / ts.dt, kMaxSteps));
  auto ep = engine_params(c, ts.dt, c.bed.width);
  ep.y_ceiling = top_of(p.scene.particles) + 100;
  std::optional<io::Checkpoint> kept;
  if (!opt.pour_file.empty())
    kept = read_cache_entry(opt.pour_file, "an interrupted pour of this bed", Unusable::SetAside,
                            [&](const io::Checkpoint& ck) {
                              const bool ours = ck.meta.value("kind", "") == "pour" && ck.meta.contains("last_height") &&
                                                ck.meta.value("bed_key", "") == key && ck.dt == ts.dt;
                              return ours ? std::string() : std::string("its kind, bed key or time step differ");
                            });
  if (kept) {
    auto ck = std::move(*kept);
    p.resume = scene::SettleState{ck.meta.at("last_height").get<double>(), std::nullopt};
    if (ck.meta.contains("quiet_since")) p.resume->quiet_since = ck.meta.at("quiet_since").get<std::int64_t>();
    p.wall_before = ck.meta.value("prepare_wall_seconds", 0.0);
    say(opt.quiet, fmt::format("[prepare] continuing the interrupted pour {} from t = {:.1f}", opt.pour_file.string(),
                               static_cast<double>(ck.step) * ck.dt));
    p.engine = engine_from(std::move(ck), ep);
    return p;
  }
  say(opt.quiet, fmt::format("[prepare] pouring {} grains into a {} d wide box {} (expected surface y = {:.2f}); {}",
                             c.bed.grains, c.bed.width, what, p.scene.expected_surface, ts.source));
  p.engine = std::make_unique<engine::Engine>(std::move(p.scene.particles), ep);
  p.engine->setup();
  return p;
}

void save_pour(const std::string& key, const fs::path& file, const engine::Engine& e, const scene::SettleResult& r,
               double wall) {
  json meta = {{"kind", "pour"}, {"bed_key", key}, {"last_height", r.state.last_height},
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

namespace {

struct Settled {
  scene::SettleResult result;
  double wall = 0;  // seconds, the invocations before included
};

// Settles a pour (or a carved bed) to the end, with progress lines and a
// periodic pour checkpoint `opt.pour_file` (none when empty, as for a
// carving, which takes minutes); stopped, it keeps the pour and throws Interrupted.
Settled settle_to_end(const config::Config& c, engine::Engine& e, const std::string& key,
                      const std::optional<scene::SettleState>& resume, double wall_before, const PrepareOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds_since = [](auto t) { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count(); };
  auto last_progress = t0, last_save = t0;
  scene::SettleHooks hooks;
  hooks.resume = resume;
  hooks.stop = [&] { return stop_requested() || (opt.stop_at_step && e.step_count() == *opt.stop_at_step); };
  hooks.at_check = [&](const scene::SettleResult& r) {
    if (!opt.pour_file.empty() && c.output.checkpoint_every > 0 && seconds_since(last_save) > c.output.checkpoint_every) {
      save_pour(key, opt.pour_file, e, r, wall_before + seconds_since(t0));
      last_save = std::chrono::steady_clock::now();
    }
    if (opt.quiet || c.output.progress_every <= 0 || seconds_since(last_progress) < c.output.progress_every) return;
    last_progress = std::chrono::steady_clock::now();
    say(false, fmt::format("[prepare] settling: t = {:.1f}, kinetic energy per grain {:.3g} (target {:.3g})", r.time,
                           r.ke_per_grain, c.bed.settle_ke));
  };
  Settled out{scene::settle(e, settle_params(c), hooks), 0};
  out.wall = wall_before + seconds_since(t0);
  if (out.result.outcome == scene::SettleOutcome::Stopped) {
    if (opt.pour_file.empty()) throw Interrupted(fmt::format("the settle was stopped at t = {:.1f}", out.result.time));
    save_pour(key, opt.pour_file, e, out.result, out.wall);
    throw Interrupted(fmt::format("the pour was stopped at t = {:.1f} and kept as {}: preparing the same bed again "
                                  "continues it",
                                  out.result.time, opt.pour_file.string()));
  }
  return out;
}

json settled_meta(const config::Config& c, const engine::Engine& e, const Settled& s, const std::string& kind,
                  const std::string& key) {
  return {{"kind", kind}, {"bed_key", key}, {"settled", s.result.outcome == scene::SettleOutcome::Settled},
          {"settle_time", s.result.time}, {"ke_per_grain", s.result.ke_per_grain},
          {"grains", e.particles().count(Role::Grain)}, {"seed", c.run.seed}, {"mu", c.material.contact.mu},
          {"prepare_wall_seconds", s.wall}};
}

void report_settled(const config::Config& c, const Settled& s, const json& meta, bool quiet) {
  say(quiet, fmt::format("[prepare] {} after t = {:.1f} ({:.0f} s): kinetic energy per grain {:.3g}; free surface at "
                         "y = {:.2f}, bulk packing {:.3f}{}",
                         outcome_text(s.result.outcome), s.result.time, s.wall, s.result.ke_per_grain,
                         meta["surface_height"].get<double>(), meta["bulk_packing"].get<double>(),
                         meta.contains("depth") ? fmt::format(", intruder depth h = {:.2f} (asked {})",
                                                              meta["depth"].get<double>(),
                                                              c.intruder.y ? "absolute y" : fmt::format("{}", c.intruder.depth))
                                                : std::string()));
}

io::Checkpoint prepare_poured_bed(const config::Config& c, const PrepareOptions& opt) {
  const auto pl = placement(c);
  auto pour = start_pour(c, scene::pour(bed_params(c), pl), bed_key(c), "around " + pl.shape.id, opt);
  engine::Engine& e = *pour.engine;
  const auto s = settle_to_end(c, e, bed_key(c), pour.resume, pour.wall_before, opt);
  const auto& sc = pour.scene;
  json meta = settled_meta(c, e, s, "bed", bed_key(c));
  meta["intruder"] = scene::to_json(sc.intruder);
  meta["grains"] = c.bed.grains;
  meta["expected_surface"] = sc.expected_surface;
  meta.update(surface_meta(e.particles(), c.bed.width, sc.intruder));
  report_settled(c, s, meta, opt.quiet);
  return checkpoint_of(e, meta);
}

io::Checkpoint prepare_base_bed(const config::Config& base, const PrepareOptions& opt) {
  const std::string key = base_bed_key(base);
  auto pour = start_pour(base, scene::pour_without_intruder(bed_params(base)), key,
                         "with no intruder (a shared bed, bed.placement = \"inserted\")", opt);
  engine::Engine& e = *pour.engine;
  const auto s = settle_to_end(base, e, key, pour.resume, pour.wall_before, opt);
  json meta = settled_meta(base, e, s, "base-bed", key);
  meta["expected_surface"] = pour.scene.expected_surface;
  const auto surf = scene::free_surface(e.particles(), base.bed.width);
  meta["surface_height"] = surf.height;
  meta["bulk_packing"] = surf.bulk_packing;
  report_settled(base, s, meta, opt.quiet);
  return checkpoint_of(e, meta);
}

struct SharedBed {
  io::Checkpoint bed;
  SharedBedState state = SharedBedState::Cached;
};

std::string base_bed_problem(const io::Checkpoint& ck) {
  return ck.meta.value("kind", "") == "base-bed" && ck.meta.contains("surface_height")
             ? std::string()
             : std::string("not a bed poured without an intruder");
}

// PrepareOptions::no_shared_pour: the cached shared bed, read without its
// lock (nothing here pours it; an unusable one is left for its pour to set
// aside), or Error naming it and what prepares it.
io::Checkpoint cached_base_bed(const config::Config& c, const fs::path& file, bool quiet) {
  if (!c.bed.cache.empty())
    if (auto ck = read_cache_entry(file, "the cached shared bed", Unusable::Skip, base_bed_problem)) {
      say(quiet, fmt::format("[prepare] the shared bed {} (cached)", file.string()));
      return std::move(*ck);
    }
  throw Error(fmt::format("{}: the shared bed {} (base bed key {}) that bed key {} is carved from is missing or cannot "
                          "be used, and this preparation may not pour it (--no-shared-pour): prepare it first with "
                          "`dragdem prepare --shared {}` (on Slurm: the shared beds job, whose log is in "
                          "<output>/slurm/logs)",
                          c.source, file.string(), base_bed_key(c), bed_key(c), c.source));
}

// The shared bed of an inserted placement: from the cache, else poured (and
// cached) under a lock, so that the beds carved at once from one shared bed
// wait for one pour instead of each pouring it.
SharedBed obtain_base_bed(const config::Config& c, const PrepareOptions& opt) {
  const auto base = base_config(c);
  const bool quiet = opt.quiet;
  const fs::path file = base_bed_file(base);
  if (opt.no_shared_pour) return {cached_base_bed(c, file, quiet), SharedBedState::Cached};
  PrepareOptions po;
  po.quiet = quiet;
  po.stop_at_step = opt.stop_at_step;
  if (c.bed.cache.empty()) {
    auto ck = prepare_base_bed(base, po);
    require_settled(ck, base, file);
    return {std::move(ck), SharedBedState::Poured};
  }
  io::require_writable_directory(file);
  io::FileLock lock(cache_lock_of(file), io::FileLock::Mode::Wait, {}, [&] {
    say(quiet, fmt::format("[prepare] waiting for the shared bed {}: another process is pouring it", file.string()));
  });
  if (auto ck = read_cache_entry(file, "the cached shared bed", Unusable::SetAside, base_bed_problem)) {
    say(quiet, fmt::format("[prepare] the shared bed {} (cached)", file.string()));
    return {std::move(*ck), SharedBedState::Cached};
  }
  po.pour_file = pour_file_of(file);
  auto ck = prepare_base_bed(base, po);
  store_bed(ck, base, file);
  return {std::move(ck), SharedBedState::Poured};
}

// The base's contact histories, for the grains that stayed, under their new ids.
std::vector<neighbor::HistoryCarry::Saved> carried_contacts(const io::Checkpoint& base, const scene::Carved& carved) {
  std::vector<std::uint32_t> new_of_old(base.particles.size(), scene::kNoId);
  for (std::uint32_t k = 0; k < carved.old_id.size(); ++k)
    if (carved.old_id[k] != scene::kNoId) new_of_old[carved.old_id[k]] = k;
  std::vector<neighbor::HistoryCarry::Saved> out;
  for (const auto& s : base.contacts) {
    const auto a = new_of_old[static_cast<std::uint32_t>(s.key >> 32)];
    const auto b = new_of_old[static_cast<std::uint32_t>(s.key & 0xffffffffu)];
    if (a != scene::kNoId && b != scene::kNoId) out.push_back({neighbor::HistoryCarry::key(a, b), s.s});
  }
  return out;
}

// bed.placement = "inserted": the intruder placed into the shared bed at its
// depth below the bed's measured surface, the grains it overlaps removed, and
// the bed settled again around it held still.
io::Checkpoint prepare_inserted_bed(const config::Config& c, const PrepareOptions& opt) {
  // Refused before the shared bed is poured: the place is checked against
  // the predicted surface first, then against the measured one.
  (void)scene::pour(bed_params(c), placement(c));
  const auto base = obtain_base_bed(c, opt).bed;
  if (base.meta.value("kind", "") != "base-bed")
    throw Error(fmt::format("the shared bed for bed key {} is not a bed poured without an intruder", bed_key(c)));
  const double surface = base.meta.at("surface_height").get<double>();
  auto carved = scene::insert_intruder(base.particles, bed_params(c), placement(c), surface);
  // Grains fall at most about a diameter into the gap the carving leaves.
  const double impact = std::max(1.0, std::sqrt(2 * c.time.gravity * c.bed.diameter_max)) + c.time.impact_margin;
  const auto ts = choose_time_step(c, impact);
  auto ep = engine_params(c, ts.dt, c.bed.width);
  ep.y_ceiling = top_of(carved.scene.particles) + 100;
  auto contacts = carried_contacts(base, carved);
  std::vector<double> x = carved.scene.particles.x, y = carved.scene.particles.y;
  engine::Engine e(std::move(carved.scene.particles), ep);
  e.resume(std::move(x), std::move(y), std::move(contacts));
  e.setup();  // the forces of the carved bed, its histories kept
  say(opt.quiet, fmt::format("[prepare] {} placed into the shared bed at depth {} ({} grains removed); settling it "
                             "around the intruder held still; {}",
                             carved.scene.intruder.shape.id, c.intruder.y ? "absolute y" : fmt::format("{}", c.intruder.depth),
                             carved.removed, ts.source));
  PrepareOptions po = opt;
  po.pour_file.clear();  // minutes of settling: a stopped carving starts again from the shared bed
  // The carving's own damping replaces the pour's: the grains above the body
  // sag into the gap and set the whole bed bouncing again (t ~ 50 undamped at h = 105).
  config::Config settle = c;
  settle.bed.settle_damping = c.bed.insert_damping;
  settle.bed.settle_damping_from = c.bed.insert_damping_from;
  settle.bed.settle_damping_until = c.bed.insert_damping_until;
  const auto s = settle_to_end(settle, e, bed_key(c), std::nullopt, 0, po);
  json meta = settled_meta(c, e, s, "bed", bed_key(c));
  meta["intruder"] = scene::to_json(carved.scene.intruder);
  meta["placement"] = "inserted";
  meta["base_bed"] = {{"key", base.meta.value("bed_key", std::string())},
                      {"settle_time", base.meta.value("settle_time", 0.0)},
                      {"surface_height", surface},
                      {"prepare_wall_seconds", base.meta.value("prepare_wall_seconds", 0.0)},
                      {"grains_removed", carved.removed}};
  meta["expected_surface"] = surface;
  meta.update(surface_meta(e.particles(), c.bed.width, carved.scene.intruder));
  report_settled(c, s, meta, opt.quiet);
  return checkpoint_of(e, meta);
}

}  // namespace

io::Checkpoint prepare_bed(const config::Config& c, const PrepareOptions& opt) {
  set_threads(c.run.threads);
  install_stop_handlers();
  if (c.bed.placement == config::Placement::Inserted) return prepare_inserted_bed(c, opt);
  return prepare_poured_bed(c, opt);
}

SharedBedState prepare_shared_bed(const config::Config& c, const PrepareOptions& opt) {
  if (c.bed.placement != config::Placement::Inserted)
    throw Error(fmt::format("{}: bed.placement = \"poured\": only bed.placement = \"inserted\" carves its beds from a "
                            "shared bed (bed-base-<key>.ckpt) that is prepared on its own; prepare this bed without "
                            "--shared",
                            c.source));
  if (c.bed.cache.empty())
    throw Error(fmt::format("{}: bed.cache = \"\": the shared bed bed-base-{}.ckpt is kept in the bed cache, where "
                            "its carvings look for it; set bed.cache to a directory",
                            c.source, base_bed_key(c)));
  set_threads(c.run.threads);
  install_stop_handlers();
  return obtain_base_bed(c, opt).state;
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
  const auto problem = [&](const io::Checkpoint& ck) {
    if (!ck.meta.contains("intruder")) return std::string("it has no intruder in its metadata");
    const std::string key = ck.meta.value("bed_key", bed_key(c));  // beds cached before the key was kept have none
    return key == bed_key(c) ? std::string() : fmt::format("it is the bed of key {}", key);
  };
  if (!c.bed.cache.empty()) {
    cached = fs::path(c.bed.cache) / fmt::format("bed-{}.ckpt", bed_key(c));
    if (auto ck = read_cache_entry(cached, "the cached bed", Unusable::Skip, problem)) {
      origin = cached.string() + " (cached)";
      return std::move(*ck);
    }
  }
  std::optional<io::FileLock> lock;
  if (!cached.empty()) {
    io::require_writable_directory(cached);  // before the pour, which may take minutes
    // One pour of a bed at a time: the runs that need it wait for the first
    // and read what it cached. Under the lock an unusable entry is moved aside.
    lock.emplace(cache_lock_of(cached), io::FileLock::Mode::Wait, std::function<std::string()>{}, [&] {
      say(quiet, fmt::format("[prepare] waiting for the bed {}: another process is pouring it", cached.string()));
    });
    if (auto ck = read_cache_entry(cached, "the cached bed", Unusable::SetAside, problem)) {
      origin = cached.string() + " (cached)";
      return std::move(*ck);
    }
  }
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

#pragma once
// The scene: a periodic box with a bottom wall of fixed disks, a rigid
// intruder of surface disks and a bed of polydisperse grains poured around
// it; settling, the free surface, and conversion from LAMMPS data files.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "body/exact_outline.hpp"
#include "body/shapes.hpp"
#include "core/particles.hpp"
#include "core/vec2.hpp"
#include "engine/engine.hpp"
#include "io/lammps_data.hpp"
#include "nlohmann/json.hpp"

namespace dragdem::scene {

// The intruder as a rigid body: its surface disks (by stable id) and their
// offsets from the centre of mass, which is where theta is measured from.
struct Intruder {
  body::ShapeSpec shape;
  // "particles": disk_ids are the surface disks. "exact": disk_ids holds one anchor disk at the
  // centre (offset 0) and the body is the outline of body::ExactOutline::of(shape, corner_radius).
  body::SurfaceKind surface = body::SurfaceKind::Particles;
  double corner_radius = body::kDefaultCornerRadius;
  double surface_diameter = 1.0;
  Vec2 centre;  // at the start of the current motion (unwrapped x)
  std::vector<std::uint32_t> disk_ids;
  std::vector<Vec2> offsets;
};
nlohmann::json to_json(const Intruder& in);
Intruder intruder_from_json(const nlohmann::json& j);

struct BedParams {
  double width = 40;
  int grains = 1000;
  double diameter_min = 0.9, diameter_max = 1.1;
  double wall_diameter = 1.0;
  double density = 1.0;
  double packing_fraction = 0.82;  // guess for the expected free surface
  double pour_spacing = 1.4;       // vertical lattice spacing of the pour, in d_max
  std::uint64_t seed = 1;
};

struct Placement {
  body::ShapeSpec shape;
  body::SurfaceKind surface = body::SurfaceKind::Particles;
  double corner_radius = body::kDefaultCornerRadius;
  double surface_diameter = 1.0;
  std::optional<double> x;  // default: a quarter of the box width
  std::optional<double> y;  // absolute; default: expected surface - depth
  double depth = 12;
};

struct Scene {
  Particles particles;
  Intruder intruder;
  double expected_surface = 0;
};

// The free surface the pour expects: the wall plus the grains' and the
// intruder's area (none without a shape) spread over the width at bed.packing_fraction.
double predicted_surface(const BedParams& bed, const std::optional<body::ShapeSpec>& shape);

// The bottom wall plus the intruder at its place, plus the grains at random
// non-overlapping positions of a jittered lattice above the wall that skips
// the intruder, at rest, ready to fall.
Scene pour(const BedParams& bed, const Placement& place);
// The same pour with no intruder: the shared bed that intruders are inserted into.
Scene pour_without_intruder(const BedParams& bed);

// Where an intruder starts when intruder.x is not given: a quarter of the way
// along the box, so that it has three quarters of fresh bed ahead of it.
inline double default_start_x(double width) { return 0.25 * width; }

// Adds the intruder's disks at its place (x, else default_start_x; y, else
// sc.expected_surface - depth), after refusing a place that touches the wall,
// lies above sc.expected_surface or does not fit the box (Error naming the key).
void place_intruder(Scene& sc, const BedParams& bed, const Placement& place);

// An intruder placed into a settled bed without one (`bed` as poured by
// pour_without_intruder, its surface measured at `surface`): every grain that
// overlaps the body's nominal outline is removed, the rest keep their state.
// Returns the scene (wall, intruder, kept grains, with new dense ids) and, for
// each new id, the id the disk had in `bed` (kNoId for the intruder's disks),
// so that contact histories can follow the grains.
inline constexpr std::uint32_t kNoId = 0xffffffffu;
struct Carved {
  Scene scene;
  std::vector<std::uint32_t> old_id;
  std::size_t removed = 0;
};
Carved insert_intruder(const Particles& bed, const BedParams& params, const Placement& place, double surface);

// The height of the free surface: the highest y where the packing fraction
// (averaged over the width, in slabs of `bin`) is still half its bulk value,
// the bulk being the median over the lower part of the bed.
struct Surface {
  double height = 0;
  double bulk_packing = 0;
};
Surface free_surface(const Particles& ps, double width, double bin = 0.5);

struct SettleParams {
  double ke_per_grain = 1e-6;  // settled below this ...
  double height_change = 1e-3; // ... and when the mean grain height moves less than this per check
  double check_interval = 0.5;
  double max_time = 400;
  // ... at every check over this much time: a deep bed bounces as a whole and
  // passes one check at each turning point (results/paper-box/README.md).
  double window = 0;
  // Damping during the preparation only: from damping_from to damping_until
  // (time since the pour began; after the grains have landed, which damping
  // would slow), after every step each grain's velocity and spin shrink by
  // exp(-damping dt), which takes the whole-bed bounce away in a few of its
  // periods; the checks after it are undamped, so "settled" still means at
  // rest without it. 0: none.
  double damping = 0;
  double damping_from = 0, damping_until = 0;
};
enum class SettleOutcome { Settled, TimeUp, Stopped };
// What the checks carry from one to the next, and so what a stopped settle
// needs besides its engine to continue on the same checks.
struct SettleState {
  double last_height = 0;                   // the mean grain height at the last check
  std::optional<std::int64_t> quiet_since;  // the step of the first check of the passing run still going on
};
struct SettleResult {
  SettleOutcome outcome = SettleOutcome::TimeUp;
  double time = 0;          // since the pour began (engine step 0)
  double ke_per_grain = 0;  // at the last check
  SettleState state;
};
// A settle's hooks. The checks fall on engine steps that are multiples of the
// check interval, counted from the pour's step 0, so a settle stopped anywhere
// and continued from a checkpoint of its engine (with its `state`) checks and
// ends on the same steps as one that never stopped.
struct SettleHooks {
  std::function<void(const SettleResult&)> at_check;  // after each unsettled check: progress, a periodic checkpoint
  std::function<bool()> stop;                         // polled after every step: true ends it as Stopped
  std::optional<SettleState> resume;                  // continues a stopped settle
};
SettleResult settle(engine::Engine& e, const SettleParams& p, const SettleHooks& hooks = {});

// A LAMMPS data file as a scene: atom types mapped to roles; grains keep
// positions, velocities, spins and diameters (masses as LAMMPS computes
// them); intruder disks become one rigid intruder centred on their centroid.
struct TypeRoles {
  std::vector<int> grain, wall, intruder;
};
Scene from_lammps(const io::LammpsData& data, const TypeRoles& roles, const std::string& file);

}  // namespace dragdem::scene

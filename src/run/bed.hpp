#pragma once
// The bed a drag runs through: the scene a configuration describes, its
// preparation (pour and settle), the bed cache keyed by a hash of every key
// that shapes the bed, a LAMMPS data file imported as a bed, and the checks a
// bed must pass before a run uses it.
#include <filesystem>
#include <optional>
#include <string>

#include "body/exact_outline.hpp"
#include "body/shapes.hpp"
#include "config/config.hpp"
#include "io/checkpoint.hpp"
#include "scene/scene.hpp"

namespace dragdem::run {

// The intruder's shape a configuration asks for (intruder.shape, resized by
// intruder.length_x / length_y); Error names those keys when refused.
body::ShapeSpec shape_of(const config::Config& c);
// The exact outline of intruder.surface = "exact" (shape_of with intruder.corner_radius);
// Error names the file and the key when refused.
body::ExactOutline exact_outline_of(const config::Config& c);
// The scene a configuration describes: the bed to pour and where the intruder goes.
scene::BedParams bed_params(const config::Config& c);
scene::Placement placement(const config::Config& c);

// The key under which a bed is cached: a hash of every key that shapes the bed.
// With bed.placement = "inserted", the shared bed's key and the placement.
std::string bed_key(const config::Config& c);
// The key of the shared bed (poured without an intruder, cached as
// bed-base-<key>.ckpt) that bed.placement = "inserted" carves its beds from:
// the bed's keys, none of the intruder's.
std::string base_bed_key(const config::Config& c);

// The cached file of that shared bed: <bed.cache>/bed-base-<key>.ckpt.
std::filesystem::path base_bed_file(const config::Config& c);

struct PrepareOptions {
  bool quiet = false;
  // bed.placement = "inserted": carve only from a shared bed already in the
  // cache, and fail naming it when it is missing instead of pouring it. What a
  // Slurm carving task runs once the shared beds have had their own stage: a
  // shared bed that stage could not pour is not then poured by one carving
  // while the others wait on its lock, each holding a node.
  bool no_shared_pour = false;
  // Where the pour is kept while it settles (every output.checkpoint_every
  // seconds, and when SIGINT / SIGTERM stop it) and continued from: a large
  // bed takes an hour, and a stopped sweep should not pour it again. Empty: nowhere.
  std::filesystem::path pour_file;
  std::optional<std::int64_t> stop_at_step;  // for tests: stop as on SIGINT after this engine step
};
// Pours and settles a bed for this configuration; returns it as a checkpoint
// (meta.kind = "bed", with the intruder, the free surface and the achieved
// depth). Continues opt.pour_file when it exists; stopped, it writes it and
// throws Interrupted. The bed is the same, bit for bit, however often it stopped.
io::Checkpoint prepare_bed(const config::Config& c, const PrepareOptions& opt);
// What prepare_shared_bed found.
enum class SharedBedState {
  Cached,  // in the cache already: nothing was poured
  Poured,  // poured now and written to the cache
};
// `dragdem prepare --shared`: only the shared bed of an inserted placement,
// poured (under its lock, continuing an interrupted pour) and cached as
// base_bed_file(c) when the cache lacks it. Error naming the key when
// bed.placement is not "inserted" or bed.cache is "" (where no carving would find it).
SharedBedState prepare_shared_bed(const config::Config& c, const PrepareOptions& opt);
// The pour checkpoint kept beside a bed file: bed-<key>.pour.ckpt.
std::filesystem::path pour_file_of(const std::filesystem::path& bed_file);
// Writes a prepared bed to `file` (after require_settled) and removes its pour checkpoint.
void store_bed(const io::Checkpoint& bed, const config::Config& c, const std::filesystem::path& file);
// The bed a run uses: `file` (else bed.file), else the cache, else a freshly
// prepared one (saved to the cache, whose directory is checked first).
// `origin` says which, for the log and the summary.
io::Checkpoint obtain_bed(const config::Config& c, const std::optional<std::filesystem::path>& file, bool quiet,
                          std::string& origin);
// When the bed's metadata says it did not settle: a warning if
// bed.allow_unsettled, else the bed is written beside bed_file as
// <name>.unsettled.ckpt for inspection and SimulationError names it: an
// unsettled bed is not a bed to drag through.
void require_settled(const io::Checkpoint& bed, const config::Config& c, const std::filesystem::path& bed_file);

// A LAMMPS data file imported as a bed checkpoint.
io::Checkpoint import_bed(const std::filesystem::path& data, const scene::TypeRoles& roles, bool quiet);

// The bed's intruder, checked against its particles so that a damaged or
// foreign checkpoint is refused (Error naming `origin`) instead of misbehaving later.
scene::Intruder usable_intruder(const io::Checkpoint& bed, const std::string& origin);

}  // namespace dragdem::run

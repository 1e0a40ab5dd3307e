#pragma once
// The run configuration: every key of a dragdem TOML file, typed, with its
// default. parse_config() checks every key's type and range and rejects
// unknown keys (suggesting the nearest valid name); to_toml() writes the
// fully resolved configuration, every default filled in.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "body/shapes.hpp"
#include "contact/hertz_history.hpp"
#include "integrate/velocity_verlet.hpp"

namespace dragdem::config {

// Whether series.csv is compressed: Auto when it would exceed 200000 rows.
enum class Gzip { Auto, Yes, No };

// How the intruder gets into its bed: grains poured around it (the paper's
// way, one bed per shape and depth), or placed into a bed poured once without
// it, the grains it overlaps removed, then settled briefly around it held
// still (one bed per friction and box shared by every shape and depth).
enum class Placement { Poured, Inserted };

struct RunSection {
  std::string name = "run";
  std::string output;  // run directory; default runs/<name>
  std::uint64_t seed = 1;
  int threads = 0;  // 0: all available cores
};

struct MaterialSection {
  contact::ContactParams contact;  // kn, kt, gamma_n, gamma_t, mu, limit_damping
  double density = 1.0;            // areal density rho
  integrate::Inertia inertia = integrate::Inertia::Sphere;
};

struct BedSection {
  double width = 40;  // periodic box width W (d)
  int grains = 1200;
  double diameter_min = 0.9, diameter_max = 1.1;
  double wall_diameter = 1.0;
  double packing_fraction = 0.82;  // guess used to predict the free surface before pouring
  double pour_spacing = 1.4;       // vertical spacing of the pour lattice (in d_max)
  double settle_ke = 1e-6;         // kinetic energy per grain below which the bed is settled
  double settle_check = 0.5;       // time between settle checks
  double settle_window = 0;        // settled only when every check over this much time passes (0: one check)
  double settle_max_time = 400;    // give up settling after this simulated time
  double settle_damping = 0;       // per unit time: grain velocities damped during the preparation (0: none)
  double settle_damping_from = 40, settle_damping_until = 60;  // ... in this window of time since the pour began
  // bed.placement = "inserted": the same damping while a carved bed settles
  // around its intruder, in this window of time since the carving.
  double insert_damping = 0;
  double insert_damping_from = 2, insert_damping_until = 8;
  bool allow_unsettled = false;    // use a bed that reached settle_max_time unsettled (a warning, not an error)
  Placement placement = Placement::Poured;
  std::string file;                // an existing bed checkpoint to reuse (skips pouring)
  std::string cache = "beds";      // where prepared beds are kept for reuse ("" = no cache)
};

struct IntruderSection {
  std::string shape = "S3";
  body::SurfaceKind surface = body::SurfaceKind::Particles;  // surface disks, or the smooth outline
  double surface_diameter = 1.0;             // particles: the surface disks' diameter
  double corner_radius = 0.05;               // exact: the polygons' corner radius (d)
  std::optional<double> length_x, length_y;  // override the shape's default size
  double depth = 12;                         // h: free surface to centre of mass
  std::optional<double> y;                   // absolute centre height instead of depth
  std::optional<double> x;                   // start position; default W/4
  double velocity = 2.0;                     // along +x (sqrt(d g))
  double travel = 60;                        // distance dragged (d); the maximum when target_error > 0
  // Run length by target error (run/run_length.hpp): stop at the first check
  // after min_travel where the steady state is found and the relative
  // standard errors of F_D and N are at most target_error. 0: off.
  double target_error = 0;
  double min_travel = 0;                     // never stop before this distance (d)
  double check_travel = 1;                   // distance between two checks (d)
};

struct TimeSection {
  double dt = 0;               // 0: derived from the Hertz contact time
  double contact_steps = 50;   // dt = t_c / contact_steps when dt = 0
  double impact_margin = 1.0;  // impact speed for t_c: intruder velocity + this
  double skin = 0.3;
  double gravity = 1.0;
  double max_overlap = 0.1;    // guard: overlap / smaller radius
};

struct OutputSection {
  double sample_interval = 5e-4;
  int dump_every = 0;              // steps between LAMMPS dump frames (0: none)
  int vtk_every = 0;               // steps between ParaView frames (frames.pvd, vtk/; 0: none)
  int contacts_every = 0;          // steps between contact-network frames (contacts.dump; 0: none)
  double checkpoint_every = 300;   // wall-clock seconds between checkpoints (0: none)
  std::int64_t checkpoint_steps = 0;  // steps between checkpoints (0: none)
  int theta_bins = 72;
  int stats_bin = 10;              // samples averaged into one point for steady-state statistics
  Gzip gzip = Gzip::Auto;          // of the time series
  double progress_every = 2.0;     // seconds between progress lines (0: quiet)
};

// Coarse-grained continuum fields around the intruder (observe/coarse_grain.hpp),
// averaged over the run's steady state: written as fields.csv and fields.vti.
enum class FieldKernel { Gaussian, Lucy };
struct FieldsSection {
  int every = 0;  // samples between field samples (0: no fields)
  double x_min = -20, x_max = 20, y_min = -15, y_max = 15;  // the grid, relative to the body's centre (d)
  double spacing = 0.5;
  FieldKernel kernel = FieldKernel::Gaussian;
  double width = 1.0;  // Gaussian: its standard deviation (cut at 3 width); Lucy: its support radius
  int blocks = 20;     // blocks over the maximum travel: each grid point's error is their scatter
};

struct Config {
  RunSection run;
  MaterialSection material;
  BedSection bed;
  IntruderSection intruder;
  TimeSection time;
  OutputSection output;
  FieldsSection fields;
  std::string source;  // file it came from, for messages
};

// The bounds of intruder.velocity's and run.threads' checks, for the callers
// that set them outside a file (-j, Python's threads=, Engine.set_intruder_velocity).
inline constexpr double kMaxVelocity = 1000;
inline constexpr int kMaxThreads = 1024;

// Parses and validates; throws dragdem::Error naming the file, key, value
// and what was expected. Relative paths stay relative to the working directory.
Config parse_config(const std::string& toml_text, const std::string& source_name);
Config load_config(const std::filesystem::path& file);
// The resolved configuration as TOML (every key, defaults filled in).
std::string to_toml(const Config& c);

// Applies `section.key=value` overrides (the command line's --set), all of
// them before the configuration is validated, so their order does not matter.
void apply_overrides(Config& c, const std::vector<std::string>& assignments);
void apply_override(Config& c, const std::string& assignment);

// run.threads from outside a file (-j, Python's threads=, Config.threads),
// checked as the key is: Error naming `what` outside [0, kMaxThreads].
void set_run_threads(Config& c, long long threads, const std::string& what);

// The keys ("section.key") whose resolved values differ between a and b, in
// to_toml's order; for a resume that finds its configuration edited.
std::vector<std::string> differing_keys(const Config& a, const Config& b);

// Levenshtein distance, for "did you mean" suggestions.
std::size_t edit_distance(const std::string& a, const std::string& b);
// The name in `names` nearest to `word` (edit distance at most max(2,
// half its length)), for "did you mean"; "" when none is near.
std::string nearest(const std::string& word, const std::vector<std::string>& names);

}  // namespace dragdem::config

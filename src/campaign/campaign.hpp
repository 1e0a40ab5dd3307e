#pragma once
// A campaign file (TOML) parsed, validated and expanded into its cases.
//
//   [campaign]  name, output, jobs, threads_per_case, replicas, replicas_vary, retry_failed,
//               reuse (other campaigns' databases whose identical finished cases count)
//   [base]      a run configuration applied to every case ([base.bed], or
//               dotted keys bed.width = 24 under [base]: the same thing in TOML)
//   [[grid]]    name, series (default: name), shapes, mu, velocities,
//               depths, and an optional base (the grid's own overrides of [base])
//   [analysis]  regime1, regime2, regime3, nsat: velocity bounds [lo, hi]
//
// Every key is checked (type, range, unknown keys with a did-you-mean), and
// every case's configuration goes through config::parse_config, so a bad
// campaign is refused before anything runs or is written. See
// docs/campaigns.md.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "config/config.hpp"

namespace dragdem::campaign {

// What a sweep (or a Slurm bed task) adds to `dragdem prepare` so that the
// bed's log says how far its pour is, a line every 30 s: a 63000-grain bed
// settles for an hour.
inline constexpr const char* kPourProgress = "output.progress_every=30";

struct Grid {
  std::string name;    // unique among the grids
  std::string series;  // the series its cases belong to (default: name); grids may share one
  std::vector<std::string> shapes;
  std::vector<double> mu, velocities, depths;
};

// Velocity bounds for `dragdem analyze`, stored in the database's meta table.
struct Analysis {
  std::array<double, 2> regime1{0.1, 1.2};   // constant drag (regime I)
  std::array<double, 2> regime2{1.5, 8.0};   // F_K = alpha exp(eps v) v^zeta1 (regime II)
  std::array<double, 2> regime3{10.0, 20.0}; // F_K = beta v^zeta2 l_cs/S (regime III)
  std::array<double, 2> nsat{10.0, 20.0};    // where N = N_inf (saturated contacts)
};

struct Case {
  std::string series, shape;
  double mu = 0, velocity = 0, depth = 0;
  int replica = 0;
  int grid = 0;             // index of its [[grid]] in the file
  std::string dir;          // relative to the campaign output, e.g. cases/velocity/S1_mu0.1_v2_h5_r0
  std::string spec;         // the explicitly given keys, one "section.key = value" a line, sorted:
                            // what must not change between a sweep and its resume
  config::Config config;    // the resolved configuration of this case
  std::string config_toml;  // config::to_toml(config): the case.toml handed to `dragdem run`
  std::string bed_key;      // run::bed_key(config)
  std::string bed_file;     // the cached bed this case uses; "" when it has no cache (bed.cache = "" or bed.file set)
  std::string base_bed_file;  // bed.placement = "inserted": the shared bed it is carved from (cached), else ""
  double cost = 0;          // estimated grain-steps of the drag (for scheduling and the ETA)
};

// The order a sweep starts its cases in: the most expensive first (the
// ETA's best case), or grid by grid as the file lists them, the most
// expensive first within a grid, so that a campaign stopped anywhere has
// finished its first grids (a campaign whose grids are in order of
// importance).
enum class CaseOrder { Cost, Grids };

// What makes a case's replicas independent: a new seed (a bed poured anew
// for each), or, for inserted beds, a new place along the one shared bed
// (replica r starts r W / replicas further along x): a carving instead of a
// pour, for the scatter between beds at the cost of a few minutes each.
enum class ReplicaVary { Seed, Position };

struct Campaign {
  std::filesystem::path file;    // the campaign file as given
  std::filesystem::path dir;     // its directory (absolute): relative paths are relative to it
  std::string text;              // the file's text
  std::string name;
  std::filesystem::path output;  // absolute
  std::filesystem::path beds;    // absolute bed cache of the cases ("" when caching is off)
  bool own_beds = true;          // beds is the campaign's own <output>/beds (not set in [base])
  int jobs = 0;                  // 0: the number of cores / threads_per_case
  int threads_per_case = 1;
  int replicas = 1;
  ReplicaVary replicas_vary = ReplicaVary::Seed;
  bool retry_failed = true;      // on a new start, failed cases are run again
  CaseOrder order = CaseOrder::Cost;
  std::vector<std::filesystem::path> reuse;  // absolute: databases whose identical finished cases are taken
  std::vector<Grid> grids;
  Analysis analysis;
  std::vector<Case> cases;

  std::filesystem::path database() const { return output / "campaign.sqlite"; }
};

// Parses and validates a campaign; throws dragdem::Error naming the file and
// the key. `file` locates relative paths and names the source in messages.
Campaign parse_campaign(const std::string& text, const std::filesystem::path& file);
Campaign load_campaign(const std::filesystem::path& file);

// The [analysis] section as JSON (every bound filled in), as stored in meta.
std::string analysis_json(const Analysis& a);

// A short name of a case for messages: "velocity S1 mu=0.1 v=2 h=5 r0".
std::string case_label(const Case& c);

// The keys whose "section.key = value" lines differ between two specs, and
// the same in words for the message that refuses an incompatible resume.
std::vector<std::string> spec_differing_keys(const std::string& stored, const std::string& current);
std::string spec_difference(const std::string& stored, const std::string& current);

// Replicas of one case combined: the mean of the replica means, and its
// error: the larger of the propagated block-averaging errors,
// sqrt(sum err_i^2) / n, and the scatter between replicas, s / sqrt(n)
// (n >= 2). With one replica, its own mean and error.
struct Combined {
  double mean = 0, err = 0;
  int n = 0;
};
Combined combine_replicas(const std::vector<double>& means, const std::vector<double>& errors);

}  // namespace dragdem::campaign

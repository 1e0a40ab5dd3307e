#pragma once
// The campaign database read back for analysis: done cases combined over
// replicas into points (shape, mu, velocity, depth) with errors, the
// analysis settings from the database's meta table, and the angular profiles
// of the cases that Fig. 9 shows. Internal to the report layer.
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace dragdem::report {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A mean with its standard error; err NaN when unknown.
struct Value {
  double mean = kNaN;
  double err = kNaN;
  bool ok() const { return std::isfinite(mean); }
  bool has_err() const { return std::isfinite(err) && err > 0; }
};

using Range = std::array<double, 2>;  // closed interval [lo, hi]
inline bool in_range(double v, const Range& r) { return v >= r[0] - 1e-9 && v <= r[1] + 1e-9; }

// Analysis settings: meta key 'analysis' (JSON) of the database; every key
// optional, defaults as documented in docs/analysis.md.
struct Settings {
  Range regime1{0.1, 1.2};   // constant drag (regime I); informational
  Range regime2{1.5, 8.0};   // zeta1 fit
  Range regime3{10.0, 20.0};  // zeta2 fit
  Range nsat{10.0, 20.0};    // N_inf = mean N over this range
  Range eps{0.1, 8.0};       // N = N0 exp(eps v) fit; default [regime1 lo, regime2 hi]
  // The lift regimes and ranges below are printed as open intervals (l. 203,
  // 220) and tested so (claims::kit::in_open); the others are closed.
  Range lift_low{0.1, 4.0}, lift_mid{6.0, 14.0}, lift_high{14.0, 20.0};
  Range s2_lift_peak{10.0, 14.0};   // where to look for "the maximum ... at v = 12" (the sampled v nearest 12)
  Range lift_flat_mu0{0.1, 2.0};    // "F_L independent of v for 0.1 < v < 2 at mu = 0"
  // Where the constant-drag regime ends: from l. 96's earliest estimate
  // (v ~ 1.12) to the end of l. 184's regime I ("1 < v < 4, the drag is constant").
  Range constant_end{1.12, 4.0};
  double drag_high_above = 10.0;   // "drag at v > 10"
  double drag_low_below = 1.23;    // "drag at v < 1.23"
  double approx_tol = 0.07;        // relative tolerance of "≈" for drag across shapes
  double depth_approx_tol = 0.05;  // the same in the depth series ("within five percent")
  double depth_spread_max = 0.25;  // "highest vs lowest drag differ by no more than 25 %"
  double const_drag_tol = 0.07;    // F_D ≈ F_Y within this counts as constant: "nearly identical", l. 94
  double sigma = 2.0;              // significance threshold in standard errors (a convention, not the paper's)
  double profile_mu = kNaN;        // Fig. 9 friction (NaN: 0.1 if present, else the lowest)
  std::vector<double> profile_velocities;  // Fig. 9 velocities (empty: nearest to 1, 4, 8, 12, 18)
  std::vector<std::string> given;   // keys read from the database
};

// Parses the 'analysis' JSON (empty text: all defaults). Unknown keys and bad
// values become warnings; a bad value keeps its default.
Settings parse_settings(const std::string& json_text, std::vector<std::string>& warnings);

// One (shape, mu, velocity, depth): the steady replicas combined.
struct Point {
  std::string shape;
  double mu = 0, velocity = 0, depth = 0;  // nominal (database) values
  double h = 0;         // mean achieved depth (depth_achieved), else the nominal depth
  Value F_D, F_L, N;    // N: distinct grains touching the intruder (the runs' series and summary)
  // The contacts as grain-surface contact pairs (a grain touching two
  // surface disks counts twice, as LAMMPS's compute contact/atom on the
  // intruder's atoms would): the sum of profile_theta.csv's contacts column
  // over the steady state, its error N's relative error; NaN without profiles.
  Value N_pairs;
  int replicas = 0;     // replicas combined into the values
  int unsteady = 0;     // replicas with steady = 0 (not combined when a steady one exists)
  bool steady = true;   // false: no replica reached a steady state; values are of the
                        // unsteady ones, shown hollow in plots and excluded from every fit
  std::vector<std::filesystem::path> dirs;  // absolute case directories combined
};

// A done case left out of the analysis, or a status other than done.
struct CaseNote {
  long long id = 0;
  std::string series, shape, status, reason;
  double mu = 0, velocity = 0, depth = 0;
  long long replica = 0;
};

struct Campaign {
  std::filesystem::path db, base;  // the database and its directory (case dirs are relative to it)
  std::string name, created;
  Settings settings;
  std::vector<Point> velocity;  // velocity series: sorted by shape, mu, depth, velocity
  std::vector<Point> depth;     // depth series: sorted by shape, mu, velocity, depth
  std::map<std::string, int> status_counts;
  int done_cases = 0;
  std::vector<CaseNote> excluded;  // done cases not used in fits (unsteady, no data)
  std::vector<std::string> velocity_series, depth_series, other_series;
  std::vector<std::string> warnings;
  double main_depth = kNaN;  // depth of the velocity series with the most points

  std::vector<std::string> shapes() const;  // sorted, from both series
  std::vector<double> mus() const;          // sorted
};

// Reads the database (read-only). Throws dragdem::Error when it is not a
// campaign database.
Campaign load_campaign(const std::filesystem::path& db);

// Replica rule (docs/analysis.md): mean of the replica means; error the
// larger of sqrt(sum err_i^2)/n (NaN when any err_i is unknown) and the
// replica scatter sd/sqrt(n) (n >= 2).
Value combine_replicas(const std::vector<Value>& replicas);

// The angular profile of one point (Fig. 9), averaged over its replicas.
struct Profile {
  std::string shape;
  double mu = 0, velocity = 0, depth = 0;
  int replicas = 0;
  std::vector<double> theta_lo, theta_hi, theta, drag, drag_err, lift, lift_err, contacts, drag_fraction,
      drag_fraction_err;  // errors: replica scatter sd/sqrt(n), NaN for one replica
};

// The profiles Fig. 9 shows: settings.profile_mu and profile_velocities at
// the main depth, every shape. Missing files become warnings.
std::vector<Profile> load_profiles(const Campaign& c, std::vector<std::string>& warnings);

// Velocities and friction that Fig. 9 uses (resolving the automatic defaults).
double profile_mu(const Campaign& c);
std::vector<double> profile_velocities(const Campaign& c);

// What the database holds beyond the analysis' inputs (for dragdem
// reproduce): every meta row, and every case with its explicit configuration
// keys (case_spec: "section.key = value" lines, valid TOML; "" when the
// column is missing) and, for a failed case, its error.
// What identifies a case and where it stands (the first columns of `cases`).
struct CaseKey {
  long long id = 0;
  std::string series, shape, status, dir;
  double mu = 0, velocity = 0, depth = 0;
  long long replica = 0;
};
struct CaseRecord : CaseKey {
  std::string spec, error;
  // summary.json's bed_drift.overburden_vx_over_v: how fast the grains above
  // the intruder moved at the end, in units of v (runs from a463632 on).
  std::optional<double> overburden_vx_over_v;
  std::optional<bool> carried;  // bed_drift.carried: the run's own verdict
};
struct CampaignRecords {
  std::map<std::string, std::string> meta;
  std::vector<CaseRecord> cases;  // ordered by id
};
// Throws dragdem::Error when the file is missing or not a campaign database.
CampaignRecords load_records(const std::filesystem::path& db);

}  // namespace dragdem::report

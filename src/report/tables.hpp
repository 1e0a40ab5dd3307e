#pragma once
// The paper's section 3 computed on a campaign: Table 1 (eps, zeta1, zeta2),
// over our fit ranges and the paper's printed ones, Table 2 (phi against
// l_cs/S), the yield drag and constant-drag regime, the depth fits; and the
// paper's claims tested on them (src/report/claims/, one unit per claim).
// Internal to the report layer; docs/analysis.md describes the methods.
#include <string>
#include <vector>

#include "analysis/fits.hpp"
#include "report/campaign_data.hpp"
#include "report/claims/relation.hpp"
#include "report/paper_reference.hpp"

namespace dragdem::report {

// One (shape, mu, depth) of the velocity series.
struct FitRow {
  std::string shape;
  double mu = 0, depth = 0;
  int points = 0;    // steady points
  int excluded = 0;  // points without a steady state
  // Yield drag: F_D at the lowest velocity with a steady state.
  double v_min = kNaN;
  Value F_Y;
  // Extent of the constant-drag regime: F_D within tolerance of F_Y for every
  // v <= v_const; v_break the next velocity (NaN: constant to the end).
  double v_const = kNaN, v_break = kNaN;
  // N = N0 exp(eps v) over settings.eps.
  bool eps_ok = false;
  std::string eps_note;
  analysis::ExponentialFit eps;
  // Regime II, F_K = alpha exp(eps v) v^zeta1.
  bool z1_ok = false;
  std::string z1_note;
  analysis::PowerLawFit z1;
  // How much of zeta1 is the contact decay: the power of F_K itself over
  // regime II (no exp(eps v) factor), and zeta1 with eps fixed at the paper's
  // Table 1 value of this shape and mu (NaN where the paper has none).
  Value z1_without_eps, z1_at_paper_eps;
  // Regime III, F_K = beta v^zeta2 l_cs/S.
  bool z2_ok = false;
  std::string z2_note;
  analysis::PowerLawFit z2;
  Value beta;  // z2.prefactor / (l_cs/S)
  // Table 2.
  Value N_inf;     // mean N over settings.nsat
  int n_sat = 0;
  Value N_vmin;    // N at v_min
  Value phi;       // N_inf / N0 (fit)
  Value phi_vmin;  // N_inf / N(v_min)
  // ln N over the saturation range (settings.nsat): how fast N still falls there.
  bool sat_ok = false;
  analysis::ExponentialFit eps_sat;
  // The contacts counted as grain-surface contact pairs (profile_theta.csv's
  // sum, a LAMMPS contact/atom count) beside our distinct grains: N_inf / N_0
  // of the pairs (N_0 from a contact fit of the pair counts).
  Value phi_pairs;
  bool eps_pairs_ok = false;
  analysis::ExponentialFit eps_pairs;
  double l_cs = kNaN, perimeter = kNaN, lcs_over_S = kNaN;
};

// F_D = a + b h (and F_L = c + d h) for one (shape, mu, velocity) of the depth series.
struct DepthRow {
  std::string shape;
  double mu = 0, velocity = 0;
  int points = 0, excluded = 0;
  bool drag_ok = false, lift_ok = false;
  std::string note;
  analysis::LineFit drag, lift;
};

struct Analysis {
  std::vector<FitRow> fits;
  std::vector<FitRow> fits_paper;  // the same fits over the paper's printed ranges (paper_ranges())
  Settings paper_settings;         // those ranges
  std::vector<DepthRow> depth;
  std::vector<Check> checks;
  std::vector<std::string> warnings;
};

Analysis analyze_campaign(const Campaign& c);

// The settings with the paper's printed fit ranges (l. 184): regime II
// [8, 12], regime III [10, 12], eps over the exponential regime before
// saturation [1, 12] (regimes I and II), N_inf over regime III [10, 12].
Settings paper_ranges(const Settings& s);

// The paper's printed values, for comparison (transcribed in paper_reference.cpp).
using PaperTable1 = paper::Table1Row;
inline const std::vector<PaperTable1>& paper_table1() { return paper::table1(); }
// The paper's Table 1 row of (shape, mu); nullptr where it has none.
const PaperTable1* paper1(const std::string& shape, double mu);
using PaperTable2 = paper::Table2Row;
inline const std::vector<PaperTable2>& paper_table2() { return paper::table2(); }

// "12.34 ± 0.05": the error to two significant digits, the mean to match.
std::string pm(const Value& v);
std::string pm(double mean, double err);
// A number to `digits` significant digits ("n/a" for NaN).
std::string num(double x, int digits = 4);

}  // namespace dragdem::report

// The paper's numbers and statements, transcribed from
// ../shared/paper/intruder-shape-paper.tex; the line of the tex is given for
// every block and row. tests/report/test_reproduce.cpp compares Tables 1 and
// 2 with the tex cell by cell when the tex is present.
#include "report/paper_reference.hpp"

#include <limits>

#include "core/error.hpp"

namespace dragdem::report::paper {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

// Table 1, tex lines 146-172: Shape & mu & -eps & zeta1 & R^2_zeta1 & zeta2 & R^2_zeta2.
const std::vector<Table1Row>& table1() {
  static const std::vector<Table1Row> t{
      {"S1", 0.0, 0.133, 1.064, 0.981, 1.970, 0.983, 146}, {"S1", 0.1, 0.120, 1.319, 0.993, 2.168, 0.973, 147},
      {"S1", 0.5, 0.099, 1.296, 0.999, 2.411, 0.976, 148}, {"S2", 0.0, 0.115, 1.106, 0.984, 2.244, 0.974, 150},
      {"S2", 0.1, 0.119, 1.403, 0.997, 2.591, 0.991, 151}, {"S2", 0.5, 0.100, 1.440, 0.961, 2.420, 0.986, 152},
      {"S3", 0.0, 0.126, 1.130, 0.986, 1.752, 0.922, 154}, {"S3", 0.1, 0.123, 1.290, 0.997, 1.938, 0.942, 155},
      {"S3", 0.5, 0.099, 1.186, 0.991, 2.094, 0.955, 156}, {"S4", 0.0, 0.132, 1.126, 0.993, 2.143, 0.988, 158},
      {"S4", 0.1, 0.133, 1.301, 0.997, 2.300, 0.978, 159}, {"S4", 0.5, 0.116, 1.363, 0.991, 2.188, 0.975, 160},
      {"S5", 0.0, 0.122, 1.063, 0.983, 1.422, 0.905, 162}, {"S5", 0.1, 0.113, 1.25, 0.994, 1.746, 0.945, 163},
      {"S5", 0.5, 0.090, 1.191, 0.979, 2.022, 0.945, 164}, {"S6", 0.0, 0.122, 1.106, 0.981, 1.296, 0.966, 166},
      {"S6", 0.1, 0.113, 1.327, 0.998, 1.601, 0.951, 167}, {"S6", 0.5, 0.094, 1.296, 0.993, 2.08, 0.976, 168},
      {"S7", 0.0, 0.092, 1.001, 0.994, 1.579, 0.951, 170}, {"S7", 0.1, 0.099, 1.292, 0.997, 1.807, 0.911, 171},
      {"S7", 0.5, 0.073, 1.225, 0.983, 2.147, 0.932, 172}};
  return t;
}

// Table 1's Mean rows, tex lines 174-176, as printed ("-" for -eps and R^2).
const std::vector<Table1Row>& table1_mean_rows() {
  static const std::vector<Table1Row> t{{"Mean", 0.0, kNaN, 1.001, kNaN, 1.579, kNaN, 174},
                                        {"Mean", 0.1, kNaN, 1.292, kNaN, 1.807, kNaN, 175},
                                        {"Mean", 0.5, kNaN, 1.225, kNaN, 2.147, kNaN, 176}};
  return t;
}

// Table 2, tex lines 126-132: Shape & phi_simulations & phi = l_cs/S.
const std::vector<Table2Row>& table2() {
  static const std::vector<Table2Row> t{{"S1", 0.20, 0.25, 126}, {"S2", 0.24, 0.20, 127}, {"S3", 0.22, 0.32, 128},
                                        {"S4", 0.17, 0.21, 129}, {"S5", 0.27, 0.37, 130}, {"S6", 0.30, 0.33, 131},
                                        {"S7", 0.34, 0.33, 132}};
  return t;
}

const std::vector<Bound>& bounds() {
  static const std::vector<Bound> b{
      // Line 184: the three-regime model.
      {"regime1", "regime I (constant drag)", 1, 4, "\"observed in the range 1<v/sqrt(dg)<4, the drag is constant\"", 184},
      {"regime2", "regime II (F_K = alpha exp(eps v) v^zeta1)", 8, 12, "\"the second occurs in the range 8<v/sqrt(dg)<12\"", 184},
      {"regime3", "regime III (F_K = beta v^zeta2 l_cs/S)", 10, 12, "\"the third for 10<v/sqrt(dg)<12\"", 184},
      // Lines 96 and 184: where the constant-drag regime ends, from the earliest
      // Froude estimate (S3, l. 96) to the end of regime I (l. 184).
      {"constant_end", "end of the constant-drag regime (l. 96's Froude estimates for S3 to l. 184's regime I)", 1.12,
       4, "\"persist until v/sqrt(dg) ~ 1.12\" (Hilton), \"~ 1.23\" (Kumar); regime I \"1<v/sqrt(dg)<4\" (l. 184)",
       96},
      // Line 98: the two drag orderings.
      {"drag_high_above", "drag ordering at high velocity", 10, 10, "\"higher velocities (v>10 sqrt(dg))\"", 98},
      {"drag_low_below", "drag ordering at low velocity", 1.23, 1.23, "\"velocities lower than 1.23\"", 98},
      // Line 94: yield drag.
      {"approx_tol", "yield drags of S3-S7 agree within", 0.07, 0.07, "\"within seven percent of each other\"", 94},
      // Line 203: the three lift regimes and the S2 lift peak.
      {"lift_low", "lift: low velocities", 0.1, 4, "\"(i) low velocities (0.1<v/sqrt(dg)<4)\"", 203},
      {"lift_mid", "lift: intermediate velocities", 6, 14, "\"(ii) intermediate velocities (6<v/sqrt(dg)<14)\"", 203},
      {"lift_high", "lift: high velocities", 14, 20, "\"(iii) high velocities (14<v/sqrt(dg)<20)\"", 203},
      {"s2_lift_peak", "S2 lift maximum", 12, 12, "\"the maximum lift force for this shape is observed at v/sqrt(dg)=12\"", 203},
      // Line 220: flat lift without friction.
      {"lift_flat_mu0", "mu = 0: lift independent of v", 0.1, 2, "\"in the range 0.1<v/sqrt(dg)<2 for mu=0.0\"", 220},
      // Line 225: the depth series.
      {"depth_approx_tol", "depth series: drags of the other shapes agree within", 0.05, 0.05,
       "\"identical F_D within five percent of each other\"", 225},
      {"depth_spread_max", "depth series: highest vs lowest drag", 0.25, 0.25, "\"not more than 25%\"", 225}};
  return b;
}

const std::vector<Figure>& figures() {
  static const std::vector<Figure> f{
      {1, "fig:shapes", "the seven shapes S1-S7", {}, "a drawing of the shapes: see docs (body::default_shape)", 53},
      {2, "fig:init", "initial configuration of S6 at h = 105d, wall of 1d disks at y = 0", {},
       "a snapshot of a settled bed: not drawn by `dragdem plot`", 62},
      {3, "fig:drag", "F_D vs v, log-log, (a) mu = 0, (b) 0.1, (c) 0.5; insets alpha = F_D / v^2 at high v",
       {"fig3_drag"}, "", 79},
      {4, "fig:contacts", "mean number of contacts N vs v, (a) mu = 0, (b) 0.1, (c) 0.5", {"fig4_contacts"}, "", 105},
      {5, "fig:liftforce", "F_L vs v, (a) mu = 0, (b) 0.1, (c) 0.5", {"fig5_lift"}, "", 201},
      {6, "fig:s2snap", "snapshots around S2 at mu = 0, v = 1, 8, 12, 18", {},
       "snapshots of single runs (`dragdem snapshot`), not drawn from the campaign database", 206},
      {7, "fig:depth", "F_D vs h (log-log, slope-1 guide) and F_L vs h at mu = 0.1, v = 1 and 5", {"fig7_depth"}, "",
       213},
      {8, "fig:theta", "definition of the contact angle theta on S4", {}, "a drawing of the angle convention", 234},
      {9, "fig:forcedist", "(a) F_D,theta / F_D and (b) F_L,theta around the intruder for several v",
       {"fig9a_drag_profile", "fig9b_lift_profile"}, "", 240}};
  return f;
}

const Scale& scale() {
  static const Scale s;
  return s;
}

const std::vector<Misprint>& misprints() {
  static const std::vector<Misprint> m{
      {"Table 1's \"Mean\" rows repeat S7's zeta1 and zeta2 (1.001/1.579, 1.292/1.807, 1.225/2.147) instead of "
       "means over the shapes",
       174},
      {"the mu = 0 lift ordering prints F_{D,S5} where F_{L,S5} is meant", 203},
      {"the third regime's equation is labelled \"Regime II\" again (it is regime III)", 191},
      {"the regime bounds overlap and do not match the rest of the text: regime I \"1<v<4\" (constant drag, which "
       "line 96 ends near v ~ 1.12-1.23), II \"8<v<12\", III \"10<v<12\"",
       184},
      {"the friction panels are cited as Fig. 3(a) and (b) for mu = 0.1 and 0.5 (they are (b) and (c))", 96},
      {"Table 2 prints l_cs/S = 0.20 for S2, i.e. a 15d x 10d rectangle, while the text (line 102) makes S2 "
       "20d x 10d (10/60 = 0.167); S5's size is not printed (0.37 implies an x-extent near 6.7d)",
       127},
      {"the depth spread names S7 as the lowest drag while the ordering on the same line ends with S6", 225}};
  return m;
}

}  // namespace dragdem::report::paper

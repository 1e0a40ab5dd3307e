#pragma once
// The paper's own numbers and statements, transcribed once from
// ../shared/paper/intruder-shape-paper.tex ("Role of shape on the forces on
// an intruder moving through a dense granular medium", Tripura, Kumar,
// Reddy, Talbot). Every block cites the tex line it comes from; the printed
// values are kept as printed, misprints included (misprints() lists them).
// `dragdem analyze` prints Tables 1 and 2 beside ours; `dragdem reproduce`
// puts all of it beside our campaign (REPRODUCTION.md).
#include <string>
#include <vector>

namespace dragdem::report::paper {

// Table 1 ("The values of fits and constants", tex lines 140-182): per shape
// and friction -eps, zeta1 with its R^2, zeta2 with its R^2.
struct Table1Row {
  const char* shape;
  double mu, minus_eps, zeta1, r2_zeta1, zeta2, r2_zeta2;
  int line;  // tex line of the row
};
const std::vector<Table1Row>& table1();
// Table 1's "Mean" rows as printed (tex lines 174-176): no -eps, no R^2, and
// zeta1, zeta2 equal to S7's rows (a misprint). minus_eps and R^2 are NaN.
const std::vector<Table1Row>& table1_mean_rows();

// Table 2 ("Comparison of phi obtained from numerical simulations and the
// theoretical estimate, l_cs/S", tex lines 117-135): per shape.
struct Table2Row {
  const char* shape;
  double phi_sim, lcs_over_S;
  int line;
};
const std::vector<Table2Row>& table2();

// A velocity range or a threshold the paper quotes. `key` names the
// analysis setting that stands for it (docs/analysis.md, meta 'analysis').
struct Bound {
  const char* key;
  const char* what;     // what it bounds
  double lo, hi;        // a range [lo, hi]; a threshold has lo == hi
  const char* printed;  // the paper's words, short
  int line;
};
const std::vector<Bound>& bounds();

// The paper's qualitative statements (the claims) are transcribed with their
// tests, one unit per claim, in src/report/claims/ (claims()).

// A figure of the paper and the figures of `dragdem plot` that stand for it
// (report::figure_specs() names; empty: not drawn by `dragdem plot`).
struct Figure {
  int number;
  const char* label;  // \label in the tex
  const char* gist;   // the caption, short
  std::vector<std::string> ours;
  const char* instead;  // when `ours` is empty: why, or what to use
  int line;            // tex line of the caption
};
const std::vector<Figure>& figures();

// The paper's simulation scale (its section 2).
struct Scale {
  double box_width = 300;        // "spans 300d along the x direction" (line 49)
  double grains = 63000;         // "63000 particles" (line 49)
  double surface_height = 195;   // "free surface ... about 195d" (line 49)
  double depth = 105;            // h of the velocity series (lines 62, 89)
  double travel = 1200;          // "a total distance of 1200d" (lines 57, 85)
  double v_lo = 0.1, v_hi = 20;  // "varied from 0.1 to 20 sqrt(dg)" (line 24); the list is not printed
  std::vector<double> mus{0.0, 0.1, 0.5};  // (lines 24, 83, figure captions)
  std::vector<double> depths{15, 45, 70, 105, 140, 170};  // the depth series (line 225)
  std::vector<double> depth_velocities{1, 5};             // at mu = 0.1 (lines 89, 225)
  double depth_mu = 0.1;
  double cross_section = 10;     // "the cross-section facing the flow ... 10d" (line 57)
  double sample_interval = 5e-4; // (line 85)
};
const Scale& scale();

// Misprints and inconsistencies of the paper, noted (not corrected) in the report.
struct Misprint {
  const char* text;
  int line;
};
const std::vector<Misprint>& misprints();

}  // namespace dragdem::report::paper

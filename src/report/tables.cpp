#include "report/tables.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include "body/shapes.hpp"
#include "core/error.hpp"

namespace dragdem::report {
namespace {

// ---------------------------------------------------------------- small helpers

std::vector<double> means(const std::vector<Value>& v) {
  std::vector<double> m;
  for (const auto& x : v) m.push_back(x.mean);
  return m;
}

// Errors for a weighted fit, or empty (unweighted) when any is unknown.
std::vector<double> errors_or_empty(const std::vector<Value>& v) {
  std::vector<double> e;
  for (const auto& x : v) {
    if (!x.has_err()) return {};
    e.push_back(x.err);
  }
  return e;
}

Value ratio(const Value& a, const Value& b) {
  Value r;
  if (!a.ok() || !b.ok() || b.mean == 0) return r;
  r.mean = a.mean / b.mean;
  const double ra = a.has_err() ? a.err / a.mean : 0.0, rb = b.has_err() ? b.err / b.mean : 0.0;
  r.err = (a.has_err() || b.has_err()) ? std::fabs(r.mean) * std::hypot(ra, rb) : kNaN;
  return r;
}

double err0(const Value& v) { return v.has_err() ? v.err : 0.0; }

std::string vlabel(double v) { return num(v, 4); }

// ---------------------------------------------------------------- relations

Relation greater(std::string label, const Value& a, const Value& b, double sigma) {
  Relation r;
  r.label = std::move(label);
  r.op = RelationOp::greater;
  r.a = a;
  r.b = b;
  const double d = a.mean - b.mean, s = std::hypot(err0(a), err0(b));
  r.z = s > 0 ? d / s : (d > 0 ? INFINITY : (d < 0 ? -INFINITY : 0.0));
  if (r.z > sigma)
    r.status = RelationStatus::yes;
  else if (r.z > 0)
    r.status = RelationStatus::weak;
  else if (r.z >= -sigma)
    r.status = RelationStatus::against;
  else
    r.status = RelationStatus::no;
  return r;
}

Relation approx(std::string label, const Value& a, const Value& b, double tol, double sigma) {
  Relation r;
  r.label = std::move(label);
  r.op = RelationOp::approx;
  r.a = a;
  r.b = b;
  const double d = a.mean - b.mean, s = std::hypot(err0(a), err0(b));
  r.z = s > 0 ? d / s : (d != 0 ? (d > 0 ? INFINITY : -INFINITY) : 0.0);
  const double m = std::max(std::fabs(a.mean), std::fabs(b.mean));
  r.rel = m > 0 ? std::fabs(d) / m : 0.0;
  r.status = (r.rel <= tol || std::fabs(r.z) <= sigma) ? RelationStatus::yes : RelationStatus::no;
  return r;
}

Relation test(std::string label, bool ok, std::string text) {
  Relation r;
  r.label = std::move(label);
  r.op = RelationOp::test;
  r.status = ok ? RelationStatus::yes : RelationStatus::no;
  r.text = std::move(text);
  return r;
}

CheckVerdict verdict_of(const std::vector<Relation>& rels) {
  if (rels.empty()) return CheckVerdict::no_data;
  bool all_yes = true, any_no = false;
  for (const auto& r : rels) {
    all_yes = all_yes && r.status == RelationStatus::yes;
    any_no = any_no || r.status == RelationStatus::no;
  }
  return all_yes ? CheckVerdict::holds : (any_no ? CheckVerdict::fails : CheckVerdict::consistent);
}

using ShapeValues = std::map<std::string, Value>;

struct Group {
  std::vector<std::string> members;
  bool approx = true;  // "a ~ b ~ c" (members compared); false: "{a,b,c}" (not compared)
};

std::vector<Group> parse_chain(const std::string& spec) {
  std::vector<Group> gs;
  std::stringstream ss(spec);
  std::string part;
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= spec.size(); ++i)
    if (i == spec.size() || spec[i] == '>') {
      parts.push_back(spec.substr(start, i - start));
      start = i + 1;
    }
  for (auto p : parts) {
    Group g;
    std::string t;
    for (char ch : p)
      if (ch != ' ') t += ch;
    if (!t.empty() && t.front() == '{') {
      g.approx = false;
      t = t.substr(1, t.size() - 2);
      std::size_t s0 = 0;
      for (std::size_t i = 0; i <= t.size(); ++i)
        if (i == t.size() || t[i] == ',') {
          g.members.push_back(t.substr(s0, i - s0));
          s0 = i + 1;
        }
    } else {
      std::size_t s0 = 0;
      for (std::size_t i = 0; i <= t.size(); ++i)
        if (i == t.size() || t[i] == '~') {
          g.members.push_back(t.substr(s0, i - s0));
          s0 = i + 1;
        }
    }
    gs.push_back(g);
  }
  return gs;
}

// The relations a chain states: within an approx group every pair '~';
// between consecutive groups every pair '>'. Shapes without a value are
// dropped (listed in `missing`).
std::vector<Relation> check_chain(const std::string& spec, const ShapeValues& vals, double tol, double sigma,
                                  std::string& missing, const std::string& prefix = "") {
  auto gs = parse_chain(spec);
  std::set<std::string> miss;
  for (auto& g : gs) {
    std::vector<std::string> keep;
    for (const auto& m : g.members)
      if (vals.count(m) && vals.at(m).ok())
        keep.push_back(m);
      else
        miss.insert(m);
    g.members = keep;
  }
  gs.erase(std::remove_if(gs.begin(), gs.end(), [](const Group& g) { return g.members.empty(); }), gs.end());
  std::vector<Relation> rels;
  for (std::size_t k = 0; k < gs.size(); ++k) {
    if (gs[k].approx)
      for (std::size_t i = 0; i < gs[k].members.size(); ++i)
        for (std::size_t j = i + 1; j < gs[k].members.size(); ++j) {
          const auto &a = gs[k].members[i], &b = gs[k].members[j];
          rels.push_back(approx(prefix + a + " ≈ " + b, vals.at(a), vals.at(b), tol, sigma));
        }
    if (k + 1 < gs.size())
      for (const auto& a : gs[k].members)
        for (const auto& b : gs[k + 1].members)
          rels.push_back(greater(prefix + a + " > " + b, vals.at(a), vals.at(b), sigma));
  }
  missing.clear();
  for (const auto& m : miss) missing += (missing.empty() ? "" : ", ") + m;
  return rels;
}

std::string values_text(const std::string& spec, const ShapeValues& vals,
                        const std::map<std::string, std::string>& extra = {}) {
  std::vector<std::string> out;
  for (const auto& g : parse_chain(spec))
    for (const auto& m : g.members)
      if (vals.count(m) && vals.at(m).ok())
        out.push_back(m + " " + pm(vals.at(m)) + (extra.count(m) ? " " + extra.at(m) : ""));
  return fmt::format("{}", fmt::join(out, "; "));
}

std::string fmt_mu(double mu) { return num(mu, 3); }

// ---------------------------------------------------------------- Table 1 and 2

// l_cs/S of the shape; left NaN for a shape body:: does not know.
void shape_geometry(FitRow& r) {
  try {
    const auto sh = body::default_shape(r.shape);
    r.l_cs = body::cross_section(sh);
    r.perimeter = body::perimeter(sh);
    r.lcs_over_S = r.l_cs / r.perimeter;
  } catch (const std::exception&) {
  }
}

// The constant-drag regime: F_D stays within tolerance of F_Y from v_min on.
void constant_regime(FitRow& r, const std::vector<const Point*>& pts, const Settings& s) {
  r.v_const = r.v_min;
  for (std::size_t k = 1; k < pts.size(); ++k) {
    const double d = std::fabs(pts[k]->F_D.mean - r.F_Y.mean);
    const double lim = std::max(s.const_drag_tol * std::fabs(r.F_Y.mean), s.sigma * std::hypot(err0(pts[k]->F_D), err0(r.F_Y)));
    if (d <= lim) {
      r.v_const = pts[k]->velocity;
    } else {
      r.v_break = pts[k]->velocity;
      break;
    }
  }
}

// eps from the contacts.
void fit_eps(FitRow& r, const std::vector<const Point*>& pts, const Settings& s) {
  std::vector<double> v;
  std::vector<Value> n;
  for (const Point* p : pts)
    if (in_range(p->velocity, s.eps) && p->N.mean > 0) {
      v.push_back(p->velocity);
      n.push_back(p->N);
    }
  try {
    r.eps = analysis::fit_exponential(v, means(n), errors_or_empty(n));
    r.eps_ok = true;
  } catch (const Error& e) {
    r.eps_note = fmt::format("{} point(s) in [{}, {}]: {}", v.size(), s.eps[0], s.eps[1], e.what());
  }
}

// The kinetic drag F_K = F_D - F_Y over a regime, the yield point itself left
// out; points with F_K <= 0 cannot enter a power law and are counted instead.
struct Kinetic {
  std::vector<double> v;
  std::vector<Value> fk;
  int dropped = 0;
};

Kinetic kinetic(const FitRow& r, const std::vector<const Point*>& pts, const Range& range) {
  Kinetic k;
  for (const Point* p : pts) {
    if (p == pts.front() || !in_range(p->velocity, range)) continue;
    Value x{p->F_D.mean - r.F_Y.mean, (p->F_D.has_err() && r.F_Y.has_err()) ? std::hypot(p->F_D.err, r.F_Y.err) : kNaN};
    if (!(x.mean > 0)) {
      ++k.dropped;
      continue;
    }
    k.v.push_back(p->velocity);
    k.fk.push_back(x);
  }
  return k;
}

void note_dropped(std::string& note, int dropped) {
  if (dropped) note += fmt::format("{}{} point(s) with F_K <= 0 left out", note.empty() ? "" : "; ", dropped);
}

// The fit divides F_K by N/N0 = exp(eps v), so zeta1 = (F_K's own power) -
// eps c, c > 0: a contact number that falls faster raises zeta1 although the
// drag rises no faster. These two fits on the same points separate the two.
void zeta1_parts(FitRow& r, const Kinetic& k) {
  const auto own = analysis::fit_power_law(k.v, means(k.fk), errors_or_empty(k.fk));
  r.z1_without_eps = {own.exponent, own.exponent_err};
  if (const auto* p = paper1(r.shape, r.mu)) {
    const auto at = analysis::fit_power_law_exp(k.v, means(k.fk), -p->minus_eps, errors_or_empty(k.fk));
    r.z1_at_paper_eps = {at.exponent, at.exponent_err};
  }
}

// Regime II, with eps fixed from the contact fit.
void fit_zeta1(FitRow& r, const std::vector<const Point*>& pts, const Settings& s) {
  const Kinetic k = kinetic(r, pts, s.regime2);
  if (!r.eps_ok) {
    r.z1_note = "needs eps (contact fit failed)";
  } else {
    try {
      r.z1 = analysis::fit_power_law_exp(k.v, means(k.fk), r.eps.eps, errors_or_empty(k.fk), r.eps.eps_err);
      r.z1_ok = true;
    } catch (const Error& e) {
      r.z1_note = fmt::format("{} point(s) in [{}, {}]: {}", k.v.size(), s.regime2[0], s.regime2[1], e.what());
    }
  }
  if (r.z1_ok) zeta1_parts(r, k);  // the same points, so it cannot fail where the fit above did not
  note_dropped(r.z1_note, k.dropped);
}

// Regime III.
void fit_zeta2(FitRow& r, const std::vector<const Point*>& pts, const Settings& s) {
  const Kinetic k = kinetic(r, pts, s.regime3);
  try {
    r.z2 = analysis::fit_power_law(k.v, means(k.fk), errors_or_empty(k.fk));
    r.z2_ok = true;
    if (std::isfinite(r.lcs_over_S)) r.beta = {r.z2.prefactor / r.lcs_over_S, r.z2.prefactor_err / r.lcs_over_S};
  } catch (const Error& e) {
    r.z2_note = fmt::format("{} point(s) in [{}, {}]: {}", k.v.size(), s.regime3[0], s.regime3[1], e.what());
  }
  note_dropped(r.z2_note, k.dropped);
}

// Table 2: N_inf and phi.
void fit_saturation(FitRow& r, const std::vector<const Point*>& pts, const Settings& s) {
  std::vector<Value> n;
  for (const Point* p : pts)
    if (in_range(p->velocity, s.nsat)) n.push_back(p->N);
  r.n_sat = static_cast<int>(n.size());
  if (n.empty()) return;
  const auto m = analysis::weighted_mean(means(n), errors_or_empty(n));
  r.N_inf = {m.mean, m.err};
  if (r.eps_ok) r.phi = ratio(r.N_inf, Value{r.eps.n0, r.eps.n0_err});
  r.phi_vmin = ratio(r.N_inf, r.N_vmin);
}

FitRow fit_group(const std::vector<const Point*>& all, const Settings& s) {
  FitRow r;
  r.shape = all.front()->shape;
  r.mu = all.front()->mu;
  r.depth = all.front()->depth;
  std::vector<const Point*> pts;
  for (const Point* p : all)
    if (p->steady)
      pts.push_back(p);
    else
      ++r.excluded;
  r.points = static_cast<int>(pts.size());
  shape_geometry(r);
  if (pts.empty()) {
    r.eps_note = r.z1_note = r.z2_note = "no steady points";
    return r;
  }
  r.v_min = pts.front()->velocity;
  r.F_Y = pts.front()->F_D;
  r.N_vmin = pts.front()->N;
  constant_regime(r, pts, s);
  fit_eps(r, pts, s);
  fit_zeta1(r, pts, s);
  fit_zeta2(r, pts, s);
  fit_saturation(r, pts, s);
  return r;
}

// ---------------------------------------------------------------- orderings

struct Index {
  // steady velocity points at the main depth: [mu][v][shape]
  std::map<double, std::map<double, ShapeValues>> drag, lift;
  // steady depth points: [(mu, v)][h nominal][shape] (value and achieved h)
  std::map<std::pair<double, double>, std::map<double, ShapeValues>> ddrag, dlift;
};

Index build_index(const Campaign& c) {
  Index ix;
  for (const auto& p : c.velocity) {
    if (!p.steady || p.depth != c.main_depth) continue;
    ix.drag[p.mu][p.velocity][p.shape] = p.F_D;
    ix.lift[p.mu][p.velocity][p.shape] = p.F_L;
  }
  for (const auto& p : c.depth) {
    if (!p.steady) continue;
    ix.ddrag[{p.mu, p.velocity}][p.depth][p.shape] = p.F_D;
    ix.dlift[{p.mu, p.velocity}][p.depth][p.shape] = p.F_L;
  }
  return ix;
}

const std::vector<std::string> kAllShapes{"S1", "S2", "S3", "S4", "S5", "S6", "S7"};

// A check with its relations still to add; finish_check() judges and stores it.
Check open_check(std::string id, std::string statement, std::string condition, double mu, double v, double h) {
  Check ch;
  ch.id = std::move(id);
  ch.statement = std::move(statement);
  ch.condition = std::move(condition);
  ch.mu = mu;
  ch.velocity = v;
  ch.depth = h;
  return ch;
}

void finish_check(Check& ch, const std::vector<std::string>& vals, std::vector<Check>& out) {
  ch.values = fmt::format("{}", fmt::join(vals, "; "));
  ch.verdict = verdict_of(ch.relations);
  out.push_back(std::move(ch));
}

void add_chain_check(std::vector<Check>& out, const std::string& id, const std::string& statement,
                     const std::string& condition, const std::string& spec, const ShapeValues& vals, double tol,
                     double sigma, double mu, double v, double h,
                     const std::map<std::string, std::string>& extra = {}) {
  Check ch = open_check(id, statement, condition, mu, v, h);
  std::string missing;
  ch.relations = check_chain(spec, vals, tol, sigma, missing);
  ch.values = values_text(spec, vals, extra);
  if (!missing.empty()) ch.note = "no data for " + missing;
  ch.verdict = verdict_of(ch.relations);
  out.push_back(std::move(ch));
}

// Drag at high and low velocities.
void drag_order_checks(const Campaign& c, const Index& ix, std::vector<Check>& out) {
  const Settings& s = c.settings;
  const std::string high = paper::ordering("drag_high"), low = paper::ordering("drag_low");
  for (const auto& [mu, byv] : ix.drag)
    for (const auto& [v, vals] : byv) {
      const auto cond = fmt::format("mu = {}, v = {}", fmt_mu(mu), vlabel(v));
      if (v > s.drag_high_above + 1e-9)
        add_chain_check(out, "drag_high",
                        fmt::format("F_D at v > {}: {} (every such v, every mu)", num(s.drag_high_above),
                                    paper::printed(high)),
                        cond, high, vals, s.approx_tol, s.sigma, mu, v, c.main_depth);
      if (v < s.drag_low_below - 1e-9)
        add_chain_check(out, "drag_low",
                        fmt::format("F_D at v < {}: {} (every such v, every mu)", num(s.drag_low_below),
                                    paper::printed(low)),
                        cond, low, vals, s.approx_tol, s.sigma, mu, v, c.main_depth);
    }
}

using FitsByShape = std::map<double, std::map<std::string, const FitRow*>>;  // [mu][shape], main depth

void yield_drag_checks(const Campaign& c, const FitsByShape& fit_of, std::vector<Check>& out) {
  const Settings& s = c.settings;
  std::map<double, ShapeValues> fy;
  for (const auto& [mu, rows] : fit_of)
    for (const auto& [shape, f] : rows)
      if (f->F_Y.ok()) fy[mu][shape] = f->F_Y;
  for (const auto& [mu, vals] : fy)
    add_chain_check(out, "yield_drag",
                    fmt::format("yield drag F_Y (drag at the lowest velocity): highest for S2, then S1; the others "
                                "within {} % of each other (every mu)",
                                num(100 * s.approx_tol, 3)),
                    fmt::format("mu = {}", fmt_mu(mu)), paper::ordering("yield_drag"), vals, s.approx_tol, s.sigma,
                    mu, kNaN, c.main_depth);
}

// With friction the regime must end inside fr_constant_end; without, there must be none.
void constant_drag_relations(const Settings& s, double mu, const std::map<std::string, const FitRow*>& rows,
                             Check& ch, std::vector<std::string>& vals) {
  for (const auto& [shape, f] : rows) {
    // A shape with a single usable velocity shows neither a constant span
    // nor a rise: nothing to judge.
    if (!(std::isfinite(f->v_min) && (f->v_const > f->v_min || std::isfinite(f->v_break)))) continue;
    const bool exists = f->v_const > f->v_min;
    std::string where;
    if (mu > 0) {
      const bool ends = exists && f->v_const <= s.fr_constant_end[1] + 1e-9 &&
                        (!std::isfinite(f->v_break) || f->v_break >= s.fr_constant_end[0] - 1e-9);
      where = std::isfinite(f->v_break)
                  ? fmt::format("constant up to v = {}, not at v = {}", vlabel(f->v_const), vlabel(f->v_break))
                  : fmt::format("constant up to the highest v = {}", vlabel(f->v_const));
      ch.relations.push_back(test(shape + ": ends in range", ends, where));
    } else {
      where = !exists ? fmt::format("rises already at v = {}", vlabel(f->v_break))
                      : fmt::format("constant up to v = {}", vlabel(f->v_const));
      ch.relations.push_back(test(shape + ": no constant regime", !exists, where));
    }
    vals.push_back(shape + ": " + where);
  }
}

void constant_drag_checks(const Campaign& c, const FitsByShape& fit_of, std::vector<Check>& out) {
  const Settings& s = c.settings;
  for (const auto& [mu, rows] : fit_of) {
    Check ch = open_check("constant_drag",
                          fmt::format("without friction the drag rises from the lowest velocity on; with friction a "
                                      "constant-drag regime at low v, ending near v = {}-{} (Froude estimates for "
                                      "S3), for almost the same range for every shape",
                                      num(s.fr_constant_end[0]), num(s.fr_constant_end[1])),
                          fmt::format("mu = {}", fmt_mu(mu)), mu, kNaN, c.main_depth);
    std::vector<std::string> vals;
    constant_drag_relations(s, mu, rows, ch, vals);
    ch.note = fmt::format("constant: |F_D - F_Y| <= max({} F_Y, {} sigma)", num(s.const_drag_tol), num(s.sigma));
    finish_check(ch, vals, out);
  }
}

// Per shape over lift_mid: the maximum F_L (and where), and the mean.
struct MidLift {
  ShapeValues maxv, meanv;
  std::map<std::string, std::string> at;
};

MidLift mid_lift(const std::map<double, ShapeValues>& byv, const Range& lift_mid) {
  MidLift m;
  for (const auto& shape : kAllShapes) {
    Value best;
    double vbest = kNaN, sum = 0, se2 = 0;
    int n = 0;
    bool errs = true;
    for (const auto& [v, vals] : byv) {
      if (!in_range(v, lift_mid) || !vals.count(shape)) continue;
      const Value& x = vals.at(shape);
      if (!best.ok() || x.mean > best.mean) {
        best = x;
        vbest = v;
      }
      sum += x.mean;
      if (x.has_err())
        se2 += x.err * x.err;
      else
        errs = false;
      ++n;
    }
    if (n == 0) continue;
    m.maxv[shape] = best;
    m.at[shape] = fmt::format("(v = {})", vlabel(vbest));
    m.meanv[shape] = {sum / n, errs ? std::sqrt(se2) / n : kNaN};
  }
  return m;
}

// Lift in the intermediate regime.
void lift_mid_checks(const Campaign& c, const Index& ix, std::vector<Check>& out) {
  const Settings& s = c.settings;
  for (const auto& [mu, byv] : ix.lift) {
    const MidLift m = mid_lift(byv, s.lift_mid);
    const auto cond = fmt::format("mu = {}, max over {} <= v <= {}", fmt_mu(mu), num(s.lift_mid[0]), num(s.lift_mid[1]));
    if (mu == 0)
      add_chain_check(out, "lift_mid_order",
                      "mu = 0: the maximum F_L in the intermediate regime is ordered " +
                          paper::printed(paper::ordering("lift_mid_order")),
                      cond, paper::ordering("lift_mid_order"), m.maxv, s.approx_tol, s.sigma, mu, kNaN, c.main_depth,
                      m.at);
    else
      add_chain_check(out, "lift_mid_group",
                      "mu > 0: the lift on S1, S2 and S4 is higher than on the other shapes in the intermediate regime "
                      "(compared: mean F_L over the regime)",
                      fmt::format("mu = {}, mean over {} <= v <= {}", fmt_mu(mu), num(s.lift_mid[0]), num(s.lift_mid[1])),
                      paper::ordering("lift_mid_group"), m.meanv, s.approx_tol, s.sigma, mu, kNaN, c.main_depth);
    add_chain_check(out, "lift_s2_max",
                    "the maximum F_L (intermediate regime) is highest for S2, with and without friction", cond,
                    paper::ordering("lift_s2_max"), m.maxv, s.approx_tol, s.sigma, mu, kNaN, c.main_depth, m.at);
  }
}

using LiftByV = std::map<double, ShapeValues>;

void lift_s7_s6_check(const Campaign& c, double mu, const LiftByV& byv, std::vector<Check>& out) {
  Check ch = open_check("lift_s7_s6", "S7 has a higher F_L than S6 (every mu; checked at every velocity)",
                        fmt::format("mu = {}", fmt_mu(mu)), mu, kNaN, c.main_depth);
  std::vector<std::string> vals;
  for (const auto& [v, vals_v] : byv)
    if (vals_v.count("S6") && vals_v.count("S7")) {
      ch.relations.push_back(
          greater(fmt::format("v={}: S7 > S6", vlabel(v)), vals_v.at("S7"), vals_v.at("S6"), c.settings.sigma));
      vals.push_back(fmt::format("v={}: {} vs {}", vlabel(v), pm(vals_v.at("S7")), pm(vals_v.at("S6"))));
    }
  finish_check(ch, vals, out);
}

void lift_s6_negative_check(const Campaign& c, double mu, const LiftByV& byv, std::vector<Check>& out) {
  const Settings& s = c.settings;
  Check ch = open_check(
      "lift_s6_negative",
      fmt::format("F_L on S6 is negative at low velocities ({} <= v <= {}), every mu", num(s.lift_low[0]), num(s.lift_low[1])),
      fmt::format("mu = {}", fmt_mu(mu)), mu, kNaN, c.main_depth);
  std::vector<std::string> vals;
  for (const auto& [v, vals_v] : byv)
    if (in_range(v, s.lift_low) && vals_v.count("S6")) {
      ch.relations.push_back(greater(fmt::format("v={}: 0 > F_L(S6)", vlabel(v)), Value{0.0, 0.0}, vals_v.at("S6"), s.sigma));
      vals.push_back(fmt::format("v={}: {}", vlabel(v), pm(vals_v.at("S6"))));
    }
  finish_check(ch, vals, out);
}

void lift_s2_peak_check(const Campaign& c, double mu, const LiftByV& byv, std::vector<Check>& out) {
  const Settings& s = c.settings;
  const double sg = s.sigma;
  Check ch = open_check("lift_s2_peak",
                        fmt::format("the lift on S2 is maximal near v = 12 (in [{}, {}]) and drops sharply after, "
                                    "every mu",
                                    num(s.s2_lift_peak[0]), num(s.s2_lift_peak[1])),
                        fmt::format("mu = {}", fmt_mu(mu)), mu, kNaN, c.main_depth);
  std::vector<std::pair<double, Value>> s2;
  for (const auto& [v, vals_v] : byv)
    if (vals_v.count("S2")) s2.push_back({v, vals_v.at("S2")});
  // Judged only when S2's velocities reach past both ends of the peak range.
  const bool spans = s2.size() >= 3 && s2.front().first < s.s2_lift_peak[0] && s2.back().first > s.s2_lift_peak[1];
  if (spans) {
    std::size_t k = 0;
    for (std::size_t i = 1; i < s2.size(); ++i)
      if (s2[i].second.mean > s2[k].second.mean) k = i;
    const double vp = s2[k].first;
    std::vector<std::string> near;
    for (const auto& [v, x] : s2)
      if (s2[k].second.mean - x.mean <= sg * std::hypot(err0(x), err0(s2[k].second))) near.push_back(vlabel(v));
    ch.relations.push_back(test(fmt::format("peak at v = {} in [{}, {}]", vlabel(vp), num(s.s2_lift_peak[0]),
                                            num(s.s2_lift_peak[1])),
                                in_range(vp, s.s2_lift_peak),
                                fmt::format("within {} sigma of the maximum: v = {}", num(sg), fmt::join(near, ", "))));
    if (k + 1 < s2.size())
      ch.relations.push_back(greater(fmt::format("drop: F_L(v={}) > F_L(v={})", vlabel(vp), vlabel(s2[k + 1].first)),
                                     s2[k].second, s2[k + 1].second, sg));
    else
      ch.relations.push_back(test("drop after the peak", false, "the peak is at the highest velocity"));
    ch.values = fmt::format("max F_L(S2) = {} at v = {}{}", pm(s2[k].second), vlabel(vp),
                            k + 1 < s2.size() ? fmt::format("; F_L(v={}) = {}", vlabel(s2[k + 1].first), pm(s2[k + 1].second)) : "");
  }
  ch.verdict = verdict_of(ch.relations);
  out.push_back(std::move(ch));
}

void lift_flat_mu0_check(const Campaign& c, double mu, const LiftByV& byv, std::vector<Check>& out) {
  const Settings& s = c.settings;
  Check ch = open_check("lift_flat_mu0",
                        fmt::format("mu = 0: F_L does not depend on v for {} <= v <= {}, every shape (slope of a line "
                                    "fit consistent with 0)",
                                    num(s.lift_flat_mu0[0]), num(s.lift_flat_mu0[1])),
                        "mu = 0", mu, kNaN, c.main_depth);
  std::vector<std::string> vals;
  for (const auto& shape : kAllShapes) {
    std::vector<double> v;
    std::vector<Value> l;
    for (const auto& [vv, vals_v] : byv)
      if (in_range(vv, s.lift_flat_mu0) && vals_v.count(shape)) {
        v.push_back(vv);
        l.push_back(vals_v.at(shape));
      }
    if (v.size() < 3) continue;
    try {
      const auto f = analysis::fit_line(v, means(l), errors_or_empty(l));
      const Value slope{f.slope, f.slope_err};
      ch.relations.push_back(approx(shape + ": dF_L/dv ≈ 0", slope, Value{0.0, 0.0}, 0.0, s.sigma));
      vals.push_back(fmt::format("{} slope {}", shape, pm(slope)));
    } catch (const Error&) {
    }
  }
  finish_check(ch, vals, out);
}

void velocity_checks(const Campaign& c, const std::vector<FitRow>& fits, std::vector<Check>& out) {
  const Index ix = build_index(c);
  drag_order_checks(c, ix, out);
  FitsByShape fit_of;
  for (const auto& f : fits)
    if (f.depth == c.main_depth) fit_of[f.mu][f.shape] = &f;
  yield_drag_checks(c, fit_of, out);
  constant_drag_checks(c, fit_of, out);
  lift_mid_checks(c, ix, out);
  for (const auto& [mu, byv] : ix.lift) {
    lift_s7_s6_check(c, mu, byv, out);
    lift_s6_negative_check(c, mu, byv, out);
    lift_s2_peak_check(c, mu, byv, out);
    if (mu == 0) lift_flat_mu0_check(c, mu, byv, out);
  }
}

using DepthByH = std::map<double, ShapeValues>;

void depth_spread_check(const Settings& s, double mu, double v, const std::string& base, const DepthByH& byh,
                        std::vector<Check>& out) {
  Check ch = open_check("depth_spread",
                        fmt::format("highest and lowest F_D at one depth differ by no more than {} % (of the lowest)",
                                    num(100 * s.depth_spread_max, 3)),
                        base, mu, v, kNaN);
  std::vector<std::string> vals;
  for (const auto& [h, sv] : byh) {
    std::string lo_s, hi_s;
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& [shape, x] : sv) {
      if (x.mean < lo) {
        lo = x.mean;
        lo_s = shape;
      }
      if (x.mean > hi) {
        hi = x.mean;
        hi_s = shape;
      }
    }
    if (sv.size() < 2 || !(lo > 0)) continue;
    const double spread = (hi - lo) / lo;
    ch.relations.push_back(test(fmt::format("h={}: spread {} %", vlabel(h), num(100 * spread, 3)),
                                spread <= s.depth_spread_max, fmt::format("{} highest, {} lowest", hi_s, lo_s)));
    vals.push_back(fmt::format("h={}: {} % ({} / {})", vlabel(h), num(100 * spread, 3), hi_s, lo_s));
  }
  finish_check(ch, vals, out);
}

void depth_lift_extremes_check(const Settings& s, double mu, double v, const std::string& base, const DepthByH& lifts,
                               std::vector<Check>& out) {
  Check ch = open_check("depth_lift_extremes", "S7 has the highest and S6 the lowest F_L at (almost) every depth", base,
                        mu, v, kNaN);
  int top = 0, bottom = 0, n = 0;
  for (const auto& [h, sv] : lifts) {
    if (!sv.count("S6") || !sv.count("S7")) continue;
    ++n;
    bool is_top = true, is_bottom = true;
    for (const auto& [shape, x] : sv) {
      if (shape != "S7") {
        ch.relations.push_back(greater(fmt::format("h={}: S7 > {}", vlabel(h), shape), sv.at("S7"), x, s.sigma));
        is_top = is_top && sv.at("S7").mean > x.mean;
      }
      if (shape != "S6") {
        ch.relations.push_back(greater(fmt::format("h={}: {} > S6", vlabel(h), shape), x, sv.at("S6"), s.sigma));
        is_bottom = is_bottom && x.mean > sv.at("S6").mean;
      }
    }
    top += is_top;
    bottom += is_bottom;
  }
  ch.values = fmt::format("S7 highest at {} of {} depths, S6 lowest at {} of {}", top, n, bottom, n);
  ch.verdict = verdict_of(ch.relations);
  out.push_back(std::move(ch));
}

// Orderings at each depth of every (mu, v) of the depth series.
void depth_order_checks(const Campaign& c, std::vector<Check>& out) {
  const Settings& s = c.settings;
  const Index ix = build_index(c);
  const std::string chain = paper::ordering("depth_drag_order");
  for (const auto& [key, byh] : ix.ddrag) {
    const auto [mu, v] = key;
    const auto base = fmt::format("mu = {}, v = {}", fmt_mu(mu), vlabel(v));
    for (const auto& [h, vals] : byh)
      add_chain_check(out, "depth_drag_order",
                      fmt::format("F_D at every depth (paper: mu = 0.1, v = 1 and 5): {}, the others within {} %",
                                  paper::printed(chain), num(100 * s.depth_approx_tol, 3)),
                      fmt::format("{}, h = {}", base, vlabel(h)), chain, vals, s.depth_approx_tol, s.sigma, mu, v, h);
    depth_spread_check(s, mu, v, base, byh, out);
    depth_lift_extremes_check(s, mu, v, base, ix.dlift.at(key), out);
  }
}

void depth_linear_check(const Settings& s, double mu, double v, const std::vector<const DepthRow*>& rs,
                        std::vector<Check>& out) {
  Check ch = open_check("depth_linear",
                        fmt::format("F_D increases linearly with h for every shape (b > 0 and R^2 >= {})", num(s.linear_r2_min)),
                        fmt::format("mu = {}, v = {}", fmt_mu(mu), vlabel(v)), mu, v, kNaN);
  std::vector<std::string> vals;
  for (const DepthRow* r : rs) {
    if (!r->drag_ok) continue;
    ch.relations.push_back(greater(r->shape + ": b > 0", Value{r->drag.slope, r->drag.slope_err}, Value{0.0, 0.0}, s.sigma));
    ch.relations.push_back(test(fmt::format("{}: R^2 = {} >= {}", r->shape, num(r->drag.r2, 4), num(s.linear_r2_min)),
                                r->drag.r2 >= s.linear_r2_min, ""));
    vals.push_back(fmt::format("{} b = {}, R^2 = {}", r->shape, pm(r->drag.slope, r->drag.slope_err), num(r->drag.r2, 4)));
  }
  finish_check(ch, vals, out);
}

// The paper states S6's lift slope only at v = 1 (flat) and v = 5 (falling).
void depth_lift_s6_check(const Settings& s, double mu, double v, const std::vector<const DepthRow*>& rs,
                         std::vector<Check>& out) {
  for (const DepthRow* r : rs) {
    if (r->shape != "S6" || !r->lift_ok) continue;
    const Value slope{r->lift.slope, r->lift.slope_err};
    Check l = open_check("depth_lift_s6",
                         "the lift on S6 varies little with depth at v = 1 and decreases with depth at v = 5",
                         fmt::format("mu = {}, v = {}", fmt_mu(mu), vlabel(v)), mu, v, kNaN);
    l.values = fmt::format("dF_L/dh (S6) = {}", pm(slope));
    if (std::fabs(v - 5.0) < 1e-9)
      l.relations.push_back(greater("0 > dF_L/dh", Value{0.0, 0.0}, slope, s.sigma));
    else if (std::fabs(v - 1.0) < 1e-9)
      l.relations.push_back(approx("dF_L/dh ≈ 0", slope, Value{0.0, 0.0}, 0.0, s.sigma));
    else
      continue;
    l.verdict = verdict_of(l.relations);
    out.push_back(std::move(l));
  }
}

void depth_checks(const Campaign& c, const std::vector<DepthRow>& rows, std::vector<Check>& out) {
  depth_order_checks(c, out);
  // Linearity and the lift slope of S6, from the depth fits.
  std::map<std::pair<double, double>, std::vector<const DepthRow*>> by;
  for (const auto& r : rows) by[{r.mu, r.velocity}].push_back(&r);
  for (const auto& [key, rs] : by) {
    depth_linear_check(c.settings, key.first, key.second, rs, out);
    depth_lift_s6_check(c.settings, key.first, key.second, rs, out);
  }
}

}  // namespace

const PaperTable1* paper1(const std::string& shape, double mu) {
  for (const auto& p : paper_table1())
    if (shape == p.shape && std::fabs(mu - p.mu) < 1e-12) return &p;
  return nullptr;
}

// ---------------------------------------------------------------- formatting

std::string num(double x, int digits) {
  if (!std::isfinite(x)) return std::isnan(x) ? "n/a" : (x > 0 ? "inf" : "-inf");
  return fmt::format("{:.{}g}", x, digits);
}

std::string pm(double mean, double err) {
  if (!std::isfinite(mean)) return "n/a";
  if (!(std::isfinite(err) && err > 0)) return num(mean, 4);
  const int e = static_cast<int>(std::floor(std::log10(err)));
  const int dec = std::clamp(1 - e, 0, 10);
  if (std::fabs(mean) >= 1e6 || (std::fabs(mean) < 1e-4 && mean != 0))
    return fmt::format("{:.3e} ± {:.2g}", mean, err);
  return fmt::format("{:.{}f} ± {:.{}f}", mean, dec, err, dec);
}

std::string pm(const Value& v) { return pm(v.mean, v.err); }

std::string to_string(RelationStatus s) {
  switch (s) {
    case RelationStatus::yes: return "yes";
    case RelationStatus::weak: return "weak";
    case RelationStatus::against: return "against";
    case RelationStatus::no: return "no";
  }
  return "?";
}

std::string to_string(CheckVerdict v) {
  switch (v) {
    case CheckVerdict::holds: return "holds";
    case CheckVerdict::consistent: return "consistent";
    case CheckVerdict::fails: return "fails";
    case CheckVerdict::no_data: return "no data";
  }
  return "?";
}

Analysis analyze_campaign(const Campaign& c) {
  Analysis a;
  // Table 1 / 2 rows: one per (shape, mu, depth) of the velocity series.
  std::map<std::tuple<std::string, double, double>, std::vector<const Point*>> groups;
  for (const auto& p : c.velocity) groups[{p.shape, p.mu, p.depth}].push_back(&p);
  for (auto& [k, pts] : groups) {
    std::sort(pts.begin(), pts.end(), [](const Point* x, const Point* y) { return x->velocity < y->velocity; });
    a.fits.push_back(fit_group(pts, c.settings));
  }
  // Depth fits: one per (shape, mu, velocity) of the depth series.
  std::map<std::tuple<std::string, double, double>, std::vector<const Point*>> dgroups;
  for (const auto& p : c.depth) dgroups[{p.shape, p.mu, p.velocity}].push_back(&p);
  for (auto& [k, pts] : dgroups) {
    DepthRow r;
    r.shape = std::get<0>(k);
    r.mu = std::get<1>(k);
    r.velocity = std::get<2>(k);
    std::vector<double> h;
    std::vector<Value> d, l;
    for (const Point* p : pts) {
      if (!p->steady) {
        ++r.excluded;
        continue;
      }
      h.push_back(p->h);
      d.push_back(p->F_D);
      l.push_back(p->F_L);
    }
    r.points = static_cast<int>(h.size());
    try {
      r.drag = analysis::fit_depth(h, means(d), errors_or_empty(d));
      r.drag_ok = true;
      r.lift = analysis::fit_line(h, means(l), errors_or_empty(l));
      r.lift_ok = true;
    } catch (const Error& e) {
      r.note = e.what();
    }
    a.depth.push_back(r);
  }
  velocity_checks(c, a.fits, a.checks);
  depth_checks(c, a.depth, a.checks);
  // Group the checks by id, in the order the ids first appear.
  std::map<std::string, std::size_t> first;
  for (std::size_t i = 0; i < a.checks.size(); ++i) first.emplace(a.checks[i].id, i);
  std::stable_sort(a.checks.begin(), a.checks.end(),
                   [&](const Check& x, const Check& y) { return first.at(x.id) < first.at(y.id); });
  return a;
}

}  // namespace dragdem::report

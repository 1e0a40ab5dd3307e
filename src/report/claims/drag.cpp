// The drag claims (section 3.1, l. 94-98): the orderings at low and high v,
// the yield drag, the constant-drag regime, alpha = F_D / v^2 and the
// failure of a single power law.
#include <fmt/format.h>

#include <cmath>

#include "analysis/fits.hpp"
#include "core/error.hpp"
#include "report/claims/kit.hpp"
#include "report/claims/verdict.hpp"

namespace dragdem::report {
namespace {
using namespace kit;

constexpr const char* kHigh = "S1 ~ S2 ~ S6 > S5 > S3 ~ S7 > S4";  // l. 98
constexpr const char* kLow = "S2 > S1 > S6 ~ S5 ~ S3 ~ S7 ~ S4";   // l. 98
constexpr const char* kYield = "S2 > S1 > S3 ~ S4 ~ S5 ~ S6 ~ S7";  // l. 94

// The lowest steady velocity of a friction: the yield velocity, whose drags
// yield_drag tests (drag_low leaves it out so that one run is one test).
double lowest_v(const std::map<double, ShapeValues>& byv) { return byv.empty() ? kNaN : byv.begin()->first; }

void drag_high(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  for (const auto& [mu, byv] : in.ix.drag)
    for (const auto& [v, vals] : byv)
      if (v > s.drag_high_above + 1e-9)
        add_chain_check(out, d, fmt::format("mu = {}, v = {}", fmt_mu(mu), vlabel(v)), kHigh, vals, s.approx_tol,
                        s.sigma, mu, v, in.c.main_depth);
}

void drag_low(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  for (const auto& [mu, byv] : in.ix.drag)
    for (const auto& [v, vals] : byv)
      if (v < s.drag_low_below - 1e-9 && v != lowest_v(byv))
        add_chain_check(out, d, fmt::format("mu = {}, v = {}", fmt_mu(mu), vlabel(v)), kLow, vals, s.approx_tol,
                        s.sigma, mu, v, in.c.main_depth);
}

void yield_drag(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  std::map<double, ShapeValues> fy;
  for (const auto& f : in.fits)
    if (f.depth == in.c.main_depth && f.F_Y.ok()) fy[f.mu][f.shape] = f.F_Y;
  for (const auto& [mu, vals] : fy)
    add_chain_check(out, d, fmt::format("mu = {}", fmt_mu(mu)), kYield, vals, s.approx_tol, s.sigma, mu, kNaN,
                    in.c.main_depth);
}

// F_Y raised by the tolerance of "nearly identical" (l. 94): a drag above it
// beyond sigma has left the constant regime.
Value raised(const Value& fy, double tol) { return {fy.mean * (1 + tol), fy.err * (1 + tol)}; }

// One shape at one friction: constant (≈ F_Y) at every v below the earliest
// end (l. 96) and risen after the latest (l. 184) with friction; risen below
// the earliest end without.
void constant_relations(const Settings& s, double mu, const std::string& shape, const FitRow& f,
                        const std::vector<std::pair<double, Value>>& pts, Check& ch, std::vector<std::string>& vals) {
  const double tol = s.const_drag_tol;
  const Value top = raised(f.F_Y, tol);
  std::vector<std::pair<double, Value>> below, after;
  for (const auto& [v, x] : pts) {
    if (v <= f.v_min + 1e-9) continue;
    if (v < s.constant_end[0] - 1e-9) below.push_back({v, x});
    if (v > s.constant_end[1] + 1e-9 && after.empty()) after.push_back({v, x});
  }
  if (mu > 0) {
    for (const auto& [v, x] : below)
      ch.relations.push_back(approx(fmt::format("{}: F_D(v={}) ≈ F_Y", shape, vlabel(v)), x, f.F_Y, tol, s.sigma, {shape}));
    for (const auto& [v, x] : after)
      ch.relations.push_back(
          greater(fmt::format("{}: F_D(v={}) > (1 + {}) F_Y", shape, vlabel(v), num(tol)), x, top, s.sigma, {shape}));
  } else if (!below.empty()) {
    const auto& [v, x] = below.back();
    ch.relations.push_back(
        greater(fmt::format("{}: F_D(v={}) > (1 + {}) F_Y", shape, vlabel(v), num(tol)), x, top, s.sigma, {shape}));
  }
  std::string tail;
  for (const auto& [v, x] : pts) tail += fmt::format("{}{}", tail.empty() ? "" : ", ", num(x.mean / f.F_Y.mean, 3));
  if (!pts.empty()) vals.push_back(fmt::format("{}: F_D / F_Y = {}", shape, tail));
}

void constant_drag(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  for (const auto& [mu, byv] : in.ix.drag) {
    Check ch = open_check(d, fmt::format("mu = {}", fmt_mu(mu)), mu, kNaN, in.c.main_depth);
    std::vector<std::string> vals;
    for (const auto& shape : kAllShapes) {
      const FitRow* f = fit_of(in, in.fits, shape, mu);
      if (!f || !f->F_Y.ok()) continue;
      constant_relations(s, mu, shape, *f, series_of(byv, shape), ch, vals);
    }
    ch.note = fmt::format("constant: F_D ≈ F_Y within {} %; velocities {}", num(100 * s.const_drag_tol, 3),
                          fmt::join([&] {
                            std::vector<std::string> v;
                            for (const auto& [vv, x] : byv) v.push_back(vlabel(vv));
                            return v;
                          }(), ", "));
    finish_check(ch, vals, out);
  }
}

// alpha at the two highest velocities above drag_high_above, per shape.
void alpha_constant(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  for (const auto& [mu, byv] : in.ix.drag) {
    Check ch = open_check(d, fmt::format("mu = {}", fmt_mu(mu)), mu, kNaN, in.c.main_depth);
    std::vector<std::string> vals;
    for (const auto& shape : kAllShapes) {
      std::vector<std::pair<double, Value>> hi;
      for (const auto& [v, x] : series_of(byv, shape))
        if (v > s.drag_high_above + 1e-9) hi.push_back({v, {x.mean / (v * v), x.err / (v * v)}});
      if (hi.size() < 2) continue;
      const auto& a = hi[hi.size() - 2];
      const auto& b = hi.back();
      ch.relations.push_back(approx(fmt::format("{}: alpha(v={}) ≈ alpha(v={})", shape, vlabel(a.first), vlabel(b.first)),
                                    a.second, b.second, s.approx_tol, s.sigma, {shape}));
      vals.push_back(fmt::format("{} alpha {} (v={}), {} (v={})", shape, pm(a.second), vlabel(a.first), pm(b.second),
                                 vlabel(b.first)));
    }
    finish_check(ch, vals, out);
  }
}

// A weighted power law F_D = c v^a over every steady v: rejected by its chi^2
// at the significance level when the log-log slope varies with v.
void drag_no_power_law(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  for (const auto& [mu, byv] : in.ix.drag) {
    Check ch = open_check(d, fmt::format("mu = {}", fmt_mu(mu)), mu, kNaN, in.c.main_depth);
    std::vector<std::string> vals;
    for (const auto& shape : kAllShapes) {
      std::vector<double> lv, lf, le;
      for (const auto& [v, x] : series_of(byv, shape))
        if (x.mean > 0 && x.has_err()) {
          lv.push_back(std::log(v));
          lf.push_back(std::log(x.mean));
          le.push_back(x.err / x.mean);
        }
      if (lv.size() < 4) continue;
      std::vector<double> ones(lv.size(), 1.0);
      const auto fit = analysis::linear_least_squares({ones, lv}, lf, le);
      const int dof = static_cast<int>(lv.size()) - 2;
      const double p = chi2_sf(fit.chi2, dof);
      Relation r = test(fmt::format("{}: one power law rejected", shape), p < family_alpha(s.sigma),
                        fmt::format("chi^2 = {} for {} degrees of freedom, p = {}", num(fit.chi2, 3), dof, num(p, 2)),
                        {shape});
      // The test can only establish the paper's statement; a power law that fits is not a contradiction.
      if (r.status == RelationStatus::no) {
        r.status = RelationStatus::unresolved;
        r.margin = 0;
        r.p_no = 1;
      }
      ch.relations.push_back(r);
      vals.push_back(fmt::format("{} slope {} (chi^2/dof = {})", shape, pm(fit.coef[1], fit.err[1]), num(fit.chi2 / dof, 3)));
    }
    finish_check(ch, vals, out);
  }
}

}  // namespace

std::vector<ClaimDef> drag_claims() {
  return {
      {"drag_low", Family::drag, 98,
       "\"At velocities lower than 1.23 (v/sqrt(dg) < 1.23), the trend is: F_D,S2 > F_D,S1 > F_D,S6 ≈ F_D,S5 ≈ F_D,S3 "
       "≈ F_D,S7 ≈ F_D,S4\"",
       "S2 > S1 > S6 ≈ S5 ≈ S3 ≈ S7 ≈ S4 at every sampled v < 1.23 but the lowest (that one is yield_drag's), every "
       "mu; ≈ within 7 % (l. 94) as an equivalence test",
       "steady points at 0.1 < v < 1.23 for several shapes", drag_low},
      {"drag_high", Family::drag, 98,
       "\"F_D,S1 ≈ F_D,S2 ≈ F_D,S6 > F_D,S5 > F_D,S3 ≈ F_D,S7 > F_D,S4 ... this trend is observed consistently for all "
       "velocities higher than 10 sqrt(dg), and for all mu\"",
       "S1 ≈ S2 ≈ S6 > S5 > S3 ≈ S7 > S4 at every sampled v > 10, every mu; ≈ within 7 % (l. 94)",
       "steady points at v > 10 for several shapes", drag_high},
      {"yield_drag", Family::drag, 94,
       "\"F_Y is highest for S2 followed by S1 for all mu. The other shapes have nearly identical yield drag (within "
       "seven percent of each other)\"",
       "F_Y (the drag at the lowest steady v, as the paper takes it): S2 > S1 > S3 ≈ S4 ≈ S5 ≈ S6 ≈ S7 per mu, ≈ within "
       "7 %",
       "a steady lowest velocity for several shapes", yield_drag},
      {"constant_drag", Family::drag, 96,
       "\"without friction, the drag increases gradually with v ... in the presence of friction ... we observe a "
       "constant drag regime at low velocities\"; it persists until v ≈ 1.12-1.23 (l. 96); regime I, \"the drag is "
       "constant\", is \"1<v/sqrt(dg)<4\" (l. 184); \"the constant drag regime occurs for almost the same velocity "
       "range for all the shapes\"",
       "per shape: with friction F_D ≈ F_Y within 7 % (l. 94) at every v above the lowest and below 1.12 (l. 96), and "
       "F_D > 1.07 F_Y at the first v above 4 (l. 184: the regime has ended); without friction F_D > 1.07 F_Y at the "
       "highest v below 1.12",
       "several velocities below 1.12 and one above 4", constant_drag},
      {"alpha_constant", Family::drag, 98,
       "\"This can be observed in the insets of Fig. 3 where alpha = F_D/v^2 approaches a constant value\"",
       "per shape and mu: alpha at the two highest sampled v > 10 ≈ within 7 % (l. 94)",
       "two steady velocities above 10", alpha_constant},
      {"drag_no_power_law", Family::drag, 98,
       "\"The slope of the curve on the log-log plot seems to be varying with v suggesting that, for some constant a, "
       "F_D ∝ v^a is not valid\"",
       "per shape and mu: a weighted power law F_D = c v^a over every steady v is rejected by its chi^2 at the "
       "significance level (a power law that fits is unresolved, not a contradiction)",
       "at least 4 steady velocities with errors", drag_no_power_law},
  };
}

}  // namespace dragdem::report

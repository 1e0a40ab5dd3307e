// The lift claims (section 3.3, l. 203-220): orderings of the maximum lift,
// S2's peak, S6's negative lift, S7 against S6, flat and saturating lifts.
#include <fmt/format.h>

#include <cmath>

#include "core/error.hpp"
#include "report/claims/kit.hpp"

namespace dragdem::report {
namespace {
using namespace kit;

using Series = std::vector<std::pair<double, Value>>;

constexpr const char* kMidOrder = "S2 > S1 > S4 > S7 > S3 > S5 > S6";  // l. 203 (F_D,S5 read as F_L,S5)
constexpr const char* kMidGroup = "{S1,S2,S4} > {S3,S5,S6,S7}";       // l. 216
constexpr const char* kS2Max = "{S2} > {S1,S3,S4,S5,S6,S7}";          // l. 220

// The mean of a series over a regime, its error sqrt(sum err^2) / n.
Value mean_where(const Series& s, const Range& r) {
  double sum = 0, e2 = 0;
  int n = 0;
  bool errs = true;
  for (const auto& [v, x] : s)
    if (in_open(v, r)) {
      sum += x.mean;
      errs = errs && x.has_err();
      e2 += x.has_err() ? x.err * x.err : 0.0;
      ++n;
    }
  if (n == 0) return {};
  return {sum / n, errs ? std::sqrt(e2) / n : kNaN};
}

// Per shape at one mu: the maximum over the intermediate regime, its v, the mean.
struct Mid {
  ShapeValues maxv, meanv;
  std::map<std::string, std::string> at;
};
Mid mid_of(const std::map<double, ShapeValues>& byv, const Range& mid) {
  Mid m;
  for (const auto& shape : kAllShapes) {
    const Series s = series_of(byv, shape);
    double at = kNaN;
    Value best;
    if (!max_where(s, [&](double v) { return in_open(v, mid); }, at, best)) continue;
    m.maxv[shape] = best;
    m.at[shape] = fmt::format("(v = {})", vlabel(at));
    m.meanv[shape] = mean_where(s, mid);
  }
  return m;
}

std::string mid_condition(double mu, const Range& r, const char* what) {
  return fmt::format("mu = {}, {} over {} < v < {}", fmt_mu(mu), what, num(r[0]), num(r[1]));
}

void lift_mid_order(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  const auto it = in.ix.lift.find(0.0);
  if (it == in.ix.lift.end()) return;
  const Mid m = mid_of(it->second, s.lift_mid);
  add_chain_check(out, d, mid_condition(0.0, s.lift_mid, "max"), kMidOrder, m.maxv, s.approx_tol, s.sigma, 0.0, kNaN,
                  in.c.main_depth, m.at);
  // "a maximum in F_L for all intruder shapes is observed in the intermediate velocity regime"
  Check& ch = out.back();
  for (const auto& [shape, best] : m.maxv) {
    double at = kNaN;
    Value outside;
    if (max_where(series_of(it->second, shape), [&](double v) { return !in_open(v, s.lift_mid); }, at, outside))
      ch.relations.push_back(greater(fmt::format("{}: max in regime > max elsewhere (v={})", shape, vlabel(at)), best,
                                     outside, s.sigma, {shape}));
  }
  ch.verdict = verdict_of(ch.relations);
}

void lift_s2_max(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  for (const auto& [mu, byv] : in.ix.lift) {
    const Mid m = mid_of(byv, s.lift_mid);
    add_chain_check(out, d, mid_condition(mu, s.lift_mid, "max"), kS2Max, m.maxv, s.approx_tol, s.sigma, mu, kNaN,
                    in.c.main_depth, m.at);
  }
}

void lift_mid_group(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  for (const auto& [mu, byv] : in.ix.lift)
    if (mu > 0)
      add_chain_check(out, d, mid_condition(mu, s.lift_mid, "mean"), kMidGroup, mid_of(byv, s.lift_mid).meanv,
                      s.approx_tol, s.sigma, mu, kNaN, in.c.main_depth);
}

void lift_s7_s6(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  for (const auto& [mu, byv] : in.ix.lift) {
    Check ch = open_check(d, fmt::format("mu = {}", fmt_mu(mu)), mu, kNaN, in.c.main_depth);
    std::vector<std::string> vals;
    for (const auto& [v, x] : byv)
      if (x.count("S6") && x.count("S7")) {
        ch.relations.push_back(greater(fmt::format("v={}: S7 > S6", vlabel(v)), x.at("S7"), x.at("S6"),
                                       in.c.settings.sigma, {"S6", "S7"}));
        vals.push_back(fmt::format("v={}: {} vs {}", vlabel(v), pm(x.at("S7")), pm(x.at("S6"))));
      }
    finish_check(ch, vals, out);
  }
}

void lift_s6_negative(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  for (const auto& [mu, byv] : in.ix.lift) {
    Check ch = open_check(d, fmt::format("mu = {}", fmt_mu(mu)), mu, kNaN, in.c.main_depth);
    std::vector<std::string> vals;
    for (const auto& [v, x] : series_of(byv, "S6"))
      if (in_open(v, s.lift_low)) {
        ch.relations.push_back(greater(fmt::format("v={}: 0 > F_L(S6)", vlabel(v)), Value{0.0, 0.0}, x, s.sigma, {"S6"}));
        vals.push_back(fmt::format("v={}: {}", vlabel(v), pm(x)));
      }
    finish_check(ch, vals, out);
  }
}

// S2's maximum at the sampled velocity nearest 12 (within s2_lift_peak): above every other v, and the next one.
void lift_s2_peak(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  for (const auto& [mu, byv] : in.ix.lift) {
    Check ch = open_check(d, fmt::format("mu = {}", fmt_mu(mu)), mu, kNaN, in.c.main_depth);
    const Series s2 = series_of(byv, "S2");
    std::size_t k = s2.size();
    for (std::size_t i = 0; i < s2.size(); ++i)
      if (in_range(s2[i].first, s.s2_lift_peak) &&
          (k == s2.size() || std::fabs(s2[i].first - 12) < std::fabs(s2[k].first - 12)))
        k = i;
    // Judged only when S2 has velocities on both sides of the peak.
    if (k < s2.size() && k > 0 && k + 1 < s2.size()) {
      for (std::size_t i = 0; i < s2.size(); ++i)
        if (i != k)
          ch.relations.push_back(greater(fmt::format("F_L(v={}) > F_L(v={})", vlabel(s2[k].first), vlabel(s2[i].first)),
                                         s2[k].second, s2[i].second, s.sigma, {"S2"}));
      ch.values = fmt::format("F_L(S2) = {} at v = {}; {} at v = {}", pm(s2[k].second), vlabel(s2[k].first),
                              pm(s2[k + 1].second), vlabel(s2[k + 1].first));
    }
    finish_check(ch, {}, out);
  }
}

void lift_flat_mu0(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  const auto it = in.ix.lift.find(0.0);
  if (it == in.ix.lift.end()) return;
  Check ch = open_check(d, "mu = 0", 0.0, kNaN, in.c.main_depth);
  std::vector<std::string> vals;
  for (const auto& shape : kAllShapes) {
    Series pts;
    for (const auto& p : series_of(it->second, shape))
      if (in_open(p.first, s.lift_flat_mu0)) pts.push_back(p);
    if (pts.size() < 3) continue;
    std::string val;
    ch.relations.push_back(flat_relation(shape, "v", pts, s.approx_tol, s.sigma, val));
    vals.push_back(val);
  }
  finish_check(ch, vals, out);
}

// l. 209: S3, S5 and S7 at mu = 0 over every v: the largest and smallest lift ≈ within 7 %.
void lift_little_variation_mu0(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  const auto it = in.ix.lift.find(0.0);
  if (it == in.ix.lift.end()) return;
  Check ch = open_check(d, "mu = 0, every v", 0.0, kNaN, in.c.main_depth);
  std::vector<std::string> vals;
  for (const char* shape : {"S3", "S5", "S7"}) {
    const Series pts = series_of(it->second, shape);
    if (pts.size() < 2) continue;
    auto lo = pts.front(), hi = pts.front();
    for (const auto& p : pts) {
      if (p.second.mean < lo.second.mean) lo = p;
      if (p.second.mean > hi.second.mean) hi = p;
    }
    ch.relations.push_back(approx(fmt::format("{}: max (v={}) ≈ min (v={})", shape, vlabel(hi.first), vlabel(lo.first)),
                                  hi.second, lo.second, s.approx_tol, s.sigma, {shape}));
    vals.push_back(fmt::format("{} {} .. {}", shape, pm(lo.second), pm(hi.second)));
  }
  finish_check(ch, vals, out);
}

// l. 203, 209: "saturates for most of the shapes" in the high regime: the two
// highest v there ≈ within 7 %, established for more than half the shapes.
void lift_saturates(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  for (const auto& [mu, byv] : in.ix.lift) {
    Check ch = open_check(d, fmt::format("mu = {}", fmt_mu(mu)), mu, kNaN, in.c.main_depth);
    std::vector<std::string> vals;
    int yes = 0, no = 0, n = 0;
    std::vector<std::string> counted;
    for (const auto& shape : kAllShapes) {
      Series hi;
      for (const auto& p : series_of(byv, shape))
        if (in_open(p.first, s.lift_high)) hi.push_back(p);
      if (hi.size() < 2) {
        ch.missing.push_back(shape);
        continue;
      }
      const auto& a = hi[hi.size() - 2];
      const auto& b = hi.back();
      const Relation r = approx(shape, a.second, b.second, s.approx_tol, s.sigma, {shape});
      yes += r.status == RelationStatus::yes;
      no += r.status == RelationStatus::no;
      ++n;
      counted.push_back(shape);
      vals.push_back(fmt::format("{} {} (v={}) {} (v={}): {}", shape, pm(a.second), vlabel(a.first), pm(b.second),
                                 vlabel(b.first), to_string(r.status)));
    }
    if (n > 0)
      ch.relations.push_back(count_of("most shapes saturate", yes, no, n, n / 2 + 1,
                                      fmt::format("{} of {} saturated, {} not (need {})", yes, n, no, n / 2 + 1),
                                      counted));
    finish_check(ch, vals, out);
  }
}

// l. 209: "the decrease of F_L beyond a certain v for shapes S1, S2 and S4": the maximum above the last value.
void lift_decline(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  for (const auto& [mu, byv] : in.ix.lift) {
    Check ch = open_check(d, fmt::format("mu = {}", fmt_mu(mu)), mu, kNaN, in.c.main_depth);
    std::vector<std::string> vals;
    for (const char* shape : {"S1", "S2", "S4"}) {
      const Series pts = series_of(byv, shape);
      if (pts.size() < 3) continue;
      const auto& last = pts.back();
      double at = kNaN;
      Value best;
      max_where(pts, [&](double v) { return v < last.first; }, at, best);
      ch.relations.push_back(
          greater(fmt::format("{}: F_L(v={}) > F_L(v={})", shape, vlabel(at), vlabel(last.first)), best, last.second,
                  s.sigma, {shape}));
      vals.push_back(fmt::format("{} max {} (v={}), last {}", shape, pm(best), vlabel(at), pm(last.second)));
    }
    finish_check(ch, vals, out);
  }
}

// l. 218: mu = 0.1, S7's lift is largest in the low regime.
void lift_s7_low_max(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  const auto it = in.ix.lift.find(0.1);
  if (it == in.ix.lift.end()) return;
  Check ch = open_check(d, "mu = 0.1", 0.1, kNaN, in.c.main_depth);
  const Series pts = series_of(it->second, "S7");
  double at_lo = kNaN, at_hi = kNaN;
  Value lo, hi;
  const bool a = max_where(pts, [&](double v) { return in_open(v, s.lift_low); }, at_lo, lo);
  const bool b = max_where(pts, [&](double v) { return !in_open(v, s.lift_low); }, at_hi, hi);
  if (a && b) {
    ch.relations.push_back(greater(fmt::format("max low (v={}) > max elsewhere (v={})", vlabel(at_lo), vlabel(at_hi)), lo,
                                   hi, s.sigma, {"S7"}));
    ch.values = fmt::format("S7 {} at v = {}; {} at v = {}", pm(lo), vlabel(at_lo), pm(hi), vlabel(at_hi));
  }
  finish_check(ch, {}, out);
}

// l. 216: mu = 0.5, S3 and S5 lift more in the low regime than in the high one.
void lift_mu05_low_high(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  const auto it = in.ix.lift.find(0.5);
  if (it == in.ix.lift.end()) return;
  Check ch = open_check(d, "mu = 0.5", 0.5, kNaN, in.c.main_depth);
  std::vector<std::string> vals;
  for (const char* shape : {"S3", "S5"}) {
    const Series pts = series_of(it->second, shape);
    const Value lo = mean_where(pts, s.lift_low), hi = mean_where(pts, s.lift_high);
    if (!lo.ok() || !hi.ok()) continue;
    ch.relations.push_back(greater(std::string(shape) + ": mean low > mean high", lo, hi, s.sigma, {shape}));
    vals.push_back(fmt::format("{} {} (low) {} (high)", shape, pm(lo), pm(hi)));
  }
  finish_check(ch, vals, out);
}

}  // namespace

std::vector<ClaimDef> lift_claims() {
  return {
      {"lift_mid_order", Family::lift, 203,
       "\"For mu=0.0, a maximum in F_L for all intruder shapes is observed in the intermediate velocity regime and is "
       "ordered as follows: F_L,S2 > F_L,S1 > F_L,S4 > F_L,S7 > F_L,S3 > F_D,S5 > F_L,S6\" (F_D,S5 printed for F_L,S5)",
       "mu = 0: per shape the maximum F_L over 6 < v < 14 (l. 203) in that order, and above the largest F_L outside "
       "the regime",
       "mu = 0 and steady points in 6 < v < 14 and outside", lift_mid_order, {0.0}},
      {"lift_s2_max", Family::lift, 220,
       "\"For both frictional and frictionless systems, the maximum F_L is observed for S2 (rectangle) in the "
       "intermediate velocity regime\"",
       "{S2} > {the others} on the maximum F_L over 6 < v < 14, every mu", "steady points in 6 < v < 14", lift_s2_max},
      {"lift_mid_group", Family::lift, 216,
       "\"For systems with friction coefficients mu=0.1 and 0.5, the lift force on S1, S2 and S4 is higher than on "
       "the other shapes in the intermediate velocity regime\"",
       "{S1,S2,S4} > {S3,S5,S6,S7} on the mean F_L over 6 < v < 14, each mu > 0",
       "mu > 0 and steady points in 6 < v < 14", lift_mid_group, {0.1, 0.5}},
      {"lift_s7_s6", Family::lift, 218, "\"The S7 has higher F_L than the S6 for all the friction coefficients\"",
       "S7 > S6 at every sampled v, every mu", "S6 and S7 at common velocities", lift_s7_s6, {0.0, 0.1, 0.5}, {"S6", "S7"}},
      {"lift_s6_negative", Family::lift, 209,
       "\"a negative F_L is observed for an equilateral triangle with its edge pointing opposite to its direction of "
       "motion (S6) in the low velocity regime\" (low: \"0.1<v/sqrt(dg)<4\", l. 203)",
       "0 > F_L(S6) at every sampled 0.1 <= v < 4 (the paper's open range; 0.1 is its lowest velocity), every mu",
       "S6 at 0.1 <= v < 4", lift_s6_negative, {0.0, 0.1, 0.5}, {"S6"}},
      {"lift_s2_peak", Family::lift, 203,
       "\"In both frictional and frictionless systems the maximum lift force for this shape [S2] is observed at "
       "v/sqrt(dg)=12 followed by a sharp decrease\"",
       "F_L(S2) at the sampled v nearest 12 (in s2_lift_peak) above F_L(S2) at every other v, the next one included, "
       "every mu",
       "S2 at velocities below, at and above 12", lift_s2_peak, {0.0, 0.1, 0.5}, {"S2"}},
      {"lift_flat_mu0", Family::lift, 220,
       "\"independence of F_L on the intruder's velocity in the range 0.1<v/sqrt(dg)<2 for mu=0.0 for all the shapes\"",
       "mu = 0, per shape: the change of a line fitted to F_L over 0.1 <= v < 2 ≈ 0 within 7 % (l. 94) of the larger "
       "fitted end, as an equivalence test",
       "mu = 0 and at least 3 velocities in 0.1 <= v < 2", lift_flat_mu0, {0.0}},
      {"lift_little_variation_mu0", Family::lift, 209,
       "\"The lift force on the equilateral triangle S7 ..., disc S3, and ellipse major S5 shapes varies little with "
       "v for mu=0.0\"",
       "mu = 0: the largest and smallest F_L over every v ≈ within 7 %, for S3, S5 and S7",
       "mu = 0 and several velocities of S3, S5, S7", lift_little_variation_mu0, {0.0}, {"S3", "S5", "S7"}},
      {"lift_saturates", Family::lift, 209,
       "\"For most of the shapes F_L saturates in the third regime\" (l. 203); \"the lift force saturates for most of "
       "the shapes in higher velocity regime\" (l. 209)",
       "per mu: F_L at the two highest sampled v in 14 < v <= 20 ≈ within 7 %, established for more than half the "
       "shapes (\"most\")",
       "two steady velocities above 14", lift_saturates, {0.0, 0.1, 0.5}, {}},
      {"lift_decline", Family::lift, 209,
       "\"This flow detachment plays an important role in the decrease of F_L beyond a certain v for shapes S1 "
       "(square), S2 (rectangle) and S4 (ellipse ...)\"",
       "S1, S2, S4, every mu: the largest F_L below the highest v above F_L at the highest v",
       "at least 3 steady velocities", lift_decline, {0.0, 0.1, 0.5}, {"S1", "S2", "S4"}},
      {"lift_s7_low_max", Family::lift, 218,
       "\"For mu=0.1 the lift force was maximum at low velocity regime for the S7 with gradually saturating at higher "
       "velocity\"",
       "mu = 0.1: S7's largest F_L over 0.1 <= v < 4 above its largest F_L elsewhere", "S7 at mu = 0.1",
       lift_s7_low_max, {0.1}, {"S7"}},
      {"lift_mu05_low_high", Family::lift, 216,
       "\"for mu=0.5 the lift force is higher for S3 and S5, in the low velocity regime and then gradually saturates "
       "in the high velocity regime\"",
       "mu = 0.5: S3 and S5's mean F_L over 0.1 <= v < 4 above their mean over 14 < v <= 20",
       "S3, S5 at mu = 0.5, low and high velocities", lift_mu05_low_high, {0.5}, {"S3", "S5"}},
      {"lift_mu01_little_variation", Family::lift, 216,
       "\"The lift force on shapes S3, S5, and S6 show little variation for mu=0.1 for a range of v\"",
       "not testable as printed", "the range of v, which the paper does not print", nullptr, {0.1}},
      {"lift_s6_small", Family::lift, 216,
       "\"Unlike the other shapes the net lift force on S6 is small for all values of mu\"", "not testable as printed",
       "a scale for \"small\", which the paper does not give", nullptr},
  };
}

}  // namespace dragdem::report

// The depth claims (section 3.4, l. 225-227): the drag ordering and spread
// at each depth, the drag linear in and proportional to h, and the lift
// against depth.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "report/claims/kit.hpp"
#include "report/claims/verdict.hpp"

namespace dragdem::report {
namespace {
using namespace kit;

using Series = std::vector<std::pair<double, Value>>;
using ByH = std::map<double, ShapeValues>;

constexpr const char* kDepthOrder = "S2 > S1 > S4 ~ S7 ~ S3 ~ S5 ~ S6";  // l. 225

std::string base(double mu, double v) { return fmt::format("mu = {}, v = {}", fmt_mu(mu), vlabel(v)); }

Series depth_series(const ByH& byh, const std::string& shape) {
  Series s;
  for (const auto& [h, vals] : byh)
    if (vals.count(shape) && vals.at(shape).ok()) s.push_back({h, vals.at(shape)});
  return s;
}

// Where a depth point is the same runs as the velocity series' point, the
// two claims test one measurement: said in the note.
std::string shared_runs(const ClaimInput& in, double mu, double v, double h) {
  int same = 0, n = 0;
  for (const auto& [key, dirs] : in.ix.ddirs) {
    const auto& [m, vv, hh, shape] = key;
    if (m != mu || vv != v || hh != h) continue;
    ++n;
    const auto it = in.ix.vdirs.find({mu, v, h, shape});
    same += it != in.ix.vdirs.end() && it->second == dirs;
  }
  return same ? fmt::format("{} of {} points are the same runs as the velocity series' (drag_low, drag_high)", same, n)
              : "";
}

void depth_drag_order(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  for (const auto& [key, byh] : in.ix.ddrag)
    for (const auto& [h, vals] : byh) {
      add_chain_check(out, d, fmt::format("{}, h = {}", base(key.first, key.second), vlabel(h)), kDepthOrder, vals,
                      s.depth_approx_tol, s.sigma, key.first, key.second, h);
      const std::string shared = shared_runs(in, key.first, key.second, h);
      if (!shared.empty()) out.back().note += (out.back().note.empty() ? "" : "; ") + shared;
    }
}

// (highest - lowest) / highest at one depth, with its error, against 25 %.
void depth_spread(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  for (const auto& [key, byh] : in.ix.ddrag) {
    Check ch = open_check(d, base(key.first, key.second), key.first, key.second, kNaN);
    std::vector<std::string> vals;
    for (const auto& [h, sv] : byh) {
      for (const auto& shape : kAllShapes)
        if (!sv.count(shape) && std::find(ch.missing.begin(), ch.missing.end(), shape) == ch.missing.end())
          ch.missing.push_back(shape);
      if (sv.size() < 2) continue;
      auto lo = sv.begin(), hi = sv.begin();
      for (auto it = sv.begin(); it != sv.end(); ++it) {
        if (it->second.mean < lo->second.mean) lo = it;
        if (it->second.mean > hi->second.mean) hi = it;
      }
      if (!(hi->second.mean > 0)) continue;
      const double q = lo->second.mean / hi->second.mean;
      const double rl = lo->second.has_err() ? lo->second.err / lo->second.mean : 0.0;
      const double rh = hi->second.has_err() ? hi->second.err / hi->second.mean : 0.0;
      const Value spread{1 - q, q * std::hypot(rl, rh)};
      ch.relations.push_back(at_most(fmt::format("h={}: ({} - {}) / {} <= {}", vlabel(h), hi->first, lo->first,
                                                 hi->first, num(s.depth_spread_max)),
                                     spread, s.depth_spread_max, s.sigma, {hi->first, lo->first}));
      vals.push_back(fmt::format("h={}: {} % ({} / {})", vlabel(h), pm(100 * spread.mean, 100 * spread.err), hi->first,
                                 lo->first));
    }
    finish_check(ch, vals, out);
  }
}

// b > 0, and the straight line not rejected by its chi^2.
void depth_linear(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  std::map<std::pair<double, double>, Check> by;
  for (const auto& r : in.depth) {
    if (!r.drag_ok) continue;
    auto it = by.find({r.mu, r.velocity});
    if (it == by.end())
      it = by.emplace(std::make_pair(r.mu, r.velocity), open_check(d, base(r.mu, r.velocity), r.mu, r.velocity, kNaN)).first;
    Check& ch = it->second;
    ch.relations.push_back(greater(r.shape + ": b > 0", Value{r.drag.slope, r.drag.slope_err}, Value{0.0, 0.0}, s.sigma,
                                   {r.shape}));
    const int dof = static_cast<int>(r.drag.n) - 2;
    if (dof > 0) {
      const double p = chi2_sf(r.drag.chi2, dof);
      Relation lin = test(fmt::format("{}: a line fits (chi^2 = {}, {} dof)", r.shape, num(r.drag.chi2, 3), dof),
                          p >= family_alpha(s.sigma), fmt::format("p = {}", num(p, 2)), {r.shape});
      lin.p_no = p;
      ch.relations.push_back(lin);
    }
    ch.values += fmt::format("{}{} b = {}, chi^2/dof = {}", ch.values.empty() ? "" : "; ", r.shape,
                             pm(r.drag.slope, r.drag.slope_err), dof > 0 ? num(r.drag.chi2 / dof, 3) : "n/a");
  }
  for (auto& [k, ch] : by) finish_check(ch, {}, out);
}

// F_D / h at the shallowest and deepest depth ≈ within 5 % (l. 225).
void depth_proportional(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  std::map<std::tuple<double, double, std::string>, std::vector<const Point*>> by;
  for (const auto& p : in.c.depth)
    if (p.steady && p.F_D.ok() && p.h > 0) by[{p.mu, p.velocity, p.shape}].push_back(&p);
  std::map<std::pair<double, double>, Check> checks;
  for (auto& [key, pts] : by) {
    const auto& [mu, v, shape] = key;
    if (pts.size() < 2) continue;
    std::sort(pts.begin(), pts.end(), [](const Point* a, const Point* b) { return a->h < b->h; });
    auto per_h = [](const Point* p) { return Value{p->F_D.mean / p->h, p->F_D.err / p->h}; };
    auto it = checks.find({mu, v});
    if (it == checks.end()) it = checks.emplace(std::make_pair(mu, v), open_check(d, base(mu, v), mu, v, kNaN)).first;
    const Value a = per_h(pts.front()), b = per_h(pts.back());
    it->second.relations.push_back(approx(fmt::format("{}: F_D/h (h={}) ≈ F_D/h (h={})", shape, num(pts.front()->h, 3),
                                                      num(pts.back()->h, 3)),
                                          a, b, s.depth_approx_tol, s.sigma, {shape}));
    it->second.values += fmt::format("{}{} {} .. {}", it->second.values.empty() ? "" : "; ", shape, pm(a), pm(b));
  }
  for (auto& [k, ch] : checks) finish_check(ch, {}, out);
}

// S7 above every other shape and S6 below, at all depths but at most one ("almost at all the depths").
void depth_lift_extremes(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  for (const auto& [key, byh] : in.ix.dlift) {
    Check ch = open_check(d, base(key.first, key.second), key.first, key.second, kNaN);
    int n = 0, top_yes = 0, top_no = 0, bot_yes = 0, bot_no = 0;
    for (const auto& [h, sv] : byh) {
      if (!sv.count("S6") || !sv.count("S7") || sv.size() < 3) continue;
      ++n;
      bool ty = true, tn = false, by = true, bn = false;
      for (const auto& [shape, x] : sv) {
        if (shape != "S7") {
          const auto r = greater("", sv.at("S7"), x, s.sigma);
          ty = ty && r.status == RelationStatus::yes;
          tn = tn || r.status == RelationStatus::no;
        }
        if (shape != "S6") {
          const auto r = greater("", x, sv.at("S6"), s.sigma);
          by = by && r.status == RelationStatus::yes;
          bn = bn || r.status == RelationStatus::no;
        }
      }
      top_yes += ty, top_no += tn, bot_yes += by, bot_no += bn;
    }
    if (n > 0) {
      const int need = std::max(1, n - 1);
      ch.relations.push_back(count_of("S7 highest", top_yes, top_no, n, need,
                                      fmt::format("at {} of {} depths, below another at {} (need {})", top_yes, n, top_no, need),
                                      {"S7"}));
      ch.relations.push_back(count_of("S6 lowest", bot_yes, bot_no, n, need,
                                      fmt::format("at {} of {} depths, above another at {} (need {})", bot_yes, n, bot_no, need),
                                      {"S6"}));
      ch.values = fmt::format("S7 highest at {} of {} depths (contradicted at {}), S6 lowest at {} (contradicted at {})",
                              top_yes, n, top_no, bot_yes, bot_no);
    }
    finish_check(ch, {}, out);
  }
}

// The lift of one shape against depth: flat (v = 1) or falling (v = 5) for S6.
void depth_lift_s6(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  for (const auto& [key, byh] : in.ix.dlift) {
    const double v = key.second;
    const Series pts = depth_series(byh, "S6");
    if (pts.size() < 3 || (std::fabs(v - 1) > 1e-9 && std::fabs(v - 5) > 1e-9)) continue;
    Check ch = open_check(d, base(key.first, v), key.first, v, kNaN);
    std::string val;
    const Relation flat = flat_relation("S6", "h", pts, s.depth_approx_tol, s.sigma, val);
    if (std::fabs(v - 5) < 1e-9)
      ch.relations.push_back(greater("S6: 0 > change of F_L", Value{0.0, 0.0}, flat.a, s.sigma, {"S6"}));
    else
      ch.relations.push_back(flat);
    finish_check(ch, {val}, out);
  }
}

// l. 227 at v = 1: S3, S4, S5 flat; S1, S2 rising; S7 rising and then saturating.
void depth_lift_v1(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  for (const auto& [key, byh] : in.ix.dlift) {
    if (std::fabs(key.second - 1) > 1e-9) continue;
    Check ch = open_check(d, base(key.first, key.second), key.first, key.second, kNaN);
    std::vector<std::string> vals;
    for (const char* shape : {"S3", "S4", "S5"}) {
      const Series pts = depth_series(byh, shape);
      if (pts.size() < 3) continue;
      std::string val;
      ch.relations.push_back(flat_relation(shape, "h", pts, s.depth_approx_tol, s.sigma, val));
      vals.push_back(val);
    }
    for (const char* shape : {"S1", "S2", "S7"}) {
      const Series pts = depth_series(byh, shape);
      if (pts.size() < 3) continue;
      ch.relations.push_back(greater(fmt::format("{}: F_L(h={}) > F_L(h={})", shape, vlabel(pts.back().first),
                                                 vlabel(pts.front().first)),
                                     pts.back().second, pts.front().second, s.sigma, {shape}));
      vals.push_back(fmt::format("{} {} .. {}", shape, pm(pts.front().second), pm(pts.back().second)));
      if (std::string(shape) == "S7")
        ch.relations.push_back(approx(fmt::format("S7: F_L(h={}) ≈ F_L(h={})", vlabel(pts[pts.size() - 2].first),
                                                  vlabel(pts.back().first)),
                                      pts[pts.size() - 2].second, pts.back().second, s.depth_approx_tol, s.sigma, {"S7"}));
    }
    finish_check(ch, vals, out);
  }
}

}  // namespace

std::vector<ClaimDef> depth_claims() {
  return {
      {"depth_drag_order", Family::depth, 225,
       "\"The F_D for the various h/d at v/sqrt(dg)=1 and mu=0.1 can be ordered as: F_D,S2 > F_D,S1 > F_D,S4 ≈ "
       "F_D,S7 ≈ F_D,S3 ≈ F_D,S5 ≈ F_D,S6. The same trend is also observed for v/sqrt(dg)=5\"; the others \"have "
       "identical F_D within five percent of each other at a particular depth\"",
       "that chain at every depth of every (mu, v) of the depth series, ≈ within 5 % as an equivalence test",
       "a depth series with several shapes", depth_drag_order, {0.1}},
      {"depth_spread", Family::depth, 225,
       "\"the difference between the highest (S2) and lowest (S7) drag forces calculated for one random depth is not "
       "more than 25%\"",
       "at each depth (any of them could be the random one): (highest - lowest) / highest <= 25 %, with its error",
       "a depth series with several shapes", depth_spread, {0.1}, {}},
      {"depth_linear", Family::depth, 225,
       "\"F_D increases linearly with an increase in h/d for all the intruders considered here\"",
       "per shape: the slope b of F_D = a + b h above 0, and the straight line not rejected by its chi^2 at the "
       "significance level",
       "a depth series with at least 3 depths per shape", depth_linear, {0.1}},
      {"depth_proportional", Family::depth, 225,
       "\"confirming that the drag is proportional to the hydrostatic pressure\" (Fig. 7: \"a straight line of slope "
       "1 on the log-log scale\", l. 213)",
       "per shape: F_D / h at the shallowest and the deepest depth ≈ within 5 % (l. 225), as an equivalence test",
       "a depth series with at least 2 depths per shape", depth_proportional, {0.1}},
      {"depth_lift_extremes", Family::depth, 227,
       "\"S6 and S7 ... have the lowest and highest lift forces, respectively for almost at all the depths "
       "considered\"",
       "per (mu, v): S7 above every other shape, and S6 below, established at all depths but at most one; not "
       "reproduced when contradicted at more than one",
       "S6, S7 and another shape in the depth series", depth_lift_extremes, {0.1}, {"S6", "S7"}},
      {"depth_lift_s6", Family::depth, 227,
       "\"The lift force acting on S6 moving at v/sqrt(dg)=1 shows little variation with depth, while at "
       "v/sqrt(dg)=5 it decreases with the intruder depth\"",
       "S6: the change of a line fitted to F_L over depth ≈ 0 within 5 % (l. 225) of the larger end at v = 1; below "
       "0 at v = 5",
       "S6 at 3 depths or more at v = 1 or 5", depth_lift_s6, {0.1}, {"S6"}},
      {"depth_lift_v1", Family::depth, 227,
       "\"Minimal change in lift force for intruders S3, S4 and S5 is observed at v/sqrt(dg)=1. The lift force on "
       "intruders S1 and S2 increases sharply below a certain depth for v/sqrt(dg)=1. For the same velocity F_L on "
       "S7 increases up to a certain depth and then saturates\"",
       "v = 1: S3, S4, S5 flat (change ≈ 0 within 5 %); S1, S2 and S7 higher at the deepest than at the shallowest "
       "depth; S7's two deepest ≈ within 5 %",
       "a depth series at v = 1 with 3 depths or more", depth_lift_v1, {0.1}, {"S1", "S2", "S3", "S4", "S5", "S7"}},
  };
}

}  // namespace dragdem::report

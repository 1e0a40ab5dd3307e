#include "report/tables.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include "body/shapes.hpp"
#include "core/error.hpp"
#include "report/claims/claim.hpp"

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

// ln N = ln N0 + eps v over `range`, on one count (distinct grains or pairs);
// "" on success, else why it failed.
std::string fit_counts(const std::vector<const Point*>& pts, const Range& range, Value Point::*count,
                       analysis::ExponentialFit& fit) {
  std::vector<double> v;
  std::vector<Value> n;
  for (const Point* p : pts)
    if (in_range(p->velocity, range) && ((*p).*count).mean > 0) {
      v.push_back(p->velocity);
      n.push_back((*p).*count);
    }
  try {
    fit = analysis::fit_exponential(v, means(n), errors_or_empty(n));
    return "";
  } catch (const Error& e) {
    return fmt::format("{} point(s) in [{}, {}]: {}", v.size(), range[0], range[1], e.what());
  }
}

// eps from the contacts.
void fit_eps(FitRow& r, const std::vector<const Point*>& pts, const Settings& s) {
  r.eps_note = fit_counts(pts, s.eps, &Point::N, r.eps);
  r.eps_ok = r.eps_note.empty();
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

// The weighted mean of a count over `range`.
Value mean_count(const std::vector<const Point*>& pts, const Range& range, Value Point::*count, int* n_out = nullptr) {
  std::vector<Value> n;
  for (const Point* p : pts)
    if (in_range(p->velocity, range) && ((*p).*count).ok()) n.push_back((*p).*count);
  if (n_out) *n_out = static_cast<int>(n.size());
  if (n.empty()) return {};
  const auto m = analysis::weighted_mean(means(n), errors_or_empty(n));
  return {m.mean, m.err};
}

// Table 2: N_inf and phi; how fast ln N still falls over the saturation
// range (n_saturation); and phi of the contact pairs beside it.
void fit_saturation(FitRow& r, const std::vector<const Point*>& pts, const Settings& s) {
  r.N_inf = mean_count(pts, s.nsat, &Point::N, &r.n_sat);
  if (r.N_inf.ok() && r.eps_ok) r.phi = ratio(r.N_inf, Value{r.eps.n0, r.eps.n0_err});
  r.phi_vmin = ratio(r.N_inf, r.N_vmin);
  r.sat_ok = fit_counts(pts, s.nsat, &Point::N, r.eps_sat).empty();
  r.eps_pairs_ok = fit_counts(pts, s.eps, &Point::N_pairs, r.eps_pairs).empty();
  const Value pairs_inf = mean_count(pts, s.nsat, &Point::N_pairs);
  if (pairs_inf.ok() && r.eps_pairs_ok) r.phi_pairs = ratio(pairs_inf, Value{r.eps_pairs.n0, r.eps_pairs.n0_err});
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
  // The paper's claims (src/report/claims/), on our fits and on the paper's ranges.
  a.paper_settings = paper_ranges(c.settings);
  for (auto& [k, pts] : groups) a.fits_paper.push_back(fit_group(pts, a.paper_settings));
  std::vector<std::string> profile_warnings;  // plot reports them; here a missing profile only drops a relation
  const std::vector<Profile> profiles = load_profiles(c, profile_warnings);
  const Index ix = build_index(c);
  a.checks = evaluate_claims(ClaimInput{c, ix, a.fits, a.fits_paper, a.depth, profiles});
  return a;
}

Settings paper_ranges(const Settings& s) {
  Settings p = s;
  p.regime2 = {8, 12};
  p.regime3 = {10, 12};
  p.eps = {1, 12};
  p.nsat = {10, 12};
  return p;
}

}  // namespace dragdem::report

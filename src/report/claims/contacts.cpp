// The contact-number and Table 1 claims (section 3.2, l. 139, 194): eps,
// zeta1 and zeta2 near the values the paper names, the saturation of N, and
// phi = N_inf / N_0 against l_cs / S (Table 2).
#include <fmt/format.h>

#include <cmath>

#include "core/error.hpp"
#include "report/claims/kit.hpp"
#include "report/paper_reference.hpp"

namespace dragdem::report {
namespace {
using namespace kit;

// Which Table 1 column a claim is about, the value the paper names for it
// and the frictions it covers.
struct Column {
  double claimed;
  bool friction_only;  // l. 194: zeta1 ≈ 1 and zeta2 ≈ 2 "for mu > 0"; eps for every mu (l. 139)
  double (*paper)(const paper::Table1Row&);
  Value (*ours)(const FitRow&);  // NaN mean when the fit failed
};

// The paper calls its own Table 1 values "≈ claimed": its "≈" spans the
// largest deviation of its own rows (of the frictions the claim covers).
double paper_tolerance(const Column& c) {
  double t = 0;
  for (const auto& p : paper::table1())
    if (!c.friction_only || p.mu > 0) t = std::max(t, std::fabs(c.paper(p) - c.claimed));
  return t;
}

void column_claim(const ClaimDef& d, const ClaimInput& in, const Column& col, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  const double tol = paper_tolerance(col);
  std::map<double, Check> by_mu;
  for (const auto& f : in.fits) {
    if (f.depth != in.c.main_depth || (col.friction_only && !(f.mu > 0))) continue;
    const Value v = col.ours(f);
    if (!v.ok()) continue;
    auto it = by_mu.find(f.mu);
    if (it == by_mu.end())
      it = by_mu.emplace(f.mu, open_check(d, fmt::format("mu = {}", fmt_mu(f.mu)), f.mu, kNaN, in.c.main_depth)).first;
    Check& ch = it->second;
    ch.relations.push_back(near_zero(fmt::format("{}: {} - {}", f.shape, pm(v), num(col.claimed)),
                                     Value{v.mean - col.claimed, v.err}, tol, s.sigma, {f.shape}));
    ch.values += fmt::format("{}{} {}", ch.values.empty() ? "" : "; ", f.shape, pm(v));
  }
  for (auto& [mu, ch] : by_mu) {
    ch.note = fmt::format("≈ {} within {} (the largest deviation of the paper's own rows)", num(col.claimed),
                          num(tol, 3));
    finish_check(ch, {}, out);
  }
}

double p_eps(const paper::Table1Row& p) { return p.minus_eps; }
double p_z1(const paper::Table1Row& p) { return p.zeta1; }
double p_z2(const paper::Table1Row& p) { return p.zeta2; }
Value o_eps(const FitRow& f) { return f.eps_ok ? Value{-f.eps.eps, f.eps.eps_err} : Value{}; }
Value o_z1(const FitRow& f) { return f.z1_ok ? Value{f.z1.exponent, f.z1.exponent_err} : Value{}; }
Value o_z2(const FitRow& f) { return f.z2_ok ? Value{f.z2.exponent, f.z2.exponent_err} : Value{}; }

void table1_eps(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  column_claim(d, in, {0.1, false, p_eps, o_eps}, out);
}
void table1_zeta1(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  column_claim(d, in, {1.0, true, p_z1, o_z1}, out);
}
void table1_zeta2(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  column_claim(d, in, {2.0, true, p_z2, o_z2}, out);
}

// Saturation: over the saturation range ln N falls more slowly than over
// the exponential regime (the fitted eps).
void n_saturation(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  std::map<double, Check> by_mu;
  for (const auto& f : in.fits) {
    if (f.depth != in.c.main_depth || !f.eps_ok || !f.sat_ok) continue;
    auto it = by_mu.find(f.mu);
    if (it == by_mu.end())
      it = by_mu.emplace(f.mu, open_check(d, fmt::format("mu = {}", fmt_mu(f.mu)), f.mu, kNaN, in.c.main_depth)).first;
    const Value sat{f.eps_sat.eps, f.eps_sat.eps_err}, exp{f.eps.eps, f.eps.eps_err};
    it->second.relations.push_back(greater(f.shape + ": dlnN/dv (saturation) > eps", sat, exp, s.sigma, {f.shape}));
    it->second.values += fmt::format("{}{} {} against {}", it->second.values.empty() ? "" : "; ", f.shape, pm(sat), pm(exp));
  }
  for (auto& [mu, ch] : by_mu) {
    ch.note = fmt::format("dlnN/dv over v in [{}, {}] against eps over [{}, {}]", num(s.nsat[0]), num(s.nsat[1]),
                          num(s.eps[0]), num(s.eps[1]));
    finish_check(ch, {}, out);
  }
}

// The paper's "≈" of Table 2: the largest relative deviation of its own rows.
double table2_tolerance() {
  double t = 0;
  for (const auto& p : paper::table2())
    t = std::max(t, std::fabs(p.phi_sim - p.lcs_over_S) / std::max(p.phi_sim, p.lcs_over_S));
  return t;
}

void table2_phi(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  const Settings& s = in.c.settings;
  const double tol = table2_tolerance();
  std::map<double, Check> by_mu;
  for (const auto& f : in.fits) {
    if (f.depth != in.c.main_depth || !f.phi.ok() || !std::isfinite(f.lcs_over_S)) continue;
    auto it = by_mu.find(f.mu);
    if (it == by_mu.end())
      it = by_mu.emplace(f.mu, open_check(d, fmt::format("mu = {}", fmt_mu(f.mu)), f.mu, kNaN, in.c.main_depth)).first;
    it->second.relations.push_back(
        approx(f.shape + ": phi ≈ l_cs/S", f.phi, Value{f.lcs_over_S, 0.0}, tol, s.sigma, {f.shape}));
    it->second.values += fmt::format("{}{} {} against {}", it->second.values.empty() ? "" : "; ", f.shape, pm(f.phi),
                                     num(f.lcs_over_S, 3));
  }
  for (auto& [mu, ch] : by_mu) {
    ch.note = fmt::format("≈ within {} % (the largest deviation of the paper's own Table 2 rows)", num(100 * tol, 3));
    finish_check(ch, {}, out);
  }
}

}  // namespace

std::vector<ClaimDef> contact_claims() {
  return {
      {"table1_eps", Family::contacts, 139, "\"we observe that epsilon ≈ -0.1\" (every shape and mu, Table 1)",
       "per fit: -eps ≈ 0.1 as an equivalence test, within 0.033, the largest deviation from 0.1 of the paper's own "
       "21 rows",
       "contact fits (N = N0 exp(eps v))", table1_eps},
      {"table1_zeta1", Family::contacts, 194,
       "\"In regime II, it can be seen that zeta1 ≈ 1 for all shapes in accord with the previous results for mu>0\"; "
       "\"Except for the frictionless (mu=0) systems where the trends are not clear\"",
       "per fit at mu > 0: zeta1 ≈ 1 within 0.44, the largest deviation from 1 of the paper's own mu > 0 rows",
       "regime II fits at mu > 0", table1_zeta1, {0.1, 0.5}},
      {"table1_zeta2", Family::contacts, 194,
       "\"As for the regime III, zeta2 ≈ 2 is consistent with a v^2 dependence of kinetic drag\" (mu > 0, as zeta1)",
       "per fit at mu > 0: zeta2 ≈ 2 within 0.59, the largest deviation from 2 of the paper's own mu > 0 rows",
       "regime III fits at mu > 0 (steady points at v >= 10)", table1_zeta2, {0.1, 0.5}},
      {"n_saturation", Family::contacts, 139,
       "\"Two distinct regimes can be identified; an exponential one in which N ∝ e^{eps v} and a second in which "
       "N = N_inf is constant ... consistently present for all the shapes and for all the mu\"",
       "per shape and mu: the slope of ln N over the saturation range (nsat) is above eps of the exponential regime",
       "contact fits and at least 3 steady velocities in the saturation range", n_saturation},
      {"table2_phi", Family::contacts, 139,
       "\"Let phi = N_inf/N_0 ... Therefore, phi ≈ l_cs/S. We have compared this rough theoretical estimate of phi "
       "with that obtained from the numerical simulations in Table 2\"",
       "per shape and mu: phi = N_inf / N_0 ≈ our l_cs / S within 31 %, the largest relative deviation of the "
       "paper's own Table 2 rows",
       "contact fits and points in the saturation range", table2_phi},
      {"n_inf_packing", Family::contacts, 139,
       "\"this saturation value can be approximated as N_inf ≈ Phi l_cs/d, where Phi is the packing fraction of the "
       "bed\"",
       "not testable yet", "the bed's packing fraction Phi beside each case (issue 35's coarse-grained packing)",
       nullptr},
  };
}

}  // namespace dragdem::report

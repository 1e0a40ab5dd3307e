#include "report/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "report/analysis_files.hpp"
#include "report/campaign_data.hpp"
#include "report/claims/verdict.hpp"
#include "report/python_tool.hpp"
#include "report/tables.hpp"

#ifndef DRAGDEM_TOOLS_DIR
#define DRAGDEM_TOOLS_DIR "tools"
#endif

namespace dragdem::report {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// ---------------------------------------------------------------- CSV

std::string cnum(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return fmt::format("{:.12g}", x);
}

std::string cstr(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) {
    if (ch == '"') q += '"';
    q += ch;
  }
  return q + "\"";
}

class Csv {
 public:
  explicit Csv(std::vector<std::string> header) : cols_(header.size()) { line(header); }
  void row(const std::vector<std::string>& cells) {
    if (cells.size() != cols_) throw Error(fmt::format("internal: CSV row of {} cells for {} columns", cells.size(), cols_));
    line(cells);
  }
  const std::string& str() const { return out_; }

 private:
  void line(const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (i) out_ += ',';
      out_ += cstr(cells[i]);
    }
    out_ += '\n';
  }
  std::size_t cols_;
  std::string out_;
};

// ---------------------------------------------------------------- Markdown

std::string md_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  auto esc = [](std::string s) {
    std::string o;
    for (char ch : s) o += ch == '|' ? std::string("\\|") : std::string(1, ch);
    return o;
  };
  std::string out = "|";
  for (const auto& h : header) out.append(" ").append(esc(h)).append(" |");
  out += "\n|";
  for (std::size_t i = 0; i < header.size(); ++i) out += "---|";
  out += "\n";
  for (const auto& r : rows) {
    out += "|";
    for (const auto& cell : r) out.append(" ").append(esc(cell)).append(" |");
    out += "\n";
  }
  return out;
}

const PaperTable2* paper2(const std::string& shape) {
  for (const auto& p : paper_table2())
    if (shape == p.shape) return &p;
  return nullptr;
}

std::string mu_s(double mu) { return num(mu, 3); }

std::string range_s(const Range& r) { return fmt::format("[{}, {}]", num(r[0]), num(r[1])); }

std::string relation_text(const Relation& r) {
  const std::string holm = r.holm_no ? ", contradicted after Holm" : (r.status == RelationStatus::no ? ", not after Holm" : "");
  if (r.op == RelationOp::test) return r.label + (r.text.empty() ? "" : ": " + r.text) + holm;
  const std::string what = r.status == RelationStatus::weak      ? "right sign, not resolved"
                           : r.status == RelationStatus::against ? "wrong sign, within errors"
                           : r.status == RelationStatus::unresolved ? "not resolved"
                                                                    : "contradicted";
  if (r.op == RelationOp::greater)
    return fmt::format("{}: {} vs {} (z = {}, {}{})", r.label, pm(r.a), pm(r.b), num(r.z, 3), what, holm);
  return fmt::format("{}: {} ({}, {}{})", r.label, r.op == RelationOp::at_most || std::isnan(r.rel) ? pm(r.a)
                                                                                                  : pm(r.a) + " vs " + pm(r.b),
                     effect_text(r), what, holm);
}

std::string verdict_md(CheckVerdict v) {
  if (v == CheckVerdict::holds) return "**holds**";
  if (v == CheckVerdict::fails) return "**fails**";
  if (v == CheckVerdict::consistent) return "consistent within errors";
  return to_string(v);
}

std::string depth_note(const Campaign& c) {
  return std::isfinite(c.main_depth) ? fmt::format("h = {}", num(c.main_depth)) : "no velocity series";
}

// ---------------------------------------------------------------- the report

std::string md_header(const Campaign& c) {
  const Settings& s = c.settings;
  std::string md;
  md += fmt::format("# dragdem analysis{}\n\n", c.name.empty() ? "" : ": " + c.name);
  md += fmt::format("Database `{}`{}. Cases:", c.db.string(), c.created.empty() ? "" : " (created " + c.created + ")");
  for (const auto& [st, n] : c.status_counts) md += fmt::format(" {} {},", n, st);
  if (!c.status_counts.empty()) md.pop_back();
  md += fmt::format(". Done cases with no steady state (excluded from every fit): {}.\n\n",
                    std::count_if(c.excluded.begin(), c.excluded.end(),
                                  [](const CaseNote& n) { return n.reason == "steady state not reached"; }));
  md += fmt::format("Velocity series: {}; depth series: {}.\n\n",
                    c.velocity_series.empty() ? "none" : fmt::format("{}", fmt::join(c.velocity_series, ", ")),
                    c.depth_series.empty() ? "none" : fmt::format("{}", fmt::join(c.depth_series, ", ")));
  md += fmt::format("Regimes (v in sqrt(dg); {}): I {}, II {} (zeta1), III {} (zeta2), N_inf over {}, eps fit over {}. "
                    "Significance: {} sigma; ≈ within {} % (depth: {} %) is an equivalence test at {} sigma.\n\n",
                    s.given.empty() ? "all defaults" : fmt::format("from the database: {}", fmt::join(s.given, ", ")),
                    range_s(s.regime1), range_s(s.regime2), range_s(s.regime3), range_s(s.nsat), range_s(s.eps),
                    num(s.sigma), num(100 * s.approx_tol, 3), num(100 * s.depth_approx_tol, 3), num(s.sigma));
  return md;
}

// The answer to "does the paper hold on our data", before the details.
std::string md_summary(const Analysis& a) {
  std::string md = "## Summary of the paper's orderings on our data\n\n";
  std::map<std::string, std::map<CheckVerdict, int>> counts;
  std::vector<std::string> order;
  std::map<std::string, std::string> stmt;
  for (const auto& ch : a.checks) {
    if (!counts.count(ch.id)) order.push_back(ch.id);
    counts[ch.id][ch.verdict]++;
    stmt[ch.id] = ch.statement;
  }
  std::vector<std::vector<std::string>> rows;
  for (const auto& id : order) {
    auto& k = counts[id];
    rows.push_back({id, stmt[id], std::to_string(k[CheckVerdict::holds]), std::to_string(k[CheckVerdict::consistent]),
                    std::to_string(k[CheckVerdict::fails]), std::to_string(k[CheckVerdict::no_data])});
  }
  md += rows.empty() ? "No ordering could be checked (no steady data).\n\n"
                     : md_table({"check", "paper", "holds", "consistent", "fails", "no data"}, rows) + "\n";
  md += "holds: every relation established beyond the significance threshold (≈: the interval of the difference "
        "inside the tolerance); fails: a relation contradicted after Holm's correction over the claim's relations; "
        "consistent otherwise. The claim verdicts (reproduced / not reproduced at this scale) are REPRODUCTION.md's. "
        "Details below.\n\n";
  return md;
}

std::vector<std::string> table1_row(const FitRow& f, bool several_depths) {
  const auto* p = paper1(f.shape, f.mu);
  std::vector<std::string> r{f.shape};
  if (several_depths) r.push_back(num(f.depth));
  r.push_back(mu_s(f.mu));
  r.push_back(f.eps_ok ? pm(-f.eps.eps, f.eps.eps_err) : "n/a");
  r.push_back(f.z1_ok ? pm(f.z1.exponent, f.z1.exponent_err) : "n/a");
  r.push_back(f.z1_ok ? num(f.z1.r2, 4) : "n/a");
  r.push_back(f.z2_ok ? pm(f.z2.exponent, f.z2.exponent_err) : "n/a");
  r.push_back(f.z2_ok ? num(f.z2.r2, 4) : "n/a");
  r.push_back(f.z1_ok ? pm(f.z1.prefactor, f.z1.prefactor_err) : "n/a");
  r.push_back(f.z2_ok ? pm(f.beta) : "n/a");
  r.push_back(p ? num(p->minus_eps, 3) : "");
  r.push_back(p ? fmt::format("{} ({})", num(p->zeta1, 4), num(p->r2_zeta1, 3)) : "");
  r.push_back(p ? fmt::format("{} ({})", num(p->zeta2, 4), num(p->r2_zeta2, 3)) : "");
  std::string note;
  for (const auto* n : {&f.eps_note, &f.z1_note, &f.z2_note})
    if (!n->empty()) note += (note.empty() ? "" : "; ") + *n;
  if (f.excluded) note += (note.empty() ? "" : "; ") + fmt::format("{} point(s) without steady state excluded", f.excluded);
  r.push_back(note);
  return r;
}

// The paper's "Mean" rows repeat S7's values; ours are means over the shapes
// at the main depth. Empty when no fit of this mu succeeded.
std::vector<std::string> table1_mean_row(double mu, const std::vector<const FitRow*>& fits, const Campaign& c,
                                         bool several_depths) {
  std::vector<double> e, z1, z2;
  for (const auto* f : fits) {
    if (f->depth != c.main_depth) continue;
    if (f->eps_ok) e.push_back(-f->eps.eps);
    if (f->z1_ok) z1.push_back(f->z1.exponent);
    if (f->z2_ok) z2.push_back(f->z2.exponent);
  }
  auto mean_s = [](const std::vector<double>& x) {
    if (x.empty()) return std::string("n/a");
    const auto m = analysis::weighted_mean(x);
    return pm(m.mean, m.err);
  };
  if (e.empty() && z1.empty() && z2.empty()) return {};
  std::vector<std::string> r{"Mean"};
  if (several_depths) r.push_back(num(c.main_depth));
  r.insert(r.end(), {mu_s(mu), mean_s(e), mean_s(z1), "", mean_s(z2), "", "", "", "", "", "",
                     fmt::format("mean ± standard error over {} shapes", std::max({e.size(), z1.size(), z2.size()}))});
  return r;
}

std::string md_table1(const Campaign& c, const Analysis& a) {
  std::string md = fmt::format("## Table 1: contact and kinetic-drag fits ({})\n\n", depth_note(c));
  md += "N = N0 exp(eps v) (log-linear); regime II F_K = alpha exp(eps v) v^zeta1 (eps fixed from the contact fit, "
        "its error propagated); regime III F_K = beta v^zeta2 l_cs/S (log-log); F_K = F_D - F_Y. R^2 is of log N and "
        "log F_K, the space the fits work in (linear-space R^2 in table1.csv). Errors are one standard error.\n\n";
  std::vector<std::vector<std::string>> rows;
  const bool several_depths = std::any_of(a.fits.begin(), a.fits.end(), [&](const FitRow& f) { return f.depth != c.main_depth; });
  std::map<double, std::vector<const FitRow*>> by_mu;
  for (const auto& f : a.fits) {
    by_mu[f.mu].push_back(&f);
    rows.push_back(table1_row(f, several_depths));
  }
  for (const auto& [mu, fs_] : by_mu) {
    auto r = table1_mean_row(mu, fs_, c, several_depths);
    if (!r.empty()) rows.push_back(std::move(r));
  }
  std::vector<std::string> head{"Shape"};
  if (several_depths) head.push_back("h");
  head.insert(head.end(), {"mu", "-eps", "zeta1", "R^2 zeta1", "zeta2", "R^2 zeta2", "alpha", "beta", "paper -eps",
                           "paper zeta1 (R^2)", "paper zeta2 (R^2)", "note"});
  md += md_table(head, rows) + "\n";
  md += "The paper's 'Mean' rows print S7's values again; the Mean rows here are means over our shapes.\n\n";
  return md;
}

std::string md_table2(const Campaign& c, const Analysis& a) {
  std::string md = fmt::format("## Table 2: phi = N_inf / N_0 against l_cs / S ({})\n\n", depth_note(c));
  md += fmt::format("N_0 from the contact fit (N at v = 0, the yield limit), N_inf the mean N over v in {}. "
                    "N_inf / N(v_min) uses the contacts at the lowest velocity instead. l_cs / S from our shapes "
                    "(body::default_shape): S2 is 20 x 10 (the text), so 10/60 = 0.167 where the paper prints 0.20 "
                    "(15 x 10); S5 is 6.7 x 10 (not printed; 0.37 in the paper implies it).\n\n",
                    range_s(c.settings.nsat));
  std::vector<std::vector<std::string>> rows;
  std::map<std::string, std::vector<double>> phi_by_shape;
  std::map<std::string, double> lcs;
  for (const auto& f : a.fits) {
    if (f.depth != c.main_depth) continue;
    const auto* p = paper2(f.shape);
    rows.push_back({f.shape, mu_s(f.mu), f.eps_ok ? pm(f.eps.n0, f.eps.n0_err) : "n/a", pm(f.N_inf), pm(f.phi),
                    pm(f.phi_vmin), num(f.lcs_over_S, 3), p ? num(p->phi_sim, 2) : "", p ? num(p->lcs_over_S, 2) : ""});
    if (f.phi.ok()) phi_by_shape[f.shape].push_back(f.phi.mean);
    lcs[f.shape] = f.lcs_over_S;
  }
  md += md_table({"Shape", "mu", "N_0", "N_inf", "phi = N_inf/N_0", "N_inf/N(v_min)", "l_cs/S (ours)", "paper phi",
                  "paper l_cs/S"},
                 rows) +
        "\n";
  std::vector<std::vector<std::string>> r2;
  for (const auto& [shape, v] : phi_by_shape) {
    const auto m = analysis::weighted_mean(v);
    const auto* p = paper2(shape);
    r2.push_back({shape, pm(m.mean, m.err), std::to_string(v.size()), num(lcs[shape], 3), p ? num(p->phi_sim, 2) : "",
                  p ? num(p->lcs_over_S, 2) : ""});
  }
  if (!r2.empty())
    md += "Per shape, averaged over mu (as the paper's table):\n\n" +
          md_table({"Shape", "phi (mean over mu)", "mu values", "l_cs/S (ours)", "paper phi", "paper l_cs/S"}, r2) + "\n";
  return md;
}

std::string md_yield(const Campaign& c, const Analysis& a) {
  std::string md = fmt::format("## Yield drag and the constant-drag regime ({})\n\n", depth_note(c));
  md += fmt::format("F_Y = F_D at the lowest velocity with a steady state; the constant-drag regime extends while "
                    "|F_D - F_Y| <= max({} F_Y, {} sigma).\n\n",
                    num(c.settings.const_drag_tol), num(c.settings.sigma));
  std::vector<std::vector<std::string>> rows;
  for (const auto& f : a.fits) {
    if (f.depth != c.main_depth) continue;
    rows.push_back({f.shape, mu_s(f.mu), num(f.v_min), pm(f.F_Y), num(f.v_const),
                    std::isfinite(f.v_break) ? num(f.v_break) : "(constant to the end)"});
  }
  md += md_table({"Shape", "mu", "v_min", "F_Y", "constant up to v", "first v above"}, rows) + "\n";
  return md;
}

// F_L versus h, one table per (mu, v), unsteady points marked.
std::string md_depth_lift(const Campaign& c) {
  std::string md;
  std::map<std::pair<double, double>, std::map<std::string, std::map<double, const Point*>>> t;
  std::map<std::pair<double, double>, std::set<double>> hs;
  for (const auto& p : c.depth) {
    t[{p.mu, p.velocity}][p.shape][p.depth] = &p;
    hs[{p.mu, p.velocity}].insert(p.depth);
  }
  for (const auto& [key, shapes] : t) {
    md += fmt::format("F_L versus h at mu = {}, v = {}:\n\n", mu_s(key.first), num(key.second));
    std::vector<std::string> head{"Shape"};
    for (double h : hs[key]) head.push_back(fmt::format("h = {}", num(h)));
    std::vector<std::vector<std::string>> rr;
    for (const auto& [shape, byh] : shapes) {
      std::vector<std::string> r{shape};
      for (double h : hs[key]) {
        auto it = byh.find(h);
        r.push_back(it == byh.end() ? "" : pm(it->second->F_L) + (it->second->steady ? "" : " (not steady)"));
      }
      rr.push_back(r);
    }
    md += md_table(head, rr) + "\n";
  }
  return md;
}

std::string md_depth(const Campaign& c, const Analysis& a) {
  std::string md = "## Depth: F_D = a + b h and F_L versus h\n\n";
  if (a.depth.empty()) return md + "No depth series in this campaign.\n\n";
  md += "Weighted least squares (1/err^2) on the achieved depth h; R^2 of F_D in linear space.\n\n";
  std::vector<std::vector<std::string>> rows;
  for (const auto& r : a.depth)
    rows.push_back({r.shape, mu_s(r.mu), num(r.velocity), std::to_string(r.points),
                    r.drag_ok ? pm(r.drag.intercept, r.drag.intercept_err) : "n/a",
                    r.drag_ok ? pm(r.drag.slope, r.drag.slope_err) : "n/a", r.drag_ok ? num(r.drag.r2, 4) : "n/a",
                    r.lift_ok ? pm(r.lift.slope, r.lift.slope_err) : "n/a",
                    r.note + (r.excluded ? fmt::format("{} point(s) without steady state excluded", r.excluded) : "")});
  md += md_table({"Shape", "mu", "v", "points", "a", "b", "R^2", "dF_L/dh", "note"}, rows) + "\n";
  return md + md_depth_lift(c);
}

// The relations of a check that do not hold, the first few in words (the
// rest are in orderings.csv, so a table cell stays readable).
std::string not_holding(const Check& ch) {
  std::vector<std::string> bad;
  for (const auto& r : ch.relations)
    if (r.status != RelationStatus::yes) bad.push_back(relation_text(r));
  const std::size_t shown = 8;
  std::string bad_s = fmt::format("{}", fmt::join(bad.begin(), bad.begin() + static_cast<long>(std::min(shown, bad.size())), "; "));
  if (bad.size() > shown) bad_s += fmt::format("; and {} more (orderings.csv)", bad.size() - shown);
  return bad_s;
}

std::string md_orderings(const Analysis& a) {
  std::string md = "## The paper's orderings, checked\n\n";
  md += "Each relation A > B is judged by z = (A - B) / sqrt(err_A^2 + err_B^2): holds when z > sigma, right sign "
        "but not resolved when 0 < z <= sigma, wrong sign within errors when -sigma <= z <= 0, contradicted when "
        "z < -sigma. A ≈ B within a tolerance (relative to the larger) is an equivalence test: holds when the sigma "
        "interval of A - B lies inside the tolerance, contradicted when |A - B| exceeds it by more than sigma "
        "errors, not resolved otherwise. A contradiction fails its check only after Holm's correction over the "
        "claim's relations. Listed per condition: the values in the statement's order and every relation that "
        "does not hold.\n\n";
  std::string last;
  std::vector<std::vector<std::string>> rows;
  auto flush = [&]() {
    if (!rows.empty()) md += md_table({"condition", "verdict", "values", "relations not holding", "note"}, rows) + "\n";
    rows.clear();
  };
  for (const auto& ch : a.checks) {
    if (ch.id != last) {
      flush();
      md += fmt::format("### {}: {}\n\n", ch.id, ch.statement);
      last = ch.id;
    }
    rows.push_back({ch.condition, verdict_md(ch.verdict), ch.values, not_holding(ch), ch.note});
  }
  flush();
  return md;
}

std::string md_excluded_and_notes(const Campaign& c, const Analysis& a) {
  std::string md;
  if (!c.excluded.empty()) {
    md += "## Cases left out\n\n";
    std::vector<std::vector<std::string>> rows;
    for (const auto& n : c.excluded)
      rows.push_back({std::to_string(n.id), n.series, n.shape, mu_s(n.mu), num(n.velocity), num(n.depth),
                      std::to_string(n.replica), n.reason});
    md += md_table({"id", "series", "shape", "mu", "v", "h", "replica", "reason"}, rows) + "\n";
  }
  std::vector<std::string> warn = c.warnings;
  warn.insert(warn.end(), a.warnings.begin(), a.warnings.end());
  if (!warn.empty()) {
    md += "## Notes\n\n";
    for (const auto& w : warn) md += "- " + w + "\n";
    md += "\n";
  }
  return md;
}

std::string markdown(const Campaign& c, const Analysis& a) {
  return md_header(c) + md_summary(a) + md_table1(c, a) + md_table2(c, a) + md_yield(c, a) + md_depth(c, a) +
         md_orderings(a) + md_excluded_and_notes(c, a) +
         "Methods: docs/analysis.md. Replicas: mean of the replica means, error max(sqrt(sum err_i^2)/n, sd/sqrt(n)).\n";
}

// ---------------------------------------------------------------- CSV tables

std::string points_csv(const std::vector<Point>& pts) {
  // N: distinct grains touching the intruder; N_pairs: grain-surface contact pairs (profile_theta.csv).
  Csv t({"shape", "mu", "velocity", "depth", "h", "F_D", "F_D_err", "F_L", "F_L_err", "N", "N_err", "replicas",
         "unsteady", "steady", "N_pairs", "N_pairs_err"});
  for (const auto& p : pts)
    t.row({p.shape, cnum(p.mu), cnum(p.velocity), cnum(p.depth), cnum(p.h), cnum(p.F_D.mean), cnum(p.F_D.err),
           cnum(p.F_L.mean), cnum(p.F_L.err), cnum(p.N.mean), cnum(p.N.err), std::to_string(p.replicas),
           std::to_string(p.unsteady), p.steady ? "1" : "0", cnum(p.N_pairs.mean), cnum(p.N_pairs.err)});
  return t.str();
}

std::string table1_csv(const std::vector<FitRow>& fits) {
  Csv t({"shape", "mu", "depth", "points", "excluded", "v_min", "F_Y", "F_Y_err", "eps", "eps_err", "N0", "N0_err",
         "eps_r2", "eps_r2_linear", "eps_n", "zeta1", "zeta1_err", "zeta1_err_fit", "alpha", "alpha_err", "zeta1_r2",
         "zeta1_r2_linear", "zeta1_n", "zeta1_without_eps", "zeta1_without_eps_err", "zeta1_at_paper_eps",
         "zeta1_at_paper_eps_err", "zeta2", "zeta2_err", "beta_prime", "beta_prime_err", "beta", "beta_err",
         "zeta2_r2", "zeta2_r2_linear", "zeta2_n", "paper_minus_eps", "paper_zeta1", "paper_r2_zeta1", "paper_zeta2",
         "paper_r2_zeta2", "note"});
  for (const auto& f : fits) {
    const auto* p = paper1(f.shape, f.mu);
    auto opt = [](bool ok, double x) { return ok ? cnum(x) : "nan"; };
    std::string note;
    for (const auto* n : {&f.eps_note, &f.z1_note, &f.z2_note})
      if (!n->empty()) note += (note.empty() ? "" : "; ") + *n;
    t.row({f.shape, cnum(f.mu), cnum(f.depth), std::to_string(f.points), std::to_string(f.excluded), cnum(f.v_min),
           cnum(f.F_Y.mean), cnum(f.F_Y.err), opt(f.eps_ok, f.eps.eps), opt(f.eps_ok, f.eps.eps_err),
           opt(f.eps_ok, f.eps.n0), opt(f.eps_ok, f.eps.n0_err), opt(f.eps_ok, f.eps.r2), opt(f.eps_ok, f.eps.r2_linear),
           std::to_string(f.eps_ok ? f.eps.n : 0), opt(f.z1_ok, f.z1.exponent), opt(f.z1_ok, f.z1.exponent_err),
           opt(f.z1_ok, f.z1.exponent_err_fit), opt(f.z1_ok, f.z1.prefactor), opt(f.z1_ok, f.z1.prefactor_err),
           opt(f.z1_ok, f.z1.r2), opt(f.z1_ok, f.z1.r2_linear), std::to_string(f.z1_ok ? f.z1.n : 0),
           cnum(f.z1_without_eps.mean), cnum(f.z1_without_eps.err), cnum(f.z1_at_paper_eps.mean),
           cnum(f.z1_at_paper_eps.err),
           opt(f.z2_ok, f.z2.exponent), opt(f.z2_ok, f.z2.exponent_err), opt(f.z2_ok, f.z2.prefactor),
           opt(f.z2_ok, f.z2.prefactor_err), cnum(f.beta.mean), cnum(f.beta.err), opt(f.z2_ok, f.z2.r2),
           opt(f.z2_ok, f.z2.r2_linear), std::to_string(f.z2_ok ? f.z2.n : 0), p ? cnum(p->minus_eps) : "nan",
           p ? cnum(p->zeta1) : "nan", p ? cnum(p->r2_zeta1) : "nan", p ? cnum(p->zeta2) : "nan",
           p ? cnum(p->r2_zeta2) : "nan", note});
  }
  return t.str();
}

std::string table2_csv(const Analysis& a) {
  Csv t({"shape", "mu", "depth", "N0", "N0_err", "N_inf", "N_inf_err", "n_sat", "phi", "phi_err", "N_vmin", "N_vmin_err",
         "phi_vmin", "phi_vmin_err", "l_cs", "S", "lcs_over_S", "paper_phi", "paper_lcs_over_S", "eps_pairs",
         "eps_pairs_err", "phi_pairs", "phi_pairs_err"});
  for (const auto& f : a.fits) {
    const auto* p = paper2(f.shape);
    t.row({f.shape, cnum(f.mu), cnum(f.depth), f.eps_ok ? cnum(f.eps.n0) : "nan", f.eps_ok ? cnum(f.eps.n0_err) : "nan",
           cnum(f.N_inf.mean), cnum(f.N_inf.err), std::to_string(f.n_sat), cnum(f.phi.mean), cnum(f.phi.err),
           cnum(f.N_vmin.mean), cnum(f.N_vmin.err), cnum(f.phi_vmin.mean), cnum(f.phi_vmin.err), cnum(f.l_cs),
           cnum(f.perimeter), cnum(f.lcs_over_S), p ? cnum(p->phi_sim) : "nan", p ? cnum(p->lcs_over_S) : "nan",
           f.eps_pairs_ok ? cnum(f.eps_pairs.eps) : "nan", f.eps_pairs_ok ? cnum(f.eps_pairs.eps_err) : "nan",
           cnum(f.phi_pairs.mean), cnum(f.phi_pairs.err)});
  }
  return t.str();
}

std::string yield_csv(const Analysis& a, const Settings& s) {
  Csv t({"shape", "mu", "depth", "v_min", "F_Y", "F_Y_err", "v_const", "v_break", "const_drag_tol"});
  for (const auto& f : a.fits)
    t.row({f.shape, cnum(f.mu), cnum(f.depth), cnum(f.v_min), cnum(f.F_Y.mean), cnum(f.F_Y.err), cnum(f.v_const),
           cnum(f.v_break), cnum(s.const_drag_tol)});
  return t.str();
}

std::string depth_csv(const Analysis& a) {
  Csv t({"shape", "mu", "velocity", "points", "excluded", "a", "a_err", "b", "b_err", "r2", "chi2", "weighted",
         "lift_intercept", "lift_intercept_err", "lift_slope", "lift_slope_err", "lift_r2", "note"});
  for (const auto& r : a.depth) {
    auto d = [&](double x) { return r.drag_ok ? cnum(x) : "nan"; };
    auto l = [&](double x) { return r.lift_ok ? cnum(x) : "nan"; };
    t.row({r.shape, cnum(r.mu), cnum(r.velocity), std::to_string(r.points), std::to_string(r.excluded),
           d(r.drag.intercept), d(r.drag.intercept_err), d(r.drag.slope), d(r.drag.slope_err), d(r.drag.r2),
           d(r.drag.chi2), r.drag.weighted ? "1" : "0", l(r.lift.intercept), l(r.lift.intercept_err), l(r.lift.slope),
           l(r.lift.slope_err), l(r.lift.r2), r.note});
  }
  return t.str();
}

std::string orderings_csv(const Analysis& a) {
  Csv t({"id", "condition", "mu", "velocity", "depth", "verdict", "relation", "op", "a", "a_err", "b", "b_err", "z",
         "rel_diff", "tol", "margin", "p_no", "status", "holm_no", "shapes", "text"});
  for (const auto& ch : a.checks)
    for (const auto& r : ch.relations)
      t.row({ch.id, ch.condition, cnum(ch.mu), cnum(ch.velocity), cnum(ch.depth), to_string(ch.verdict), r.label,
             std::string(1, static_cast<char>(r.op)), cnum(r.a.mean), cnum(r.a.err), cnum(r.b.mean), cnum(r.b.err),
             cnum(r.z), cnum(r.rel), cnum(r.tol), cnum(r.margin), cnum(r.p_no), to_string(r.status),
             r.holm_no ? "1" : "0", fmt::format("{}", fmt::join(r.shapes, " ")), r.text});
  return t.str();
}

std::string orderings_summary_csv(const Analysis& a) {
  Csv t({"id", "condition", "mu", "velocity", "depth", "verdict", "relations", "yes", "weak", "against", "unresolved",
         "no", "no_after_holm", "statement", "values", "note"});
  for (const auto& ch : a.checks) {
    std::map<RelationStatus, int> k;
    int holm = 0;
    for (const auto& r : ch.relations) {
      k[r.status]++;
      holm += r.holm_no;
    }
    t.row({ch.id, ch.condition, cnum(ch.mu), cnum(ch.velocity), cnum(ch.depth), to_string(ch.verdict),
           std::to_string(ch.relations.size()), std::to_string(k[RelationStatus::yes]),
           std::to_string(k[RelationStatus::weak]), std::to_string(k[RelationStatus::against]),
           std::to_string(k[RelationStatus::unresolved]), std::to_string(k[RelationStatus::no]), std::to_string(holm),
           ch.statement, ch.values, ch.note});
  }
  return t.str();
}

std::string excluded_csv(const Campaign& c) {
  Csv t({"id", "series", "shape", "mu", "velocity", "depth", "replica", "reason"});
  for (const auto& n : c.excluded)
    t.row({std::to_string(n.id), n.series, n.shape, cnum(n.mu), cnum(n.velocity), cnum(n.depth),
           std::to_string(n.replica), n.reason});
  return t.str();
}

std::string profiles_csv(const std::vector<Profile>& ps) {
  Csv t({"shape", "mu", "velocity", "depth", "replicas", "theta_lo", "theta_hi", "theta", "drag", "drag_err", "lift",
         "lift_err", "contacts", "drag_fraction", "drag_fraction_err"});
  for (const auto& p : ps)
    for (std::size_t b = 0; b < p.theta.size(); ++b)
      t.row({p.shape, cnum(p.mu), cnum(p.velocity), cnum(p.depth), std::to_string(p.replicas), cnum(p.theta_lo[b]),
             cnum(p.theta_hi[b]), cnum(p.theta[b]), cnum(p.drag[b]), cnum(p.drag_err[b]), cnum(p.lift[b]),
             cnum(p.lift_err[b]), cnum(p.contacts[b]), cnum(p.drag_fraction[b]), cnum(p.drag_fraction_err[b])});
  return t.str();
}

fs::path out_or_dot(const fs::path& p) { return p.empty() ? fs::path(".") : p; }

Campaign load_checked(const fs::path& db) {
  Campaign c = load_campaign(db);
  if (c.done_cases == 0) {
    std::string st;
    for (const auto& [k, n] : c.status_counts) st += fmt::format(" {} {},", n, k);
    if (!st.empty()) st.pop_back();
    throw Error(fmt::format("{}: no done cases to analyse (cases:{})", db.string(), st.empty() ? " none" : st));
  }
  return c;
}

}  // namespace

// ---------------------------------------------------------------- public

const std::vector<FigureSpec>& figure_specs() {
  static const std::vector<FigureSpec> f{{"fig3_drag", 13.0, 4.5, 120},          {"fig4_contacts", 13.0, 4.5, 120},
                                         {"fig5_lift", 13.0, 4.5, 120},          {"fig7_depth", 10.0, 8.0, 120},
                                         {"fig9a_drag_profile", 14.0, 7.0, 120}, {"fig9b_lift_profile", 14.0, 7.0, 120}};
  return f;
}

std::optional<PngSize> png_size(const fs::path& png) {
  std::ifstream in(png, std::ios::binary);
  if (!in) return std::nullopt;
  unsigned char h[24];
  if (!in.read(reinterpret_cast<char*>(h), sizeof h)) return std::nullopt;
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (!std::equal(sig, sig + 8, h) || std::string(reinterpret_cast<char*>(h + 12), 4) != "IHDR") return std::nullopt;
  auto be = [&](int o) {
    return static_cast<int>((static_cast<unsigned>(h[o]) << 24) | (static_cast<unsigned>(h[o + 1]) << 16) |
                            (static_cast<unsigned>(h[o + 2]) << 8) | static_cast<unsigned>(h[o + 3]));
  };
  return PngSize{be(16), be(20)};
}

Campaign load_campaign_checked(const fs::path& db) { return load_checked(db); }

std::string markdown_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  return md_table(header, rows);
}

std::string write_analysis_files(const Campaign& c, const Analysis& a, const fs::path& out_dir) {
  fs::create_directories(out_dir);
  const std::string md = markdown(c, a);
  io::write_file_atomically(out_dir / "report.md", md);
  io::write_file_atomically(out_dir / "table1.csv", table1_csv(a.fits));
  io::write_file_atomically(out_dir / "table1_paper_ranges.csv", table1_csv(a.fits_paper));
  io::write_file_atomically(out_dir / "table2.csv", table2_csv(a));
  io::write_file_atomically(out_dir / "yield_drag.csv", yield_csv(a, c.settings));
  io::write_file_atomically(out_dir / "depth_fits.csv", depth_csv(a));
  io::write_file_atomically(out_dir / "orderings.csv", orderings_csv(a));
  io::write_file_atomically(out_dir / "orderings_summary.csv", orderings_summary_csv(a));
  io::write_file_atomically(out_dir / "velocity_points.csv", points_csv(c.velocity));
  io::write_file_atomically(out_dir / "depth_points.csv", points_csv(c.depth));
  io::write_file_atomically(out_dir / "excluded.csv", excluded_csv(c));
  return md;
}

int analyze(const fs::path& db, const fs::path& out_dir0) {
  const fs::path out_dir = out_or_dot(out_dir0);
  const Campaign c = load_checked(db);
  const Analysis a = analyze_campaign(c);
  const std::string md = write_analysis_files(c, a, out_dir);
  fmt::print("{}\n", md);
  fmt::print("[analyze] wrote report.md, table1.csv, table1_paper_ranges.csv, table2.csv, yield_drag.csv, depth_fits.csv, orderings.csv, "
             "orderings_summary.csv, velocity_points.csv, depth_points.csv, excluded.csv in {}\n",
             out_dir.string());
  return 0;
}

int plot(const fs::path& db, const fs::path& out_dir0) {
  const fs::path out_dir = out_or_dot(out_dir0);
  const Campaign c = load_checked(db);
  const std::string python = find_python("dragdem plot");
  const fs::path script = find_tool("dragdem plot", fs::path("plot") / "dragdem_plot.py");
  const Analysis a = analyze_campaign(c);
  std::vector<std::string> warnings;
  const auto profiles = load_profiles(c, warnings);

  const fs::path data = out_dir / "plot-data";
  fs::create_directories(data);
  io::write_file_atomically(data / "velocity_points.csv", points_csv(c.velocity));
  io::write_file_atomically(data / "depth_points.csv", points_csv(c.depth));
  io::write_file_atomically(data / "table1.csv", table1_csv(a.fits));
  io::write_file_atomically(data / "depth_fits.csv", depth_csv(a));
  io::write_file_atomically(data / "profiles.csv", profiles_csv(profiles));
  const Settings& s = c.settings;
  json spec;
  spec["name"] = c.name;
  spec["main_depth"] = std::isfinite(c.main_depth) ? json(c.main_depth) : json(nullptr);
  spec["profile_mu"] = std::isfinite(profile_mu(c)) ? json(profile_mu(c)) : json(nullptr);
  spec["settings"] = {{"regime1", s.regime1}, {"regime2", s.regime2}, {"regime3", s.regime3}, {"nsat", s.nsat},
                      {"eps", s.eps},         {"lift_low", s.lift_low}, {"lift_mid", s.lift_mid},
                      {"lift_high", s.lift_high}};
  for (const auto& f : figure_specs())
    spec["figures"][f.name] = {{"width_in", f.width_in}, {"height_in", f.height_in}, {"dpi", f.dpi}};
  io::write_file_atomically(data / "spec.json", spec.dump(2) + "\n");
  const fs::path manifest = data / "figures.json";
  std::error_code ec;
  fs::remove(manifest, ec);

  const std::string cmd = fmt::format("MPLBACKEND=Agg {} {} --data {} --out {}", shell_quote(python),
                                      shell_quote(script.string()), shell_quote(data.string()),
                                      shell_quote(out_dir.string()));
  const int rc = run_shell(cmd);
  if (rc != 0)
    throw Error(fmt::format("dragdem plot: the plotting script failed (exit {}); its messages are above. Command: {}",
                            rc, cmd));
  if (!fs::exists(manifest)) throw Error("dragdem plot: the plotting script wrote no " + manifest.string());
  const json m = json::parse(io::read_file(manifest));
  int bad = 0, drawn = 0;
  for (const auto& f : figure_specs()) {
    if (!m.contains("figures") || !m["figures"].contains(f.name)) {
      std::string why = "not drawn";
      if (m.contains("skipped") && m["skipped"].contains(f.name)) why = m["skipped"][f.name].get<std::string>();
      fmt::print("[plot] {}: skipped ({})\n", f.name, why);
      continue;
    }
    const fs::path png = out_dir / (f.name + ".png"), pdf = out_dir / (f.name + ".pdf");
    const auto sz = png_size(png);
    if (!sz || sz->width != f.width_px() || sz->height != f.height_px() || !fs::exists(pdf)) {
      fmt::print(stderr, "[plot] {}: expected {}x{} PNG and a PDF, found {}\n", f.name, f.width_px(), f.height_px(),
                 sz ? fmt::format("{}x{} PNG", sz->width, sz->height) : "no valid PNG");
      ++bad;
      continue;
    }
    fmt::print("[plot] wrote {} ({}x{}) and {}\n", png.string(), sz->width, sz->height, pdf.filename().string());
    ++drawn;
  }
  for (const auto& w : warnings) fmt::print("[plot] note: {}\n", w);
  if (bad) throw Error(fmt::format("dragdem plot: {} figure(s) missing or of the wrong size", bad));
  if (drawn == 0)
    throw Error(fmt::format("dragdem plot: {} has no data any figure can be drawn from (each was skipped, see above)",
                            db.string()));
  return 0;
}

}  // namespace dragdem::report

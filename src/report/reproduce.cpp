// dragdem reproduce: REPRODUCTION.md, the paper's tables, claims and figures
// (paper_reference.cpp) beside what `dragdem analyze` computes on a campaign
// (analyze_campaign), with the campaign's scale read from the database.
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <map>
#include <optional>
#include <set>

#include "core/clock.hpp"
#include "body/shapes.hpp"
#include "config/config.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "observe/bed_drift.hpp"  // kCarriedShare only: a constant, no link to the layer
#include "report/analysis_files.hpp"
#include "report/claims/claims_report.hpp"
#include "report/paper_reference.hpp"
#include "report/report.hpp"

#if __has_include("report/git_describe.hpp")
#include "report/git_describe.hpp"  // generated at build time (src/report/git_describe.cmake)
#endif
#ifndef DRAGDEM_GIT_DESCRIBE
#define DRAGDEM_GIT_DESCRIBE "unknown"
#endif

namespace dragdem::report {
namespace fs = std::filesystem;

namespace {

using Rows = std::vector<std::vector<std::string>>;

std::string mu_s(double mu) { return num(mu, 3); }
std::string range_s(const Range& r) { return fmt::format("[{}, {}]", num(r[0]), num(r[1])); }

// A whole number in full (63000, not 6.3e+04), anything else to 4 digits.
std::string num_w(double x) {
  if (std::isfinite(x) && x == std::floor(x) && std::fabs(x) < 1e12) return fmt::format("{}", static_cast<long long>(x));
  return num(x);
}

// "6, 10, 15, 20"; long lists as "0.1 .. 20 (10 values)".
std::string list_s(const std::set<double>& xs, const char* unit = "") {
  if (xs.empty()) return "unknown";
  if (xs.size() > 12) return fmt::format("{} .. {}{} ({} values)", num_w(*xs.begin()), num_w(*xs.rbegin()), unit, xs.size());
  std::vector<std::string> s;
  for (double x : xs) s.push_back(num_w(x));
  return fmt::format("{}{}", fmt::join(s, ", "), unit);
}

// ---------------------------------------------------------------- the campaign's scale

// What the cases of one series were configured with (from their case_spec).
struct SeriesScale {
  std::string series;
  bool depth_series = false;
  int cases = 0, configured = 0;
  std::set<double> width, grains, depth, length_x, length_y, velocities, mus;
  std::set<std::string> shapes;
  std::map<double, std::set<double>> travel;  // travel -> the velocities dragged that far
};

std::optional<config::Config> case_config(const CaseRecord& r, const fs::path& base) {
  try {
    if (!r.spec.empty()) return config::parse_config(r.spec, fmt::format("case_spec of case {}", r.id));
    const fs::path f = base / r.dir / "config.toml";
    if (fs::exists(f)) return config::load_config(f);
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

void add_case(SeriesScale& s, const CaseRecord& r, const std::optional<config::Config>& cfg) {
  ++s.cases;
  s.shapes.insert(r.shape);
  s.mus.insert(r.mu);
  s.velocities.insert(r.velocity);
  s.depth.insert(r.depth);
  if (!cfg) return;
  ++s.configured;
  s.width.insert(cfg->bed.width);
  s.grains.insert(cfg->bed.grains);
  s.travel[cfg->intruder.travel].insert(r.velocity);
  if (cfg->intruder.length_x) s.length_x.insert(*cfg->intruder.length_x);
  if (cfg->intruder.length_y) s.length_y.insert(*cfg->intruder.length_y);
}

bool listed(const std::vector<std::string>& names, const std::string& n) {
  return std::find(names.begin(), names.end(), n) != names.end();
}

// A depth series as the analysis classified it from its done cases; a series
// without done cases yet by its name, else by what it varies more.
bool is_depth_series(const Campaign& c, const SeriesScale& s) {
  if (listed(c.depth_series, s.series)) return true;
  if (listed(c.velocity_series, s.series) || s.series == "velocity") return false;
  return s.series == "depth" || s.depth.size() > s.velocities.size();
}

// Velocity series first, then depth series, each by name.
std::vector<SeriesScale> campaign_scale(const Campaign& c, const CampaignRecords& rec) {
  std::map<std::string, SeriesScale> by;
  for (const auto& r : rec.cases) {
    auto& s = by[r.series];
    s.series = r.series;
    add_case(s, r, case_config(r, c.base));
  }
  std::vector<SeriesScale> out;
  for (auto& [k, s] : by) {
    s.depth_series = is_depth_series(c, s);
    out.push_back(std::move(s));
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.depth_series < b.depth_series; });
  return out;
}

std::string travel_s(const SeriesScale& s) {
  if (s.travel.empty()) return "unknown";
  std::vector<std::string> t;
  for (const auto& [d, vs] : s.travel)
    t.push_back(s.travel.size() == 1 ? fmt::format("{} d", num(d))
                                     : fmt::format("{} d (v = {})", num(d), list_s(vs)));
  return fmt::format("{}", fmt::join(t, "; "));
}

std::string size_s(const SeriesScale& s) {
  if (s.length_x.empty() && s.length_y.empty()) return "the shapes' default sizes (10 d across the flow)";
  return fmt::format("overridden: length_x = {}, length_y = {} d", list_s(s.length_x), list_s(s.length_y));
}

std::string scale_line(const SeriesScale& s) {
  return fmt::format("{}: W = {} d, {} grains, h = {} d, travel {}", s.series, list_s(s.width), list_s(s.grains),
                     list_s(s.depth), travel_s(s));
}

// ours / paper for a single value, else "".
std::string ratio_s(const std::set<double>& ours, double paper) {
  if (ours.size() != 1 || !(paper > 0)) return "";
  return num(*ours.begin() / paper, 3);
}

std::string travel_ratio(const SeriesScale& s) {
  std::vector<std::string> r;
  for (const auto& [d, vs] : s.travel) r.push_back(num(d / paper::scale().travel, 3));
  return fmt::format("{}", fmt::join(r, ", "));
}

std::string scale_table(const SeriesScale& s) {
  const auto& p = paper::scale();
  const std::set<double> paper_depths(p.depths.begin(), p.depths.end());
  const std::string pdepth = s.depth_series ? list_s(paper_depths) : num(p.depth);
  const std::string pvel = s.depth_series ? "1, 5" : fmt::format("{} .. {} (the list is not printed)", num(p.v_lo), num(p.v_hi));
  const std::string pmu = s.depth_series ? "0.1" : "0, 0.1, 0.5";
  Rows rows{{"box width W (d)", num_w(p.box_width), list_s(s.width), ratio_s(s.width, p.box_width)},
            {"grains", num_w(p.grains), list_s(s.grains), ratio_s(s.grains, p.grains)},
            {"depth h (d)", pdepth, list_s(s.depth), s.depth_series ? "" : ratio_s(s.depth, p.depth)},
            {"travel (d)", num_w(p.travel), travel_s(s), travel_ratio(s)},
            {"velocities v (sqrt(dg))", pvel, list_s(s.velocities), ""},
            {"frictions mu", pmu, list_s(s.mus), ""},
            {"shapes", "S1 .. S7", fmt::format("{}", fmt::join(s.shapes, ", ")), ""},
            {"intruder size", "10 d across the flow", size_s(s), ""},
            {"cases", "", fmt::format("{} ({} with a stored configuration)", s.cases, s.configured), ""}};
  return markdown_table({"", "paper", "ours", "ours / paper"}, rows);
}

// ---------------------------------------------------------------- context

struct Ctx {
  const Campaign& c;
  const Analysis& a;
  const CampaignRecords& rec;
  std::vector<SeriesScale> scale;
  fs::path out;
  ReproduceOptions o;
  const Ctx* beside = nullptr;  // --beside: the other campaign, for its claim verdicts
};

const SeriesScale* series_of(const Ctx& x, const std::string& name) {
  for (const auto& s : x.scale)
    if (s.series == name) return &s;
  return nullptr;
}

// Whether the campaign has a case of a velocity series for (shape, mu), done or not.
bool has_cases(const Ctx& x, const std::string& shape, double mu) {
  for (const auto& r : x.rec.cases)
    if (r.shape == shape && std::fabs(r.mu - mu) < 1e-12 && !is_depth_series(x.c, *series_of(x, r.series))) return true;
  return false;
}

// The fit of (shape, mu) at the main depth over our ranges, or over the paper's (paper_ranges).
const FitRow* fit_of(const Ctx& x, const std::string& shape, double mu, bool paper_ranges = false) {
  for (const auto& f : paper_ranges ? x.a.fits_paper : x.a.fits)
    if (f.shape == shape && std::fabs(f.mu - mu) < 1e-12 && f.depth == x.c.main_depth) return &f;
  return nullptr;
}

// (ours - paper) / err_ours, to 2 digits.
std::string z_s(const Value& ours, double paper) {
  if (!ours.ok() || !std::isfinite(paper)) return "";
  if (!ours.has_err()) return "n/a (no error)";
  const double z = (ours.mean - paper) / ours.err;
  return std::fabs(z) >= 100 ? num(z, 3) : fmt::format("{:.1f}", z);
}

// A path as the reader would type it: relative to the working directory when below it.
std::string shown(const fs::path& p) {
  std::error_code ec;
  const fs::path r = fs::relative(p, fs::current_path(), ec);
  if (!ec && !r.empty() && *r.begin() != "..") return r.generic_string();
  return p.generic_string();
}

// ---------------------------------------------------------------- header

std::string status_s(const Campaign& c) {
  std::vector<std::string> s;
  int total = 0;
  for (const auto& [st, n] : c.status_counts) {
    s.push_back(fmt::format("{} {}", n, st));
    total += n;
  }
  return fmt::format("{} cases: {}", total, fmt::join(s, ", "));
}

std::string db_s(const Ctx& x) { return x.o.db_arg.empty() ? shown(x.c.db) : x.o.db_arg; }
std::string out_s(const Ctx& x) { return x.o.out_arg.empty() ? shown(x.out) : x.o.out_arg; }

std::string plot_command(const Ctx& x) {
  return fmt::format("dragdem plot {} -o {}", db_s(x), (fs::path(out_s(x)) / x.o.figures).generic_string());
}

std::string regenerate_s(const Ctx& x) {
  std::string cmd = fmt::format("{} && dragdem reproduce {} --out {}", plot_command(x), db_s(x), out_s(x));
  if (x.o.figures != "figures") cmd += " --figures " + x.o.figures;
  if (x.o.tables != "tables") cmd += " --tables " + x.o.tables;
  if (!x.o.beside.empty()) cmd += " --beside " + shown(x.o.beside);
  return cmd;
}

std::string header(const Ctx& x) {
  const auto& m = x.rec.meta;
  std::vector<std::string> scale;
  for (const auto& s : x.scale) scale.push_back(scale_line(s));
  const auto cf = m.find("campaign_file");
  Rows rows{{"campaign", fmt::format("{} (database `{}`{})", x.c.name.empty() ? "(unnamed)" : x.c.name, shown(x.c.db),
                                     x.c.created.empty() ? "" : ", created " + x.c.created)},
            {"scale", scale.empty() ? "unknown" : fmt::format("{}", fmt::join(scale, "; "))},
            {"cases", status_s(x.c)},
            {"generated", fmt::format("{} by dragdem {}", iso_utc_now(), DRAGDEM_GIT_DESCRIBE)},
            {"regenerate", fmt::format("`{}`", regenerate_s(x))}};
  if (cf != m.end() && !cf->second.empty())
    rows.push_back({"the campaign itself", fmt::format("`dragdem sweep {}` (resumable)", shown(cf->second))});
  std::string md = "# Reproduction: \"Role of shape on the forces on an intruder moving through a dense granular "
                   "medium\"\n\n";
  md += markdown_table({"", ""}, rows) + "\n";
  md += fmt::format("The paper's values come from its tex (the line is given for each); ours from `dragdem analyze` "
                    "(every table, with methods, in [{0}/report.md]({0}/report.md) and the CSV files beside it; "
                    "docs/analysis.md). Errors are one standard error; \"z\" is (ours - paper) / our error. Ours are "
                    "at h = {1}.\n\n",
                    x.o.tables, num(x.c.main_depth));
  return md;
}

std::string scale_section(const Ctx& x) {
  std::string md = "## The campaign beside the paper's\n\n";
  if (x.scale.empty()) return md + "The database lists no cases.\n\n";
  for (const auto& s : x.scale)
    md += fmt::format("Series `{}` ({} series; paper: lines 24, 49, 57, 225):\n\n{}\n", s.series,
                      s.depth_series ? "a depth" : "a velocity", scale_table(s));
  return md;
}

// ---------------------------------------------------------------- Table 1

struct Cell {
  bool ok = false;
  Value v;
  double r2 = kNaN;
  int n = 0;
  std::string note;
};

Cell cell_of(const FitRow& f, int q) {
  if (q == 0) return {f.eps_ok, {-f.eps.eps, f.eps.eps_err}, f.eps.r2, static_cast<int>(f.eps.n), f.eps_note};
  if (q == 1) return {f.z1_ok, {f.z1.exponent, f.z1.exponent_err}, f.z1.r2, static_cast<int>(f.z1.n), f.z1_note};
  return {f.z2_ok, {f.z2.exponent, f.z2.exponent_err}, f.z2.r2, static_cast<int>(f.z2.n), f.z2_note};
}
double paper_value(const paper::Table1Row& p, int q) { return q == 0 ? p.minus_eps : (q == 1 ? p.zeta1 : p.zeta2); }
double paper_r2(const paper::Table1Row& p, int q) { return q == 0 ? kNaN : (q == 1 ? p.r2_zeta1 : p.r2_zeta2); }
const char* const kQuantity[3] = {"-eps (N = N0 exp(eps v))", "zeta1 (regime II)", "zeta2 (regime III)"};

struct Tally {
  int compared = 0, within = 0;
};

std::vector<std::string> t1_row(const Ctx& x, const paper::Table1Row& p, int q, Tally& t) {
  const FitRow* f = fit_of(x, p.shape, p.mu);
  std::vector<std::string> r{p.shape, mu_s(p.mu), fmt::format("{} (l. {})", num(paper_value(p, q), 4), p.line)};
  const std::string pr2 = std::isfinite(paper_r2(p, q)) ? num(paper_r2(p, q), 3) : "-";
  if (!f) {
    r.insert(r.end(), {has_cases(x, p.shape, p.mu) ? "no done case yet" : "not in this campaign", "", pr2, "", "", "", ""});
    return r;
  }
  const Cell c = cell_of(*f, q);
  if (c.ok && c.v.has_err()) {
    ++t.compared;
    t.within += std::fabs(c.v.mean - paper_value(p, q)) <= x.c.settings.sigma * c.v.err;
  }
  // The same fit over the paper's printed range (l. 184), where it has points.
  const FitRow* fp = fit_of(x, p.shape, p.mu, true);
  const Cell cp = fp ? cell_of(*fp, q) : Cell{};
  const std::string over_paper =
      cp.ok ? fmt::format("{} ({} points)", pm(cp.v), cp.n) : (cp.note.empty() ? "n/a" : "n/a (" + cp.note + ")");
  r.insert(r.end(), {c.ok ? pm(c.v) : "n/a", c.ok ? z_s(c.v, paper_value(p, q)) : "", pr2,
                     c.ok ? num(c.r2, 3) : "", c.ok ? std::to_string(c.n) : "", over_paper, c.ok ? "" : c.note});
  return r;
}

// Our mean over shapes at one mu: plain mean, sd / sqrt(n).
Value our_mean(const Ctx& x, double mu, int q, int& n) {
  std::vector<double> v;
  for (const auto& f : x.a.fits)
    if (std::fabs(f.mu - mu) < 1e-12 && f.depth == x.c.main_depth && cell_of(f, q).ok) v.push_back(cell_of(f, q).v.mean);
  n = static_cast<int>(v.size());
  if (v.empty()) return {};
  const auto m = analysis::weighted_mean(v);
  return {m.mean, m.err};
}

double paper_mean(double mu, int q) {
  double s = 0;
  int n = 0;
  for (const auto& p : paper::table1())
    if (std::fabs(p.mu - mu) < 1e-12) {
      s += paper_value(p, q);
      ++n;
    }
  return n ? s / n : kNaN;
}

std::vector<std::string> t1_mean_row(const Ctx& x, const paper::Table1Row& p, int q) {
  int n = 0;
  const Value ours = our_mean(x, p.mu, q, n);
  const double printed = paper_value(p, q), computed = paper_mean(p.mu, q);
  const std::string pr = std::isfinite(printed) ? fmt::format("{} printed (l. {}; = S7's row), {} the mean of its rows",
                                                              num(printed, 4), p.line, num(computed, 4))
                                                : fmt::format("- printed (l. {}); {} the mean of its rows", p.line,
                                                              num(computed, 4));
  return {"Mean", mu_s(p.mu), pr, n ? pm(ours) : "n/a", n ? z_s(ours, computed) : "", "", "",
          n ? fmt::format("{} shapes", n) : "", "", "z against the mean of the paper's rows"};
}

// "1.05 (0.52 to 2.4, 21 fits)": the plain mean and range of some fits' values.
std::string spread(const std::vector<double>& v) {
  if (v.empty()) return "n/a";
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  double s = 0;
  for (double x : v) s += x;
  const double mean = s / static_cast<double>(v.size());
  return fmt::format("{} ({} to {}, {} fits)", num(mean, 3), num(*lo, 3), num(*hi, 3), v.size());
}

// zeta1 leans on eps (the fit divides F_K by exp(eps v)); two more fits of the
// same points say how much of a zeta1 difference is the contact decay's.
std::string zeta1_parts_paragraph(const Ctx& x) {
  std::vector<double> own, at_paper, paper;
  int within = 0;
  for (const auto& f : x.a.fits) {
    if (!f.z1_ok || f.depth != x.c.main_depth) continue;
    own.push_back(f.z1_without_eps.mean);
    if (const auto* p = paper1(f.shape, f.mu); p && f.z1_at_paper_eps.ok()) {
      at_paper.push_back(f.z1_at_paper_eps.mean);
      paper.push_back(p->zeta1);
      const Value& z = f.z1_at_paper_eps;
      within += z.has_err() && std::fabs(z.mean - p->zeta1) <= x.c.settings.sigma * z.err;
    }
  }
  if (own.empty()) return "";
  return fmt::format(
      "zeta1 leans on eps: the fit divides F_K by N/N0 = exp(eps v), so zeta1 is F_K's own power over regime II "
      "minus eps times a positive constant, and a contact number that falls faster gives a larger zeta1 for the "
      "same drag. F_K's own power (no exp(eps v) factor): {}. zeta1 with eps fixed at the paper's value of each "
      "shape and mu: {}, against the paper's zeta1 {}; {} of {} within {} errors of the paper's value "
      "(table1.csv: zeta1_without_eps, zeta1_at_paper_eps).\n\n",
      spread(own), spread(at_paper), spread(paper), within, at_paper.size(), num(x.c.settings.sigma));
}

std::string table1_section(const Ctx& x) {
  std::string md = "## Table 1: contact and kinetic-drag fits\n\n";
  md += "The paper's Table 1 (tex lines 140-182) beside our fits at the main depth. Its \"Mean\" rows repeat S7's "
        "values (a misprint); the mean of its own rows is given beside them.\n\n";
  const Settings& ps = x.a.paper_settings;
  md += fmt::format("\"ours\" is fitted over our ranges (eps over {}, zeta1 over {}, zeta2 over {}); \"ours over the "
                    "paper's range\" over the ranges the paper prints (l. 184: regime II 8-12, III 10-12; eps over "
                    "regimes I and II, {}), ends included, where they hold the 3 points a fit needs "
                    "(tables/table1_paper_ranges.csv). ln N is curved in v, so eps depends on the range.\n\n",
                    range_s(x.c.settings.eps), range_s(x.c.settings.regime2), range_s(x.c.settings.regime3),
                    range_s(ps.eps));
  for (int q = 0; q < 3; ++q) {
    Tally t;
    Rows rows;
    for (const auto& p : paper::table1()) rows.push_back(t1_row(x, p, q, t));
    for (const auto& p : paper::table1_mean_rows()) rows.push_back(t1_mean_row(x, p, q));
    md += fmt::format("### {}\n\n", kQuantity[q]);
    md += markdown_table({"Shape", "mu", "paper", "ours", "z", "paper R^2", "our R^2", "points",
                          "ours over the paper's range", "note"},
                         rows) +
          "\n";
    md += fmt::format("{} of {} cells with an error lie within {} standard errors (ours) of the paper's value.\n\n",
                      t.within, t.compared, num(x.c.settings.sigma));
    if (q == 1) md += zeta1_parts_paragraph(x);
  }
  return md;
}

// ---------------------------------------------------------------- Table 2

// The mean over mu of one of a shape's phi values (sd / sqrt(n)), and the values per mu.
Value phi_over_mu(const Ctx& x, const std::string& shape, Value FitRow::*phi, std::string* per_mu_text = nullptr) {
  std::vector<double> phis;
  std::vector<std::string> per_mu;
  Value one;
  for (const auto& f : x.a.fits) {
    if (f.shape != shape || f.depth != x.c.main_depth || !(f.*phi).ok()) continue;
    phis.push_back((f.*phi).mean);
    one = f.*phi;
    per_mu.push_back(fmt::format("mu = {}: {}", mu_s(f.mu), pm(f.*phi)));
  }
  if (per_mu_text) *per_mu_text = fmt::format("{}", fmt::join(per_mu, "; "));
  if (phis.size() <= 1) return one;
  const auto m = analysis::weighted_mean(phis);
  return {m.mean, m.err};
}

std::vector<std::string> t2_row(const Ctx& x, const paper::Table2Row& p) {
  const auto shape = body::default_shape(p.shape);
  const double lcs = body::cross_section(shape) / body::perimeter(shape);
  std::string per_mu;
  const Value mean = phi_over_mu(x, p.shape, &FitRow::phi, &per_mu);
  const Value pairs = phi_over_mu(x, p.shape, &FitRow::phi_pairs);
  return {p.shape,
          fmt::format("{} (l. {})", num(p.phi_sim, 2), p.line),
          mean.ok() ? pm(mean) : "n/a",
          mean.ok() ? z_s(mean, p.phi_sim) : "",
          per_mu,
          pairs.ok() ? pm(pairs) : "n/a",
          num(p.lcs_over_S, 2),
          num(lcs, 3)};
}

std::string table2_section(const Ctx& x) {
  std::string md = "## Table 2: phi = N_inf / N_0 against l_cs / S\n\n";
  md += fmt::format("The paper's Table 2 (tex lines 117-135) beside ours: N_0 from the contact fit, N_inf the mean N "
                    "over v in {}; our phi per shape is the mean over mu (sd / sqrt(n)). Our l_cs / S is our shapes' "
                    "geometry: S2 is 20 d x 10 d as the text says (0.167; the paper's 0.20 implies 15 d x 10 d), S5 "
                    "is 6.7 d x 10 d (not printed). Our N counts the distinct grains touching the intruder (as in Tables 1 and 2, "
                    "Fig. 4 and every claim); \"contact pairs\" counts grain-surface-disk contacts (a grain touching two "
                    "surface disks counts twice, as LAMMPS's compute contact/atom on the intruder's atoms would), from "
                    "each case's profile_theta.csv over the same steady state (tables/table2.csv: eps_pairs, "
                    "phi_pairs).\n\n",
                    range_s(x.c.settings.nsat));
  Rows rows;
  for (const auto& p : paper::table2()) rows.push_back(t2_row(x, p));
  md += markdown_table({"Shape", "paper phi", "our phi (mean over mu)", "z", "ours per mu", "ours, contact pairs",
                        "paper l_cs/S", "our l_cs/S"},
                       rows) +
        "\n";
  return md;
}

// ---------------------------------------------------------------- regimes and yield drag

std::string ours_bound(const std::string& key, const Settings& s) {
  const std::map<std::string, const Range*> ranges{
      {"regime1", &s.regime1},   {"regime2", &s.regime2},   {"regime3", &s.regime3},
      {"lift_low", &s.lift_low}, {"lift_mid", &s.lift_mid}, {"lift_high", &s.lift_high},
      {"s2_lift_peak", &s.s2_lift_peak}, {"lift_flat_mu0", &s.lift_flat_mu0}, {"constant_end", &s.constant_end}};
  const std::map<std::string, const double*> numbers{
      {"drag_high_above", &s.drag_high_above}, {"drag_low_below", &s.drag_low_below},
      {"approx_tol", &s.approx_tol},           {"depth_approx_tol", &s.depth_approx_tol},
      {"depth_spread_max", &s.depth_spread_max}};
  if (auto it = ranges.find(key); it != ranges.end()) return range_s(*it->second);
  if (auto it = numbers.find(key); it != numbers.end()) return num(*it->second);
  return "n/a";
}

std::string bounds_table(const Ctx& x) {
  Rows rows;
  for (const auto& b : paper::bounds()) {
    const std::string pv = b.lo == b.hi ? num(b.lo) : fmt::format("{} < v < {}", num(b.lo), num(b.hi));
    rows.push_back({b.what, fmt::format("{} (l. {})", pv, b.line), b.printed,
                    fmt::format("`{}` = {}", b.key, ours_bound(b.key, x.c.settings))});
  }
  return markdown_table({"quantity", "paper", "printed", "ours (analysis setting)"}, rows);
}

std::string extent_s(const FitRow& f) {
  if (std::isfinite(f.v_break)) return fmt::format("constant up to v = {}, rises at v = {}", num(f.v_const), num(f.v_break));
  if (f.v_const > f.v_min) return fmt::format("constant up to the highest v = {}", num(f.v_const));
  return "no higher steady velocity";
}

std::string yield_table(const Ctx& x) {
  const auto mus = x.c.mus();
  Rows rows;
  for (const auto& shape : x.c.shapes()) {
    std::vector<std::string> r{shape};
    for (double mu : mus) {
      const FitRow* f = fit_of(x, shape, mu);
      if (!f || !f->F_Y.ok()) {
        r.push_back("");
        continue;
      }
      r.push_back(fmt::format("{} (v = {}); {}", pm(f->F_Y), num(f->v_min), extent_s(*f)));
    }
    rows.push_back(r);
  }
  std::vector<std::string> head{"Shape"};
  for (double mu : mus) head.push_back(fmt::format("mu = {}: F_Y; constant-drag regime", mu_s(mu)));
  return markdown_table(head, rows);
}

std::string regimes_section(const Ctx& x) {
  std::string md = "## Yield drag, regime bounds and thresholds\n\n";
  md += "The velocity ranges and thresholds the paper quotes, beside the analysis settings this report used (meta "
        "'analysis' of the database, defaults in docs/analysis.md). The paper's regime bounds overlap (l. 184); ours "
        "are chosen so that every fit has points.\n\n";
  md += bounds_table(x) + "\n";
  md += "The paper prints no yield-drag values, only their ordering (claim `yield_drag` below) and that friction "
        "brings a constant-drag regime ending near v = 1.12-1.23 (l. 96; regime I, l. 184: 1 < v < 4). Ours (F_Y = "
        "F_D at the lowest steady velocity; the extent below is descriptive, constant while |F_D - F_Y| <= max(" +
        num(x.c.settings.const_drag_tol) + " F_Y, " + num(x.c.settings.sigma) + " sigma)):\n\n";
  return md + yield_table(x) + "\n";
}

// ---------------------------------------------------------------- figures

bool known_figure(const std::string& name) {
  for (const auto& f : figure_specs())
    if (f.name == name) return true;
  return false;
}

// The snapshots (`dragdem snapshot`, as tools/reproduce names them) found
// in DIR/snapshots, for the paper's snapshot figure.
std::string snapshot_links(const Ctx& x) {
  std::vector<std::string> pngs;
  const fs::path dir = x.out / "snapshots";
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".png") pngs.push_back(e.path().filename().string());
  if (pngs.empty()) return "";
  std::sort(pngs.begin(), pngs.end(), [](const std::string& a, const std::string& b) {
    // S2_mu0_v8 before S2_mu0_v12: by the number after the last 'v'.
    auto v = [](const std::string& s) { return std::atof(s.c_str() + s.rfind('v') + 1); };
    return v(a) < v(b);
  });
  std::string md = "Ours, the final state of each run (`dragdem snapshot`, grains coloured by speed):\n\n";
  for (const auto& p : pngs) md += fmt::format("![{}](snapshots/{})\n\n", fs::path(p).stem().string(), p);
  return md;
}

std::string figure_block(const Ctx& x, const paper::Figure& f) {
  std::string md = fmt::format("### Fig. {}: {} (tex l. {})\n\n", f.number, f.gist, f.line);
  if (f.ours.empty()) return md + fmt::format("Not drawn here: {}.\n\n", f.instead) + (f.number == 6 ? snapshot_links(x) : "");
  for (const auto& name : f.ours) {
    if (!known_figure(name)) throw Error("internal: paper_reference names an unknown figure " + name);
    const fs::path rel = fs::path(x.o.figures) / (name + ".png");
    md += fmt::format("![Fig. {} ({})]({})\n\n", f.number, name, rel.generic_string());
    if (!fs::exists(x.out / rel))
      md += fmt::format("({} is missing: `{}` draws it where the campaign has its data.)\n\n", rel.generic_string(),
                        plot_command(x));
  }
  return md;
}

std::string figures_section(const Ctx& x) {
  std::string md = "## Figures\n\n";
  md += fmt::format("The paper's figures beside ours (`dragdem plot`, PNG and PDF in {}/; hollow markers: no steady "
                    "state). Our forces are at h = {}, the paper's at h = 105: compare shapes, slopes and orderings, "
                    "not magnitudes.\n\n",
                    x.o.figures, num(x.c.main_depth));
  for (const auto& f : paper::figures()) md += figure_block(x, f);
  return md;
}

// ---------------------------------------------------------------- cases left out

std::string one_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  const auto nl = s.find_last_of('\n');
  if (nl != std::string::npos) s = s.substr(nl + 1);
  if (s.size() > 160) s = s.substr(0, 157) + "...";
  return s;
}

Rows failed_rows(const Ctx& x) {
  Rows rows;
  for (const auto& r : x.rec.cases)
    if (r.status == "failed")
      rows.push_back({std::to_string(r.id), r.series, r.shape, mu_s(r.mu), num(r.velocity), num(r.depth),
                      std::to_string(r.replica), one_line(r.error)});
  return rows;
}

std::string excluded_section(const Ctx& x) {
  std::string md = "## Cases left out\n\n";
  Rows unsteady, nodata;
  const Rows failed = failed_rows(x);
  for (const auto& n : x.c.excluded) {
    std::vector<std::string> r{std::to_string(n.id), n.series, n.shape, mu_s(n.mu), num(n.velocity), num(n.depth),
                               std::to_string(n.replica)};
    if (n.reason == "steady state not reached") {
      unsteady.push_back(r);
    } else {
      r.push_back(n.reason);
      nodata.push_back(r);
    }
  }
  const std::vector<std::string> head{"id", "series", "shape", "mu", "v", "h", "replica"};
  auto with = [&](std::string last) { auto h = head; h.push_back(std::move(last)); return h; };
  md += fmt::format("Without a steady state (excluded from every fit and ordering; shown hollow in the figures): "
                    "{}.\n\n", unsteady.size());
  if (!unsteady.empty()) md += markdown_table(head, unsteady) + "\n";
  if (!nodata.empty()) md += "Done but without data:\n\n" + markdown_table(with("reason"), nodata) + "\n";
  md += fmt::format("Failed: {}.\n\n", failed.size());
  if (!failed.empty()) md += markdown_table(with("error (last line)"), failed) + "\n";
  const int pending = x.c.status_counts.count("pending") ? x.c.status_counts.at("pending") : 0;
  const int running = x.c.status_counts.count("running") ? x.c.status_counts.at("running") : 0;
  if (pending + running)
    md += fmt::format("Not run yet: {} pending, {} running (the campaign is incomplete; `dragdem sweep` resumes it).\n\n",
                      pending, running);
  return md;
}

// ---------------------------------------------------------------- what differs

const SeriesScale* first_series(const Ctx& x, bool depth) {
  for (const auto& s : x.scale)
    if (s.depth_series == depth) return &s;
  return nullptr;
}

// ---------------------------------------------------------------- claims

// "W = 100, h = 30": the box and depth a claim's verdict was reached at.
std::string scale_words(const Ctx& x, bool depth) {
  const SeriesScale* s = first_series(x, depth);
  if (!s) return "";
  return fmt::format("W = {}, h = {}", list_s(s->width), depth ? list_s(s->depth) : num(x.c.main_depth));
}

// "quick (h = 10)": the other campaign's name and its main depth.
std::string beside_name(const Ctx& x) {
  return fmt::format("{} (h = {})", x.c.name.empty() ? "(unnamed)" : x.c.name, num(x.c.main_depth));
}

ClaimsView claims_view(const Ctx& x) {
  return {x.a, x.c.settings.sigma, scale_words(x, false), scale_words(x, true), beside_name(x)};
}

std::string claims_section(const Ctx& x) {
  const ClaimsView ours = claims_view(x);
  if (!x.beside) return claims_markdown(ours, nullptr, "");
  const ClaimsView other = claims_view(*x.beside);
  return claims_markdown(ours, &other, shown(x.beside->c.db));
}

std::string times_s(const std::string& ratio) { return ratio.empty() ? "" : " (x " + ratio + ")"; }

std::string reduction_bullets(const SeriesScale& s) {
  const auto& p = paper::scale();
  std::string md;
  md += fmt::format("- Box: W = {} d against the paper's {} d{}, {} grains against {}{}.\n", list_s(s.width),
                    num_w(p.box_width), times_s(ratio_s(s.width, p.box_width)), list_s(s.grains), num_w(p.grains),
                    times_s(ratio_s(s.grains, p.grains)));
  md += fmt::format("- Depth: h = {} d against {} d{}. The paper finds F_D linear in h (l. 225), so our forces "
                    "are not comparable in magnitude with the paper's: only exponents, ratios and orderings are "
                    "compared.\n",
                    list_s(s.depth), num_w(p.depth), times_s(ratio_s(s.depth, p.depth)));
  md += fmt::format("- Travel: {} against {} d{}: shorter averages, larger errors, and a transient that is a "
                    "larger part of each run.\n",
                    travel_s(s), num_w(p.travel), times_s(travel_ratio(s)));
  md += fmt::format("- Velocities: {} (the paper: {} to {}, its list not printed).\n", list_s(s.velocities),
                    num(p.v_lo), num(p.v_hi));
  if (!s.length_x.empty() || !s.length_y.empty())
    md += fmt::format("- Intruder: {} instead of the paper's 10 d across the flow.\n", size_s(s));
  return md;
}

std::string outcome_bullet(const Ctx& x) {
  std::map<ClaimVerdict, int> k;
  int untestable_yet = 0;
  const auto os = claim_outcomes(claims_view(x));
  for (const auto& o : os) {
    if (!o.def->evaluate)
      ++untestable_yet;
    else
      k[o.j.verdict]++;
  }
  return fmt::format("- Outcome on this campaign: of {} claims, {} reproduced, {} reproduced where tested (the "
                     "campaign lacks some of their shapes or frictions), {} not reproduced at this scale, {} "
                     "consistent but not resolved, {} not testable on this campaign, {} not testable yet (details "
                     "above).\n",
                     os.size(), k[ClaimVerdict::reproduced], k[ClaimVerdict::reproduced_in_part],
                     k[ClaimVerdict::not_reproduced],
                     k[ClaimVerdict::unresolved], k[ClaimVerdict::not_testable], untestable_yet);
}

// Whether the runs' beds stayed at rest (summary.json's bed_drift): in a
// narrow periodic box the grains above the intruder slide with it, and the
// drag is then partly the strength of the layer below.
std::string bed_drift_bullet(const Ctx& x) {
  std::vector<double> over;
  long carried = 0;
  for (const auto& r : x.rec.cases) {
    if (r.status != "done" || !r.overburden_vx_over_v) continue;
    over.push_back(*r.overburden_vx_over_v);
    carried += r.carried.value_or(false);  // the run's own verdict (summary.json's bed_drift.carried)
  }
  if (over.empty())
    return "- Bed drift: not recorded (runs made before dragdem a463632); `tools/bed-drift` measures it from the "
           "cases' checkpoints.\n";
  const auto [lo, hi] = std::minmax_element(over.begin(), over.end());
  return fmt::format("- Bed drift: in {} of {} done cases the grains above the intruder moved at more than {} of its "
                     "speed at the end of the run (over/v from {:.2f} to {:.2f}); where they do, the bed is carried "
                     "along and the drag is partly the strength of the layer below, not the intruder's "
                     "(docs/analysis.md, \"Is the bed carried along?\").\n",
                     carried, over.size(), observe::kCarriedShare, *lo, *hi);
}

std::string differences_section(const Ctx& x) {
  std::string md = "## What differs and why\n\n";
  md += fmt::format("The campaign's configuration as stored in the database (case_spec of each case), against the "
                    "paper's section 2. {}.\n\n",
                    status_s(x.c));
  if (const auto* v = first_series(x, false)) md += "Velocity series `" + v->series + "`:\n\n" + reduction_bullets(*v) + "\n";
  if (const auto* d = first_series(x, true)) {
    const auto& p = paper::scale();
    md += fmt::format("Depth series `{}`: h = {} d at v = {}, mu = {}, shapes {} (the paper: h = 15 .. 170 d at v = 1 "
                      "and 5, mu = 0.1, all 7 shapes); W = {} d, {} grains, travel {} (the paper: {} d, {}, {} d).\n\n",
                      d->series, list_s(d->depth), list_s(d->velocities), list_s(d->mus),
                      fmt::join(d->shapes, ", "), list_s(d->width), list_s(d->grains), travel_s(*d),
                      num_w(p.box_width), num_w(p.grains), num_w(p.travel));
  } else {
    md += "No depth series: the depth claims are not testable on this campaign.\n\n";
  }
  md += "- Shapes: S2 is 20 d x 10 d as the paper's text says; its Table 2 implies 15 d x 10 d (l. 127). S5's size is "
        "not printed; ours is 6.7 d x 10 d (DESIGN.md section 6).\n";
  md += fmt::format("- Steady state: {} done case(s) never reached one and are left out (above).\n",
                    std::count_if(x.c.excluded.begin(), x.c.excluded.end(),
                                  [](const CaseNote& n) { return n.reason == "steady state not reached"; }));
  md += bed_drift_bullet(x);
  md += outcome_bullet(x) + "\n";
  return md;
}

std::string misprints_section() {
  std::string md = "## Misprints noticed in the paper (not corrected above)\n\n";
  for (const auto& m : paper::misprints()) md += fmt::format("- l. {}: {}.\n", m.line, m.text);
  return md + "\n";
}

std::string reproduction_markdown(const Ctx& x) {
  return header(x) + scale_section(x) + table1_section(x) + table2_section(x) + regimes_section(x) +
         claims_section(x) + figures_section(x) + excluded_section(x) + differences_section(x) + misprints_section();
}

void check_relative(const std::string& p, const char* option) {
  if (p.empty() || fs::path(p).is_absolute())
    throw Error(fmt::format("reproduce: {} '{}' must be a relative path (below --out)", option, p));
}

}  // namespace

int reproduce(const fs::path& db, const fs::path& out_dir, const ReproduceOptions& o) {
  check_relative(o.figures, "--figures");
  check_relative(o.tables, "--tables");
  const Campaign c = load_campaign_checked(db);
  const CampaignRecords rec = load_records(db);
  const Analysis a = analyze_campaign(c);
  fs::create_directories(out_dir);
  write_analysis_files(c, a, out_dir / o.tables);
  Ctx x{c, a, rec, campaign_scale(c, rec), out_dir, o};
  // The other campaign is read and analysed as ours is; only its verdicts are shown.
  std::optional<Campaign> c2;
  std::optional<CampaignRecords> rec2;
  std::optional<Analysis> a2;
  std::optional<Ctx> x2;
  if (!o.beside.empty()) {
    c2 = load_campaign_checked(o.beside);
    rec2 = load_records(o.beside);
    a2 = analyze_campaign(*c2);
    x2.emplace(Ctx{*c2, *a2, *rec2, campaign_scale(*c2, *rec2), out_dir, o});
    x.beside = &*x2;
  }
  const fs::path md = out_dir / "REPRODUCTION.md";
  io::write_file_atomically(md, reproduction_markdown(x));
  fmt::print("[reproduce] wrote {} and the tables of `dragdem analyze` in {}\n", md.string(),
             (out_dir / o.tables).string());
  return 0;
}

}  // namespace dragdem::report

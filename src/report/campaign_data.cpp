#include "report/campaign_data.hpp"

#include <fmt/format.h>
#include <sqlite3.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <tuple>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/table.hpp"

namespace dragdem::report {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// ---------------------------------------------------------------- settings

bool read_range(const json& j, const std::string& key, Range& out, std::vector<std::string>& warnings) {
  if (!j.contains(key)) return false;
  const auto& v = j[key];
  if (v.is_array() && v.size() == 2 && v[0].is_number() && v[1].is_number()) {
    const double lo = v[0].get<double>(), hi = v[1].get<double>();
    if (std::isfinite(lo) && std::isfinite(hi) && lo <= hi) {
      out = {lo, hi};
      return true;
    }
  }
  warnings.push_back(fmt::format("analysis setting '{}' = {} is not [lo, hi] with lo <= hi; the default [{}, {}] is used",
                                 key, v.dump(), out[0], out[1]));
  return false;
}

bool read_number(const json& j, const std::string& key, double& out, std::vector<std::string>& warnings,
                 bool positive = true) {
  if (!j.contains(key)) return false;
  const auto& v = j[key];
  if (v.is_number() && std::isfinite(v.get<double>()) && (!positive || v.get<double>() > 0)) {
    out = v.get<double>();
    return true;
  }
  warnings.push_back(fmt::format("analysis setting '{}' = {} is not a {}number; the default {} is used", key, v.dump(),
                                 positive ? "positive " : "", out));
  return false;
}

// ---------------------------------------------------------------- sqlite

struct Db {
  sqlite3* h = nullptr;
  explicit Db(const fs::path& p) {
    if (!fs::exists(p)) throw Error(fmt::format("{}: no such file", p.string()));
    if (sqlite3_open_v2(p.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
      const std::string msg = h ? sqlite3_errmsg(h) : "out of memory";
      sqlite3_close(h);
      throw Error(fmt::format("{}: cannot open as SQLite: {}", p.string(), msg));
    }
    sqlite3_busy_timeout(h, 5000);
  }
  ~Db() { sqlite3_close(h); }
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;
};

struct Stmt {
  sqlite3_stmt* s = nullptr;
  Stmt(Db& db, const std::string& sql, const fs::path& p) {
    if (sqlite3_prepare_v2(db.h, sql.c_str(), -1, &s, nullptr) != SQLITE_OK)
      throw Error(fmt::format("{}: not a dragdem campaign database ({})", p.string(), sqlite3_errmsg(db.h)));
  }
  ~Stmt() { sqlite3_finalize(s); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  std::optional<double> real(int c) const {
    if (sqlite3_column_type(s, c) == SQLITE_NULL) return std::nullopt;
    return sqlite3_column_double(s, c);
  }
  std::string text(int c) const {
    const auto* t = sqlite3_column_text(s, c);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  bool null(int c) const { return sqlite3_column_type(s, c) == SQLITE_NULL; }
};

// Columns 0-8 of a SELECT that starts with the CaseKey columns in order.
constexpr const char* kKeyColumns = "id, series, shape, mu, velocity, depth, replica, status, dir";
void read_key(const Stmt& st, CaseKey& r) {
  r.id = sqlite3_column_int64(st.s, 0);
  r.series = st.text(1);
  r.shape = st.text(2);
  r.mu = st.real(3).value_or(0);
  r.velocity = st.real(4).value_or(0);
  r.depth = st.real(5).value_or(0);
  r.replica = sqlite3_column_int64(st.s, 6);
  r.status = st.text(7);
  r.dir = st.text(8);
}

struct Row : CaseKey {
  Value F_D, F_L, N;
  double depth_achieved = kNaN;
  int steady = -1;  // -1 unknown
};

Value estimate_from(const json& means, const char* key) {
  Value v;
  if (means.is_object() && means.contains(key) && means[key].is_object()) {
    const auto& e = means[key];
    if (e.contains("mean") && e["mean"].is_number()) v.mean = e["mean"].get<double>();
    if (e.contains("stderr") && e["stderr"].is_number()) v.err = e["stderr"].get<double>();
  }
  return v;
}

// Fills what the row lacks (F_D, F_L, N, steady, depth) from the summary
// column or the case's summary.json.
void fill_from_summary(Row& r, const std::string& summary_text, const fs::path& base) {
  const bool need = !r.F_D.ok() || !r.F_L.ok() || !r.N.ok() || r.steady < 0;
  if (!need) return;
  json s;
  try {
    if (!summary_text.empty() && summary_text.front() == '{') s = json::parse(summary_text);
    if (!s.is_object()) {
      const fs::path p = base / r.dir / "summary.json";
      if (!fs::exists(p)) return;
      s = json::parse(io::read_file(p));
    }
  } catch (const std::exception&) {
    return;
  }
  if (!s.is_object()) return;
  const json means = s.value("means", json::object());
  if (!r.F_D.ok()) r.F_D = estimate_from(means, "F_D");
  if (!r.F_L.ok()) r.F_L = estimate_from(means, "F_L");
  if (!r.N.ok()) r.N = estimate_from(means, "N");
  if (r.steady < 0 && s.contains("steady_state") && s["steady_state"].is_object() &&
      s["steady_state"].contains("reached") && s["steady_state"]["reached"].is_boolean())
    r.steady = s["steady_state"]["reached"].get<bool>() ? 1 : 0;
  if (!std::isfinite(r.depth_achieved) && s.contains("depth") && s["depth"].is_number() && s["depth"].get<double>() > 0)
    r.depth_achieved = s["depth"].get<double>();
}

using VKey = std::tuple<std::string, double, double, double>;  // shape, mu, a, b

// The contact pairs of one run: the steady-state mean contacts per angular
// bin of profile_theta.csv summed over the bins; NaN when the file is missing.
Value pair_count(const fs::path& dir, const Value& N) {
  const fs::path f = dir / "profile_theta.csv";
  if (!fs::exists(f)) return {};
  try {
    double sum = 0;
    const io::Table t = io::read_table(f);  // held: column() refers into it
    for (double x : t.column("contacts")) sum += x;
    return {sum, N.has_err() && N.mean > 0 ? N.err * sum / N.mean : kNaN};
  } catch (const std::exception&) {
    return {};
  }
}

Point make_point(const std::vector<const Row*>& rows, const fs::path& base) {
  Point p;
  p.shape = rows.front()->shape;
  p.mu = rows.front()->mu;
  p.velocity = rows.front()->velocity;
  p.depth = rows.front()->depth;
  std::vector<const Row*> use;
  for (const Row* r : rows)
    if (r->steady != 0) use.push_back(r);
  p.unsteady = static_cast<int>(rows.size() - use.size());
  p.steady = !use.empty();
  if (use.empty()) use = rows;
  p.replicas = static_cast<int>(use.size());
  std::vector<Value> d, l, n, pairs;
  double hsum = 0;
  int hn = 0;
  for (const Row* r : use) {
    d.push_back(r->F_D);
    l.push_back(r->F_L);
    n.push_back(r->N);
    if (std::isfinite(r->depth_achieved)) {
      hsum += r->depth_achieved;
      ++hn;
    }
    p.dirs.push_back(base / r->dir);
    pairs.push_back(pair_count(base / r->dir, r->N));
  }
  p.F_D = combine_replicas(d);
  if (std::all_of(pairs.begin(), pairs.end(), [](const Value& v) { return v.ok(); })) p.N_pairs = combine_replicas(pairs);
  p.F_L = combine_replicas(l);
  p.N = combine_replicas(n);
  p.h = hn == static_cast<int>(use.size()) ? hsum / hn : p.depth;
  return p;
}

}  // namespace

// ---------------------------------------------------------------- public

Settings parse_settings(const std::string& text, std::vector<std::string>& warnings) {
  Settings s;
  if (text.empty()) return s;
  json j;
  try {
    j = json::parse(text);
  } catch (const std::exception& e) {
    warnings.push_back(fmt::format("meta 'analysis' is not valid JSON ({}); defaults are used", e.what()));
    return s;
  }
  if (!j.is_object()) {
    warnings.push_back("meta 'analysis' is not a JSON object; defaults are used");
    return s;
  }
  const std::vector<std::pair<std::string, Range*>> ranges{
      {"regime1", &s.regime1},   {"regime2", &s.regime2},       {"regime3", &s.regime3},
      {"nsat", &s.nsat},         {"lift_low", &s.lift_low},     {"lift_mid", &s.lift_mid},
      {"lift_high", &s.lift_high}, {"s2_lift_peak", &s.s2_lift_peak}, {"lift_flat_mu0", &s.lift_flat_mu0},
      {"constant_end", &s.constant_end}};
  const std::vector<std::pair<std::string, double*>> numbers{
      {"drag_high_above", &s.drag_high_above}, {"drag_low_below", &s.drag_low_below},
      {"approx_tol", &s.approx_tol},           {"depth_approx_tol", &s.depth_approx_tol},
      {"depth_spread_max", &s.depth_spread_max},
      {"const_drag_tol", &s.const_drag_tol},   {"sigma", &s.sigma}};
  std::set<std::string> known{"eps", "profile_mu", "profile_velocities"};
  for (auto& [k, r] : ranges) {
    known.insert(k);
    if (read_range(j, k, *r, warnings)) s.given.push_back(k);
  }
  for (auto& [k, d] : numbers) {
    known.insert(k);
    if (read_number(j, k, *d, warnings)) s.given.push_back(k);
  }
  s.eps = {s.regime1[0], s.regime2[1]};
  if (read_range(j, "eps", s.eps, warnings)) s.given.push_back("eps");
  if (j.contains("profile_mu")) {
    double m = kNaN;
    if (read_number(j, "profile_mu", m, warnings, false) && m >= 0) {
      s.profile_mu = m;
      s.given.push_back("profile_mu");
    }
  }
  if (j.contains("profile_velocities")) {
    const auto& v = j["profile_velocities"];
    bool ok = v.is_array() && !v.empty();
    if (ok)
      for (const auto& x : v) ok = ok && x.is_number() && x.get<double>() > 0;
    if (ok) {
      for (const auto& x : v) s.profile_velocities.push_back(x.get<double>());
      s.given.push_back("profile_velocities");
    } else {
      warnings.push_back(fmt::format("analysis setting 'profile_velocities' = {} is not a list of positive numbers; "
                                     "the default is used",
                                     v.dump()));
    }
  }
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!known.count(it.key())) warnings.push_back(fmt::format("analysis setting '{}' is not known; ignored", it.key()));
  return s;
}

Value combine_replicas(const std::vector<Value>& reps) {
  std::vector<Value> r;
  for (const auto& v : reps)
    if (v.ok()) r.push_back(v);
  Value out;
  if (r.empty()) return out;
  const double n = static_cast<double>(r.size());
  double s = 0, se2 = 0;
  bool all_err = true;
  for (const auto& v : r) {
    s += v.mean;
    if (std::isfinite(v.err) && v.err >= 0)
      se2 += v.err * v.err;
    else
      all_err = false;
  }
  out.mean = s / n;
  const double within = all_err ? std::sqrt(se2) / n : kNaN;
  double scatter = kNaN;
  if (r.size() >= 2) {
    double ss = 0;
    for (const auto& v : r) ss += (v.mean - out.mean) * (v.mean - out.mean);
    scatter = std::sqrt(ss / (n - 1) / n);
  }
  if (std::isfinite(within) && std::isfinite(scatter))
    out.err = std::max(within, scatter);
  else
    out.err = std::isfinite(within) ? within : scatter;
  return out;
}

std::vector<std::string> Campaign::shapes() const {
  std::set<std::string> s;
  for (const auto& p : velocity) s.insert(p.shape);
  for (const auto& p : depth) s.insert(p.shape);
  return {s.begin(), s.end()};
}

std::vector<double> Campaign::mus() const {
  std::set<double> s;
  for (const auto& p : velocity) s.insert(p.mu);
  for (const auto& p : depth) s.insert(p.mu);
  return {s.begin(), s.end()};
}

namespace {

// meta's name, created and analysis settings.
void read_meta(Db& db, const fs::path& db_path, Campaign& c) {
  std::string analysis_json;
  {
    Stmt st(db, "SELECT key, value FROM meta", db_path);
    while (sqlite3_step(st.s) == SQLITE_ROW) {
      const std::string k = st.text(0), v = st.text(1);
      if (k == "analysis") analysis_json = v;
      if (k == "name") c.name = v;
      if (k == "created") c.created = v;
    }
  }
  c.settings = parse_settings(analysis_json, c.warnings);
  if (analysis_json.empty())
    c.warnings.push_back("the database has no meta 'analysis' settings: the documented defaults are used");
}

// The done cases with their numbers; every case is counted by status, and a
// done case without numbers, or without a steady state, is noted in c.excluded.
std::vector<Row> read_done_rows(Db& db, const fs::path& db_path, Campaign& c) {
  std::vector<Row> rows;
  Stmt st(db,
          fmt::format("SELECT {}, F_D, F_D_err, F_L, F_L_err, N, N_err, depth_achieved, steady, summary FROM cases "
                      "ORDER BY id",
                      kKeyColumns),
          db_path);
  int rc;
  while ((rc = sqlite3_step(st.s)) == SQLITE_ROW) {
    Row r;
    read_key(st, r);
    c.status_counts[r.status]++;
    if (r.status != "done") continue;
    ++c.done_cases;
    r.F_D = {st.real(9).value_or(kNaN), st.real(10).value_or(kNaN)};
    r.F_L = {st.real(11).value_or(kNaN), st.real(12).value_or(kNaN)};
    r.N = {st.real(13).value_or(kNaN), st.real(14).value_or(kNaN)};
    r.depth_achieved = st.real(15).value_or(kNaN);
    r.steady = st.null(16) ? -1 : (sqlite3_column_int64(st.s, 16) != 0 ? 1 : 0);
    fill_from_summary(r, st.text(17), c.base);
    CaseNote note{r.id, r.series, r.shape, r.status, "", r.mu, r.velocity, r.depth, r.replica};
    if (!r.F_D.ok() || !r.F_L.ok() || !r.N.ok()) {
      note.reason = "no F_D, F_L or N in the database or its summary.json";
      c.excluded.push_back(note);
      continue;
    }
    if (r.steady == 0) {
      note.reason = "steady state not reached";
      c.excluded.push_back(note);
    }
    rows.push_back(std::move(r));
  }
  if (rc != SQLITE_DONE) throw Error(fmt::format("{}: reading cases: {}", db_path.string(), sqlite3_errmsg(db.h)));
  return rows;
}

// Which series vary in velocity, which in depth: by name first; any other
// series by what it varies more (a depth series at two velocities is still a
// depth series). Fills c's lists of series.
void classify_series(const std::vector<Row>& rows, Campaign& c) {
  std::map<std::string, std::vector<const Row*>> by_series;
  for (const auto& r : rows) by_series[r.series].push_back(&r);
  std::set<std::string> vel_series, dep_series;
  for (const auto& [name, rs] : by_series) {
    std::map<std::tuple<std::string, double, double>, std::set<double>> vs, ds;
    std::set<double> all_v, all_d;
    for (const Row* r : rs) {
      vs[{r->shape, r->mu, r->depth}].insert(r->velocity);
      ds[{r->shape, r->mu, r->velocity}].insert(r->depth);
      all_v.insert(r->velocity);
      all_d.insert(r->depth);
    }
    bool varies_v = false, varies_d = false;
    for (const auto& [k, s] : vs) varies_v = varies_v || s.size() > 1;
    for (const auto& [k, s] : ds) varies_d = varies_d || s.size() > 1;
    bool is_v = name == "velocity", is_d = name == "depth";
    if (!is_v && !is_d) {
      is_v = varies_v && all_v.size() >= all_d.size();
      is_d = varies_d && all_d.size() >= all_v.size();
    }
    if (is_v) vel_series.insert(name);
    if (is_d) dep_series.insert(name);
    if (!is_v && !is_d) c.other_series.push_back(name);
  }
  c.velocity_series.assign(vel_series.begin(), vel_series.end());
  c.depth_series.assign(dep_series.begin(), dep_series.end());
  if (!c.other_series.empty())
    c.warnings.push_back(fmt::format("series {} vary(ies) neither velocity nor depth: not analysed",
                                     fmt::join(c.other_series, ", ")));
}

// The depth with the most velocity points: the orderings and figures use it.
void choose_main_depth(Campaign& c) {
  std::map<double, int> per_depth;
  for (const auto& p : c.velocity) per_depth[p.depth]++;
  int best = -1;
  for (const auto& [d, n] : per_depth)
    if (n > best) {
      best = n;
      c.main_depth = d;
    }
  if (per_depth.size() > 1)
    c.warnings.push_back(fmt::format("the velocity series span {} depths; the orderings and figures use h = {} (the "
                                     "depth with the most points), Table 1 has a row per depth",
                                     per_depth.size(), c.main_depth));
}

}  // namespace

Campaign load_campaign(const fs::path& db_path) {
  Campaign c;
  c.db = db_path;
  c.base = fs::absolute(db_path).parent_path();
  Db db(db_path);
  read_meta(db, db_path, c);
  const std::vector<Row> rows = read_done_rows(db, db_path, c);
  classify_series(rows, c);
  const std::set<std::string> vel_series(c.velocity_series.begin(), c.velocity_series.end()),
      dep_series(c.depth_series.begin(), c.depth_series.end());
  std::map<VKey, std::vector<const Row*>> vg, dg;
  for (const auto& r : rows) {
    if (vel_series.count(r.series)) vg[{r.shape, r.mu, r.depth, r.velocity}].push_back(&r);
    if (dep_series.count(r.series)) dg[{r.shape, r.mu, r.velocity, r.depth}].push_back(&r);
  }
  for (const auto& [k, rs] : vg) c.velocity.push_back(make_point(rs, c.base));
  for (const auto& [k, rs] : dg) c.depth.push_back(make_point(rs, c.base));
  choose_main_depth(c);
  return c;
}

double profile_mu(const Campaign& c) {
  if (std::isfinite(c.settings.profile_mu)) return c.settings.profile_mu;
  std::set<double> mus;
  for (const auto& p : c.velocity) mus.insert(p.mu);
  if (mus.empty()) return kNaN;
  for (double m : mus)
    if (std::fabs(m - 0.1) < 1e-12) return m;
  return *mus.begin();
}

std::vector<double> profile_velocities(const Campaign& c) {
  const double mu = profile_mu(c);
  std::set<double> avail;
  for (const auto& p : c.velocity)
    if (p.mu == mu && p.depth == c.main_depth) avail.insert(p.velocity);
  if (avail.empty()) return {};
  const std::vector<double> targets =
      c.settings.profile_velocities.empty() ? std::vector<double>{1, 4, 8, 12, 18} : c.settings.profile_velocities;
  std::set<double> chosen;
  for (double t : targets) {
    double best = kNaN, bd = 1e300;
    for (double v : avail) {
      const double d = std::fabs(std::log(v / t));
      if (d < bd) {
        bd = d;
        best = v;
      }
    }
    chosen.insert(best);
  }
  return {chosen.begin(), chosen.end()};
}

std::vector<Profile> load_profiles(const Campaign& c, std::vector<std::string>& warnings) {
  const double mu = profile_mu(c);
  const auto vels = profile_velocities(c);
  std::vector<Profile> out;
  for (const auto& p : c.velocity) {
    if (p.mu != mu || p.depth != c.main_depth || !p.steady) continue;
    if (std::find(vels.begin(), vels.end(), p.velocity) == vels.end()) continue;
    std::vector<io::Table> tabs;
    for (const auto& d : p.dirs) {
      const fs::path f = d / "profile_theta.csv";
      try {
        tabs.push_back(io::read_table(f));
      } catch (const std::exception& e) {
        warnings.push_back(fmt::format("Fig. 9: {} (skipped)", e.what()));
      }
    }
    if (tabs.empty()) continue;
    Profile pr;
    pr.shape = p.shape;
    pr.mu = p.mu;
    pr.velocity = p.velocity;
    pr.depth = p.depth;
    try {
      const std::size_t bins = tabs.front().rows();
      std::vector<const io::Table*> good;
      for (const auto& t : tabs)
        if (t.rows() == bins) good.push_back(&t);
        else
          warnings.push_back(fmt::format("Fig. 9: {} has {} bins, not {} like the other replicas (skipped)",
                                         t.path.string(), t.rows(), bins));
      pr.replicas = static_cast<int>(good.size());
      pr.theta_lo = good.front()->column("theta_lo");
      pr.theta_hi = good.front()->column("theta_hi");
      pr.theta = good.front()->column("theta");
      auto avg = [&](const char* col, std::vector<double>& m, std::vector<double>* e) {
        m.assign(bins, 0.0);
        if (e) e->assign(bins, kNaN);
        for (std::size_t b = 0; b < bins; ++b) {
          std::vector<Value> reps;
          for (const auto* t : good) reps.push_back({t->column(col)[b], kNaN});
          const Value v = combine_replicas(reps);
          m[b] = v.mean;
          if (e) (*e)[b] = v.err;
        }
      };
      avg("drag", pr.drag, &pr.drag_err);
      avg("lift", pr.lift, &pr.lift_err);
      avg("contacts", pr.contacts, nullptr);
      avg("drag_fraction", pr.drag_fraction, &pr.drag_fraction_err);
    } catch (const std::exception& e) {
      warnings.push_back(fmt::format("Fig. 9: {} (skipped)", e.what()));
      continue;
    }
    out.push_back(std::move(pr));
  }
  return out;
}

namespace {
bool has_column(Db& db, const char* table, const char* column, const fs::path& p) {
  Stmt st(db, fmt::format("PRAGMA table_info({})", table), p);
  while (sqlite3_step(st.s) == SQLITE_ROW)
    if (st.text(1) == column) return true;
  return false;
}
}  // namespace

CampaignRecords load_records(const fs::path& db_path) {
  CampaignRecords out;
  Db db(db_path);
  {
    Stmt st(db, "SELECT key, value FROM meta", db_path);
    while (sqlite3_step(st.s) == SQLITE_ROW) out.meta[st.text(0)] = st.text(1);
  }
  const std::string spec = has_column(db, "cases", "case_spec", db_path) ? "case_spec" : "NULL";
  const std::string error = has_column(db, "cases", "error", db_path) ? "error" : "NULL";
  // Summaries of older campaigns may be no JSON at all: json_valid guards json_extract.
  auto from_summary = [&](const char* path) {
    return has_column(db, "cases", "summary", db_path)
               ? fmt::format("CASE WHEN json_valid(summary) THEN json_extract(summary, '{}') END", path)
               : std::string("NULL");
  };
  Stmt st(db,
          fmt::format("SELECT {}, {}, {}, {}, {} FROM cases ORDER BY id", kKeyColumns, spec, error,
                      from_summary("$.bed_drift.overburden_vx_over_v"), from_summary("$.bed_drift.carried")),
          db_path);
  int rc;
  while ((rc = sqlite3_step(st.s)) == SQLITE_ROW) {
    CaseRecord r;
    read_key(st, r);
    r.spec = st.text(9);
    r.error = st.text(10);
    r.overburden_vx_over_v = st.real(11);
    if (const auto carried = st.real(12)) r.carried = *carried != 0;  // JSON true and false read as 1 and 0
    out.cases.push_back(std::move(r));
  }
  if (rc != SQLITE_DONE) throw Error(fmt::format("{}: reading cases: {}", db_path.string(), sqlite3_errmsg(db.h)));
  return out;
}

}  // namespace dragdem::report

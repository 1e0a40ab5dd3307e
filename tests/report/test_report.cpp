// Tests of `dragdem analyze` and `dragdem plot` on a synthetic campaign
// database: 7 shapes x 3 frictions x 10 velocities (the paper's drag model
// with known eps, zeta1, zeta2, phi) plus a depth series (known a, b), with
// replicas, an unsteady case, failed and pending cases, and angular profiles.
// The tables must give back the parameters put in, the orderings built into
// the data must be judged as built, and every figure must be a valid PNG of
// the size asked for.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <stdlib.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/fits.hpp"
#include "body/shapes.hpp"
#include "core/error.hpp"
#include "report/campaign_data.hpp"
#include "report/paper_reference.hpp"
#include "report/report.hpp"
#include "../support/temp_dir.hpp"
#include "../support/text.hpp"

namespace dragdem::report {
namespace {
namespace fs = std::filesystem;

// ---------------------------------------------------------------- the synthetic campaign

const std::vector<std::string> kShapes{"S1", "S2", "S3", "S4", "S5", "S6", "S7"};
const std::vector<double> kMus{0.0, 0.1, 0.5};
const std::vector<double> kVels{0.1, 0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 10.0, 14.0, 20.0};
const std::vector<double> kDepths{15, 45, 70, 105, 140, 170};

int si(const std::string& s) { return s[1] - '1'; }
int mj(double mu) { return mu == 0.0 ? 0 : (mu == 0.1 ? 1 : 2); }

double lcs_over_S(const std::string& s) {
  const auto sh = body::default_shape(s);
  return body::cross_section(sh) / body::perimeter(sh);
}

// The model, per shape i and friction j.
double eps_true(const std::string& s, double mu) { return -(0.09 + 0.005 * si(s) + 0.01 * mj(mu)); }
double n0_true(const std::string& s) { return 60.0 + 3 * si(s); }
double phi_true(const std::string& s) { return 0.2 + 0.02 * si(s); }
double zeta1_true(const std::string& s, double mu) { return 1.0 + 0.05 * si(s) + 0.1 * mj(mu); }
double alpha_true(const std::string& s, double mu) { return 30.0 * (1 + mu) * (1 + 0.1 * si(s)); }
double zeta2_true(const std::string& s, double mu) { return 1.8 + 0.01 * si(s) + 0.1 * mj(mu); }
// F_K at v = 14 in regime III, chosen so that S1 ≈ S2 ≈ S6 > S5 > S3 ≈ S7 > S4 holds on F_D.
double t14(const std::string& s) {
  static const std::map<std::string, double> t{{"S1", 2000}, {"S2", 1960}, {"S3", 1400}, {"S4", 1150},
                                               {"S5", 1700}, {"S6", 2010}, {"S7", 1420}};
  return t.at(s);
}
double beta_prime_true(const std::string& s, double mu) {
  return t14(s) * (1 + mu) * std::pow(14.0, -zeta2_true(s, mu));
}
// Yield drag: S2 > S1 > the rest within a few percent.
double fy_true(const std::string& s, double mu) {
  static const std::map<std::string, double> f{{"S1", 300}, {"S2", 360}, {"S3", 250}, {"S4", 255},
                                               {"S5", 248}, {"S6", 252}, {"S7", 251}};
  return f.at(s) * (1 + mu);
}

double drag(const std::string& s, double mu, double v) {
  const double fy = fy_true(s, mu);
  if (v <= 1.2) return mu == 0.0 ? fy * (1 + 0.3 * (v - 0.1)) : fy;  // frictionless: no constant regime
  if (v <= 8.0) return fy + alpha_true(s, mu) * std::exp(eps_true(s, mu) * v) * std::pow(v, zeta1_true(s, mu));
  return fy + t14(s) * (1 + mu) * std::pow(v / 14.0, zeta2_true(s, mu));
}
double contacts(const std::string& s, double mu, double v) {
  return v <= 8.0 ? n0_true(s) * std::exp(eps_true(s, mu) * v) : n0_true(s) * phi_true(s);
}
// Lift: a bump peaking at v = 10; S3 and S7 swapped against the paper's
// mu = 0 order on purpose (that check must fail); S6 negative at low v.
double bump(double v) { return v / 10.0 * std::exp(1.0 - v / 10.0); }
double lift_v(const std::string& s, double v) {
  static const std::map<std::string, double> l{{"S1", 8}, {"S2", 10}, {"S3", 5}, {"S4", 6},
                                               {"S5", 3}, {"S6", 1}, {"S7", 4}};
  return l.at(s) * bump(v) + (s == "S6" ? -1.0 : 0.0);
}
constexpr double kLiftErr = 0.05;

// Depth series (mu = 0.1, v = 1 and 5): F_D = a + b h_achieved, F_L = c + d h.
double depth_a(const std::string&, double v) { return 10.0 + v; }
double depth_b(const std::string& s, double v) {
  static const std::map<std::string, double> b{{"S1", 2.6}, {"S2", 3.0}, {"S3", 2.02}, {"S4", 2.05},
                                               {"S5", 2.01}, {"S6", 2.0}, {"S7", 2.04}};
  return b.at(s) * (1 + 0.1 * v);
}
double depth_lift(const std::string& s, double v, double h) {
  if (s == "S7") return 5.0 + 0.01 * h;
  if (s == "S6") return v == 5.0 ? 1.0 - 0.005 * h : -1.0;
  return 2.0 + 0.1 * si(s) + 0.002 * h;
}

void exec(sqlite3* db, const std::string& sql) {
  char* msg = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &msg) != SQLITE_OK) {
    std::string m = msg ? msg : "?";
    sqlite3_free(msg);
    throw std::runtime_error(m + " in " + sql);
  }
}

const char* kSchema = R"(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);
CREATE TABLE cases(id INTEGER PRIMARY KEY, series TEXT NOT NULL, shape TEXT NOT NULL, mu REAL NOT NULL, velocity REAL NOT NULL, depth REAL NOT NULL, replica INTEGER NOT NULL,
  status TEXT NOT NULL, dir TEXT NOT NULL, attempts INTEGER NOT NULL DEFAULT 0, error TEXT, started REAL, finished REAL, wall_seconds REAL, summary TEXT,
  F_D REAL, F_D_err REAL, F_L REAL, F_L_err REAL, N REAL, N_err REAL, depth_achieved REAL, steady INTEGER,
  UNIQUE(series, shape, mu, velocity, depth, replica));
)";

struct Case {
  std::string series, shape, status = "done";
  double mu, v, depth;
  int replica = 0;
  double fd, fl, n, h_ach;
  int steady = 1;
};

void write_profile(const fs::path& dir, double fd, double fl) {
  fs::create_directories(dir);
  std::ofstream o(dir / "profile_theta.csv");
  o << "theta_lo,theta_hi,theta,drag,lift,contacts,drag_fraction\n";
  const int bins = 36;
  std::vector<double> w(bins);
  double sum = 0;
  for (int b = 0; b < bins; ++b) {
    const double th = -std::numbers::pi + 2 * std::numbers::pi * (b + 0.5) / bins;
    w[b] = std::max(0.0, std::cos(th)) + 0.01;
    sum += w[b];
  }
  for (int b = 0; b < bins; ++b) {
    const double lo = -std::numbers::pi + 2 * std::numbers::pi * b / bins, hi = lo + 2 * std::numbers::pi / bins;
    const double th = 0.5 * (lo + hi);
    o << lo << "," << hi << "," << th << "," << fd * w[b] / sum << "," << fl * std::sin(th) * 0.2 << ","
      << 2 * w[b] << "," << w[b] / sum << "\n";
  }
}

void insert(sqlite3* db, sqlite3_stmt* st, const Case& c, long long id, const fs::path& base) {
  const std::string dir = "cases/" + std::to_string(id);
  if (c.status == "done" && c.series == "velocity") write_profile(base / dir, c.fd, c.fl);
  sqlite3_reset(st);
  sqlite3_bind_int64(st, 1, id);
  sqlite3_bind_text(st, 2, c.series.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 3, c.shape.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_double(st, 4, c.mu);
  sqlite3_bind_double(st, 5, c.v);
  sqlite3_bind_double(st, 6, c.depth);
  sqlite3_bind_int(st, 7, c.replica);
  sqlite3_bind_text(st, 8, c.status.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 9, dir.c_str(), -1, SQLITE_TRANSIENT);
  if (c.status == "done") {
    sqlite3_bind_double(st, 10, c.fd);
    sqlite3_bind_double(st, 11, 0.01 * std::fabs(c.fd));
    sqlite3_bind_double(st, 12, c.fl);
    sqlite3_bind_double(st, 13, kLiftErr);
    sqlite3_bind_double(st, 14, c.n);
    sqlite3_bind_double(st, 15, 0.01 * c.n);
    sqlite3_bind_double(st, 16, c.h_ach);
    sqlite3_bind_int(st, 17, c.steady);
  } else {
    for (int k = 10; k <= 17; ++k) sqlite3_bind_null(st, k);
  }
  if (sqlite3_step(st) != SQLITE_DONE) throw std::runtime_error(sqlite3_errmsg(db));
}

void make_campaign(const fs::path& base) {
  fs::create_directories(base);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((base / "campaign.sqlite").c_str(), &db), SQLITE_OK);
  exec(db, kSchema);
  // nsat missing on purpose: the default [10, 20] applies.
  exec(db, R"(INSERT INTO meta VALUES('name','synthetic'),('created','2024-01-01'),('campaign_toml','# none'),
              ('analysis','{"regime1":[0.1,1.2],"regime2":[1.5,8.0],"regime3":[10.0,20.0]}'))");
  exec(db, "BEGIN");
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db,
                               "INSERT INTO cases(id, series, shape, mu, velocity, depth, replica, status, dir, F_D, "
                               "F_D_err, F_L, F_L_err, N, N_err, depth_achieved, steady) "
                               "VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
                               -1, &st, nullptr),
            SQLITE_OK);
  long long id = 1;
  for (const auto& s : kShapes)
    for (double mu : kMus)
      for (double v : kVels) {
        Case c{"velocity", s, "done", mu, v, 105.0, 0, drag(s, mu, v), lift_v(s, v), contacts(s, mu, v), 105.4};
        if (s == "S3" && mu == 0.1 && v == 5.0) {  // two replicas about the true value
          Case a = c, b = c;
          a.fd *= 1.001;
          b.fd *= 0.999;
          b.replica = 1;
          insert(db, st, a, id++, base);
          insert(db, st, b, id++, base);
          continue;
        }
        if (s == "S4" && mu == 0.1 && v == 5.0) {  // the only replica never settled: excluded
          c.steady = 0;
          c.fd = 1e5;
        }
        insert(db, st, c, id++, base);
        if (s == "S1" && mu == 0.5 && v == 3.0) {  // an unsteady second replica with garbage
          Case u = c;
          u.replica = 1;
          u.steady = 0;
          u.fd = 1e6;
          u.n = 1e4;
          insert(db, st, u, id++, base);
        }
      }
  for (const auto& s : kShapes)
    for (double v : {1.0, 5.0})
      for (double h : kDepths) {
        const double ha = h + 0.3;
        Case c{"depth", s, "done", 0.1, v, h, 0, depth_a(s, v) + depth_b(s, v) * ha, depth_lift(s, v, ha), 30.0, ha};
        insert(db, st, c, id++, base);
      }
  insert(db, st, Case{"velocity", "S1", "failed", 0.0, 30.0, 105.0, 0, 0, 0, 0, 0}, id++, base);
  insert(db, st, Case{"velocity", "S2", "pending", 0.0, 30.0, 105.0, 0, 0, 0, 0, 0}, id++, base);
  sqlite3_finalize(st);
  exec(db, "COMMIT");
  sqlite3_close(db);
}

// ---------------------------------------------------------------- CSV reading (quotes included)

struct Csv {
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  double num(std::size_t r, const std::string& c) const { return std::stod(rows.at(r).at(c)); }
};

Csv read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::vector<std::vector<std::string>> recs(1);
  std::string cell;
  bool q = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (q) {
      if (ch == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (ch == '"') {
        q = false;
      } else {
        cell += ch;
      }
    } else if (ch == '"') {
      q = true;
    } else if (ch == ',') {
      recs.back().push_back(cell);
      cell.clear();
    } else if (ch == '\n') {
      recs.back().push_back(cell);
      cell.clear();
      recs.emplace_back();
    } else {
      cell += ch;
    }
  }
  if (recs.back().empty()) recs.pop_back();
  Csv c;
  c.header = recs.at(0);
  for (std::size_t r = 1; r < recs.size(); ++r) {
    EXPECT_EQ(recs[r].size(), c.header.size()) << p << " row " << r;
    std::map<std::string, std::string> m;
    for (std::size_t k = 0; k < c.header.size() && k < recs[r].size(); ++k) m[c.header[k]] = recs[r][k];
    c.rows.push_back(m);
  }
  return c;
}

using dragdem::testing::slurp;

// ---------------------------------------------------------------- fixture: one analyze, one plot

class ReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = dragdem::testing::make_temp_dir("report");
    make_campaign(dir_);
    ::testing::internal::CaptureStdout();
    analyze_rc_ = analyze(dir_ / "campaign.sqlite", dir_ / "out");
    analyze_stdout_ = ::testing::internal::GetCapturedStdout();
  }
  // DRAGDEM_TEST_KEEP=1 keeps the synthetic campaign and its outputs to look at.
  static void TearDownTestSuite() { dragdem::testing::finish_temp_dir(dir_, dragdem::testing::suite_failed()); }
  static fs::path out() { return dir_ / "out"; }
  static inline fs::path dir_;
  static inline int analyze_rc_ = -1;
  static inline std::string analyze_stdout_;
};

const std::map<std::string, std::string>* find_row(const Csv& c, const std::string& shape, double mu) {
  for (const auto& r : c.rows)
    if (r.at("shape") == shape && std::fabs(std::stod(r.at("mu")) - mu) < 1e-12) return &r;
  return nullptr;
}

#define EXPECT_REL(a, b, tol) EXPECT_NEAR((a), (b), (tol) * std::fabs(b))

TEST_F(ReportTest, AnalyzeWritesEveryTableAndPrintsTheReport) {
  ASSERT_EQ(analyze_rc_, 0);
  for (const char* f : {"report.md", "table1.csv", "table2.csv", "yield_drag.csv", "depth_fits.csv", "orderings.csv",
                        "orderings_summary.csv", "velocity_points.csv", "depth_points.csv", "excluded.csv"})
    EXPECT_TRUE(fs::exists(out() / f)) << f;
  const std::string md = slurp(out() / "report.md");
  EXPECT_NE(md.find("## Table 1"), std::string::npos);
  EXPECT_NE(md.find("## Table 2"), std::string::npos);
  EXPECT_NE(md.find("## Yield drag"), std::string::npos);
  EXPECT_NE(md.find("## Depth"), std::string::npos);
  EXPECT_NE(md.find("## The paper's orderings, checked"), std::string::npos);
  EXPECT_NE(md.find("steady state not reached"), std::string::npos);
  EXPECT_NE(md.find("# dragdem analysis: synthetic"), std::string::npos);
  EXPECT_NE(analyze_stdout_.find("## Table 1"), std::string::npos);
  for (const auto& s : kShapes) EXPECT_NE(md.find("| " + s + " | 0.1 |"), std::string::npos) << s;
}

TEST_F(ReportTest, Table1RecoversEpsZeta1Zeta2AndYieldDrag) {
  const Csv t = read_csv(out() / "table1.csv");
  ASSERT_EQ(t.rows.size(), 21u);
  for (const auto& s : kShapes)
    for (double mu : kMus) {
      SCOPED_TRACE(s + " mu=" + std::to_string(mu));
      const auto* r = find_row(t, s, mu);
      ASSERT_NE(r, nullptr);
      auto d = [&](const char* c) { return std::stod(r->at(c)); };
      EXPECT_REL(d("eps"), eps_true(s, mu), 1e-6);
      EXPECT_REL(d("N0"), n0_true(s), 1e-6);
      EXPECT_NEAR(d("eps_r2"), 1.0, 1e-9);
      EXPECT_REL(d("zeta1"), zeta1_true(s, mu), 1e-6);
      EXPECT_REL(d("alpha"), alpha_true(s, mu), 1e-6);
      EXPECT_NEAR(d("zeta1_r2"), 1.0, 1e-9);
      EXPECT_REL(d("zeta2"), zeta2_true(s, mu), 1e-6);
      EXPECT_REL(d("beta_prime"), beta_prime_true(s, mu), 1e-6);
      EXPECT_REL(d("beta"), beta_prime_true(s, mu) / lcs_over_S(s), 1e-6);
      EXPECT_NEAR(d("zeta2_r2"), 1.0, 1e-9);
      EXPECT_EQ(d("zeta2_n"), 3);  // v = 10, 14, 20
      EXPECT_REL(d("F_Y"), fy_true(s, mu), 1e-9);
      EXPECT_DOUBLE_EQ(d("v_min"), 0.1);
      EXPECT_DOUBLE_EQ(d("depth"), 105.0);
      EXPECT_FALSE(std::isnan(d("paper_zeta1")));
    }
  // The unsteady point is left out of the S4 mu = 0.1 fits, which stay exact.
  const auto* r = find_row(t, "S4", 0.1);
  EXPECT_EQ(std::stod(r->at("excluded")), 1);
  EXPECT_EQ(std::stod(r->at("zeta1_n")), 3);  // 2, 3, 8 (5 excluded)
  EXPECT_EQ(std::stod(find_row(t, "S1", 0.1)->at("zeta1_n")), 4);
}

// The synthetic F_K = alpha exp(eps v) v^zeta1 with eps < 0: without the
// exp(eps v) factor the power law must come out below zeta1, and both extra
// fits are those of regime II's points (v = 2, 3, 5, 8, the yield point out)
// with the errors the report gives F_K.
TEST_F(ReportTest, Table1SaysHowMuchOfZeta1IsTheContactDecay) {
  const Csv t = read_csv(out() / "table1.csv");
  const std::vector<double> v{2.0, 3.0, 5.0, 8.0};
  for (const auto& s : kShapes)
    for (double mu : kMus) {
      if ((s == "S4" || s == "S3") && mu == 0.1) continue;  // an unsteady point, two replicas
      SCOPED_TRACE(s + " mu=" + std::to_string(mu));
      const auto* r = find_row(t, s, mu);
      ASSERT_NE(r, nullptr);
      std::vector<double> fk, err;
      for (double x : v) {
        fk.push_back(drag(s, mu, x) - fy_true(s, mu));
        err.push_back(std::hypot(0.01 * drag(s, mu, x), 0.01 * fy_true(s, mu)));
      }
      const double own = std::stod(r->at("zeta1_without_eps"));
      EXPECT_REL(own, analysis::fit_power_law(v, fk, err).exponent, 1e-9);
      EXPECT_LT(own, std::stod(r->at("zeta1")) - 0.1);
      double paper_eps = 0;
      for (const auto& p : paper::table1())
        if (s == p.shape && mu == p.mu) paper_eps = -p.minus_eps;
      ASSERT_LT(paper_eps, 0.0);
      const auto at = analysis::fit_power_law_exp(v, fk, paper_eps, err);
      EXPECT_REL(std::stod(r->at("zeta1_at_paper_eps")), at.exponent, 1e-9);
      EXPECT_REL(std::stod(r->at("zeta1_at_paper_eps_err")), at.exponent_err, 1e-9);
    }
}

TEST_F(ReportTest, Table2GivesPhiAndOurLcsOverS) {
  const Csv t = read_csv(out() / "table2.csv");
  ASSERT_EQ(t.rows.size(), 21u);
  for (const auto& s : kShapes)
    for (double mu : kMus) {
      const auto* r = find_row(t, s, mu);
      ASSERT_NE(r, nullptr);
      EXPECT_REL(std::stod(r->at("phi")), phi_true(s), 1e-6) << s;
      EXPECT_REL(std::stod(r->at("N_inf")), n0_true(s) * phi_true(s), 1e-9) << s;
      EXPECT_EQ(std::stod(r->at("n_sat")), 3);
      EXPECT_REL(std::stod(r->at("lcs_over_S")), lcs_over_S(s), 1e-9) << s;
    }
  EXPECT_NEAR(std::stod(find_row(t, "S2", 0.0)->at("lcs_over_S")), 10.0 / 60.0, 1e-9);
  EXPECT_NEAR(std::stod(find_row(t, "S2", 0.0)->at("paper_lcs_over_S")), 0.20, 1e-12);
}

TEST_F(ReportTest, YieldDragAndConstantDragRegime) {
  const Csv t = read_csv(out() / "yield_drag.csv");
  ASSERT_EQ(t.rows.size(), 21u);
  for (const auto& s : kShapes) {
    // With friction the drag is constant up to v = 1 and rises at v = 2.
    EXPECT_DOUBLE_EQ(std::stod(find_row(t, s, 0.1)->at("v_const")), 1.0);
    EXPECT_DOUBLE_EQ(std::stod(find_row(t, s, 0.1)->at("v_break")), 2.0);
    // Without friction it rises at once.
    EXPECT_DOUBLE_EQ(std::stod(find_row(t, s, 0.0)->at("v_const")), 0.1);
    EXPECT_DOUBLE_EQ(std::stod(find_row(t, s, 0.0)->at("v_break")), 0.5);
  }
}

TEST_F(ReportTest, DepthFitsRecoverAAndB) {
  const Csv t = read_csv(out() / "depth_fits.csv");
  ASSERT_EQ(t.rows.size(), 14u);
  for (const auto& r : t.rows) {
    const std::string s = r.at("shape");
    const double v = std::stod(r.at("velocity"));
    SCOPED_TRACE(s + " v=" + r.at("velocity"));
    EXPECT_DOUBLE_EQ(std::stod(r.at("mu")), 0.1);
    EXPECT_REL(std::stod(r.at("a")), depth_a(s, v), 1e-6);
    EXPECT_REL(std::stod(r.at("b")), depth_b(s, v), 1e-8);
    EXPECT_NEAR(std::stod(r.at("r2")), 1.0, 1e-9);
    EXPECT_EQ(std::stod(r.at("points")), 6);
    EXPECT_EQ(r.at("weighted"), "1");
  }
  const Csv p = read_csv(out() / "depth_points.csv");
  EXPECT_EQ(p.rows.size(), 7u * 2 * 6);
  EXPECT_NEAR(p.num(0, "h") - p.num(0, "depth"), 0.3, 1e-9);
}

TEST_F(ReportTest, ReplicasAreCombinedAndUnsteadyCasesReported) {
  const Csv p = read_csv(out() / "velocity_points.csv");
  EXPECT_EQ(p.rows.size(), 7u * 3 * 10);
  bool seen_rep = false, seen_unsteady = false, seen_excl = false;
  for (std::size_t i = 0; i < p.rows.size(); ++i) {
    const auto& r = p.rows[i];
    const double mu = p.num(i, "mu"), v = p.num(i, "velocity");
    if (r.at("shape") == "S3" && mu == 0.1 && v == 5.0) {
      seen_rep = true;
      EXPECT_EQ(r.at("replicas"), "2");
      EXPECT_REL(p.num(i, "F_D"), drag("S3", 0.1, 5.0), 1e-10);
      // max(sqrt(e1^2 + e2^2)/2, sd/sqrt(2)): the within-run part wins here.
      const double e1 = 0.01 * drag("S3", 0.1, 5.0) * 1.001, e2 = 0.01 * drag("S3", 0.1, 5.0) * 0.999;
      EXPECT_REL(p.num(i, "F_D_err"), std::hypot(e1, e2) / 2, 1e-9);
    }
    if (r.at("shape") == "S1" && mu == 0.5 && v == 3.0) {
      seen_unsteady = true;
      EXPECT_EQ(r.at("replicas"), "1");
      EXPECT_EQ(r.at("unsteady"), "1");
      EXPECT_EQ(r.at("steady"), "1");
      EXPECT_REL(p.num(i, "F_D"), drag("S1", 0.5, 3.0), 1e-10);
    }
    if (r.at("shape") == "S4" && mu == 0.1 && v == 5.0) {
      seen_excl = true;
      EXPECT_EQ(r.at("steady"), "0");
    }
  }
  EXPECT_TRUE(seen_rep && seen_unsteady && seen_excl);
  const Csv e = read_csv(out() / "excluded.csv");
  ASSERT_EQ(e.rows.size(), 2u);
  for (const auto& r : e.rows) EXPECT_EQ(r.at("reason"), "steady state not reached");
}

TEST_F(ReportTest, OrderingsAreJudgedAsBuiltIntoTheData) {
  const Csv t = read_csv(out() / "orderings_summary.csv");
  std::map<std::string, std::map<std::string, int>> v;
  for (const auto& r : t.rows) v[r.at("id")][r.at("verdict")]++;
  auto all = [&](const std::string& id, const std::string& verdict, int n) {
    int total = 0;
    for (const auto& [k, c] : v[id]) total += c;
    EXPECT_EQ(total, n) << id;
    EXPECT_EQ(v[id][verdict], n) << id << " expected every one to be " << verdict;
  };
  all("drag_high", "holds", 3 * 2);          // v = 14, 20 for each mu
  all("drag_low", "holds", 3 * 2);           // v = 0.5, 1 (v = 0.1, the yield velocity, is yield_drag's)
  all("yield_drag", "holds", 3);
  all("lift_mid_order", "fails", 1);         // S3 and S7 swapped on purpose
  all("lift_mid_group", "holds", 2);         // mu = 0.1, 0.5
  all("lift_s2_max", "holds", 3);
  all("lift_s7_s6", "holds", 3);
  all("lift_s6_negative", "holds", 3);
  all("lift_s2_peak", "holds", 3);           // peak at v = 10, drop at 14
  all("lift_flat_mu0", "fails", 1);          // the synthetic lift rises over 0.1..2
  // The others 0.5 to 2.5 % apart with 1 % errors: inside "within five percent" at
  // the deeper depths, where the 2-error interval fits the tolerance; not
  // resolved at the shallower ones (the intercept a is a larger share there).
  EXPECT_EQ(v["depth_drag_order"]["holds"] + v["depth_drag_order"]["consistent"], 2 * 6);
  EXPECT_GT(v["depth_drag_order"]["holds"], 0);
  EXPECT_EQ(v["depth_drag_order"]["fails"], 0);
  all("depth_linear", "holds", 2);
  all("depth_lift_extremes", "holds", 2);
  // v = 5: decreases (holds); v = 1: flat at -1 with errors of 0.05, whose
  // change cannot be shown inside 5 % of 1 (consistent, not resolved).
  EXPECT_EQ(v["depth_lift_s6"]["holds"], 1);
  EXPECT_EQ(v["depth_lift_s6"]["consistent"], 1);
  all("depth_spread", "fails", 2);           // S2 is 40-50 % above S6 here
  // constant_drag: holds with friction, holds ("no constant regime") without.
  all("constant_drag", "holds", 3);
  // The failing relation of lift_mid_order is S7 > S3, contradicted.
  const Csv rel = read_csv(out() / "orderings.csv");
  bool found = false;
  for (const auto& r : rel.rows)
    if (r.at("id") == "lift_mid_order" && r.at("relation") == "S7 > S3") {
      found = true;
      EXPECT_EQ(r.at("status"), "no");
      EXPECT_LT(std::stod(r.at("z")), -2);
    }
  EXPECT_TRUE(found);
}

TEST_F(ReportTest, PlotWritesEveryFigureAsAValidPngOfTheRequestedSize) {
  const fs::path figs = dir_ / "figs";
  int rc = -1;
  try {
    rc = plot(dir_ / "campaign.sqlite", figs);
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.find("needs Python 3 with matplotlib") != std::string::npos) GTEST_SKIP() << what;
    FAIL() << what;
  }
  ASSERT_EQ(rc, 0);
  ASSERT_EQ(figure_specs().size(), 6u);
  for (const auto& f : figure_specs()) {
    SCOPED_TRACE(f.name);
    const fs::path png = figs / (f.name + ".png");
    const std::string bytes = slurp(png);
    ASSERT_GE(bytes.size(), 24u);
    EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    EXPECT_EQ(bytes.substr(12, 4), "IHDR");
    auto be = [&](std::size_t o) {
      return (static_cast<unsigned char>(bytes[o]) << 24) | (static_cast<unsigned char>(bytes[o + 1]) << 16) |
             (static_cast<unsigned char>(bytes[o + 2]) << 8) | static_cast<unsigned char>(bytes[o + 3]);
    };
    EXPECT_EQ(static_cast<int>(be(16)), static_cast<int>(f.width_in * f.dpi + 0.5));
    EXPECT_EQ(static_cast<int>(be(20)), static_cast<int>(f.height_in * f.dpi + 0.5));
    const auto sz = png_size(png);
    ASSERT_TRUE(sz.has_value());
    EXPECT_EQ(sz->width, f.width_px());
    EXPECT_GT(bytes.size(), 10000u);  // not an empty canvas
    EXPECT_EQ(slurp(figs / (f.name + ".pdf")).substr(0, 5), "%PDF-");
  }
  EXPECT_TRUE(fs::exists(figs / "plot-data" / "profiles.csv"));
  const Csv prof = read_csv(figs / "plot-data" / "profiles.csv");
  // mu = 0.1, v nearest (in log) to 1, 4, 8, 12, 18: 1, 5, 8, 14, 20; S4 at v = 5 has no steady state
  EXPECT_EQ(prof.rows.size(), (7u * 5 - 1) * 36);
}

// ---------------------------------------------------------------- pieces

TEST(ReportPieces, CombineReplicasRule) {
  // One replica: its own error.
  auto one = combine_replicas({{10.0, 0.5}});
  EXPECT_DOUBLE_EQ(one.mean, 10.0);
  EXPECT_DOUBLE_EQ(one.err, 0.5);
  // Scatter larger than the claimed errors: the scatter wins.
  auto sc = combine_replicas({{10.0, 0.01}, {12.0, 0.01}});
  EXPECT_DOUBLE_EQ(sc.mean, 11.0);
  EXPECT_NEAR(sc.err, std::sqrt(2.0) / std::sqrt(2.0), 1e-12);
  // Errors larger than the scatter: sqrt(sum e^2)/n.
  auto w = combine_replicas({{10.0, 1.0}, {10.1, 1.0}});
  EXPECT_NEAR(w.err, std::sqrt(2.0) / 2, 1e-12);
  // Unknown errors: the scatter alone, or NaN for one replica.
  EXPECT_NEAR(combine_replicas({{1.0, kNaN}, {3.0, kNaN}}).err, 1.0, 1e-12);
  EXPECT_TRUE(std::isnan(combine_replicas({{1.0, kNaN}}).err));
}

TEST(ReportPieces, SettingsDefaultsAndWarnings) {
  std::vector<std::string> w;
  auto s = parse_settings("", w);
  EXPECT_EQ(s.regime2[0], 1.5);
  EXPECT_EQ(s.nsat[1], 20.0);
  EXPECT_TRUE(w.empty());
  s = parse_settings(R"({"regime1":[0.2,1.0],"regime2":[2,9],"nsat":[12,18],"bogus":1,"regime3":[5,1]})", w);
  EXPECT_EQ(s.regime1[0], 0.2);
  EXPECT_EQ(s.eps[0], 0.2);   // follows regime1 lo ...
  EXPECT_EQ(s.eps[1], 9.0);   // ... and regime2 hi
  EXPECT_EQ(s.nsat[0], 12.0);
  EXPECT_EQ(s.regime3[0], 10.0);  // bad value: default kept
  EXPECT_EQ(w.size(), 2u);        // bogus key, bad regime3
  w.clear();
  parse_settings("not json", w);
  EXPECT_EQ(w.size(), 1u);
}

TEST(ReportPieces, NotACampaignDatabaseIsAnError) {
  const fs::path d = dragdem::testing::make_temp_dir("report");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((d / "x.sqlite").c_str(), &db), SQLITE_OK);
  exec(db, "CREATE TABLE other(a INTEGER)");
  sqlite3_close(db);
  EXPECT_THROW(analyze(d / "x.sqlite", d / "out"), Error);
  // A campaign with no done case.
  ASSERT_EQ(sqlite3_open((d / "empty.sqlite").c_str(), &db), SQLITE_OK);
  exec(db, kSchema);
  exec(db, "INSERT INTO cases(series, shape, mu, velocity, depth, replica, status, dir) "
           "VALUES('velocity','S1',0,1,105,0,'pending','c/1')");
  sqlite3_close(db);
  try {
    analyze(d / "empty.sqlite", d / "out");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no done cases"), std::string::npos) << e.what();
  }
  EXPECT_THROW(analyze(d / "missing.sqlite", d / "out"), Error);
  dragdem::testing::finish_temp_dir(d, HasFailure());
}

TEST(ReportPieces, PlotThatDrawsNothingIsAnError) {
  // One done case too short for any statistics (no means): every figure is
  // skipped, and plot exited 0 as if it had drawn them.
  const fs::path d = dragdem::testing::make_temp_dir("report");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((d / "one.sqlite").c_str(), &db), SQLITE_OK);
  exec(db, kSchema);
  exec(db, "INSERT INTO meta VALUES('name','one'),('created','2024-01-01'),('campaign_toml','# none')");
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db,
                               "INSERT INTO cases(id, series, shape, mu, velocity, depth, replica, status, dir, F_D, "
                               "F_D_err, F_L, F_L_err, N, N_err, depth_achieved, steady) "
                               "VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
                               -1, &st, nullptr),
            SQLITE_OK);
  Case c{"velocity", "S1", "done", 0.1, 1.0, 105.0, 0, kNaN, kNaN, kNaN, 105.0};
  c.steady = 0;
  insert(db, st, c, 1, d);
  sqlite3_finalize(st);
  sqlite3_close(db);
  try {
    ::testing::internal::CaptureStdout();
    plot(d / "one.sqlite", d / "figs");
    ADD_FAILURE() << "expected an error; plot printed:\n" << ::testing::internal::GetCapturedStdout();
  } catch (const Error& e) {
    const std::string out = ::testing::internal::GetCapturedStdout(), what = e.what();
    if (what.find("needs Python 3 with matplotlib") != std::string::npos) GTEST_SKIP() << what;
    EXPECT_NE(what.find("no data any figure can be drawn from"), std::string::npos) << what;
    EXPECT_NE(what.find("one.sqlite"), std::string::npos) << what;
    EXPECT_NE(out.find("skipped"), std::string::npos) << out;
  }
  dragdem::testing::finish_temp_dir(d, HasFailure());
}

TEST(ReportPieces, CommandLineRunsAnalyze) {
  const fs::path d = dragdem::testing::make_temp_dir("report");
  make_campaign(d);
  const std::string cmd = std::string("'") + DRAGDEM_CLI + "' analyze '" + (d / "campaign.sqlite").string() + "' -o '" +
                          (d / "cli").string() + "' > '" + (d / "stdout.txt").string() + "' 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << slurp(d / "stdout.txt");
  EXPECT_TRUE(fs::exists(d / "cli" / "table1.csv"));
  dragdem::testing::finish_temp_dir(d, HasFailure());
}

TEST(ReportPieces, ChecksWithTooFewVelocitiesAreNotJudged) {
  // Only the lowest velocity left: no constant span and no rise can be seen,
  // and S2's lift peak near v = 12 is out of reach, so these checks have no
  // data rather than a verdict.
  const fs::path d = dragdem::testing::make_temp_dir("report-partial");
  make_campaign(d);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((d / "campaign.sqlite").c_str(), &db), SQLITE_OK);
  exec(db, "DELETE FROM cases WHERE series = 'velocity' AND velocity > 0.1");
  sqlite3_close(db);
  ::testing::internal::CaptureStdout();
  const int rc = analyze(d / "campaign.sqlite", d / "out");
  ::testing::internal::GetCapturedStdout();
  ASSERT_EQ(rc, 0);
  const Csv t = read_csv(d / "out" / "orderings_summary.csv");
  int constant = 0, peak = 0;
  for (const auto& r : t.rows) {
    if (r.at("id") == "constant_drag") {
      ++constant;
      EXPECT_EQ(r.at("verdict"), "no data") << "constant_drag at " << r.at("condition");
    }
    if (r.at("id") == "lift_s2_peak") {
      ++peak;
      EXPECT_EQ(r.at("verdict"), "no data") << "lift_s2_peak at " << r.at("condition");
    }
  }
  EXPECT_EQ(constant, 3);
  EXPECT_EQ(peak, 3);
  dragdem::testing::finish_temp_dir(d, HasFailure());
}

}  // namespace
}  // namespace dragdem::report

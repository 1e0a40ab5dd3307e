// Tests of `dragdem reproduce` (REPRODUCTION.md) on a small synthetic
// campaign database: 7 shapes at mu = 0.1 over 10 velocities with known
// eps, zeta1, zeta2 (different from the paper's, so that ours and the
// paper's can be told apart), an unsteady case, a failed and a pending case,
// and each case's configuration in case_spec. Also: the transcription of
// the paper's Tables 1 and 2 against the tex itself (when it is present),
// and bad input through the library and the command line.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "fmt/format.h"
#include "report/claims/claim.hpp"
#include "report/paper_reference.hpp"
#include "report/report.hpp"
#include "../support/temp_dir.hpp"
#include "../support/text.hpp"

#ifndef DRAGDEM_PAPER_TEX
#define DRAGDEM_PAPER_TEX ""
#endif

namespace dragdem::report {
namespace {
namespace fs = std::filesystem;

const std::vector<std::string> kShapes{"S1", "S2", "S3", "S4", "S5", "S6", "S7"};
const std::vector<double> kVels{0.1, 0.5, 1.0, 2.0, 4.0, 6.0, 8.0, 10.0, 14.0, 20.0};
constexpr double kMinusEps = 0.1, kZeta1 = 1.1, kZeta2 = 2.0;  // the paper's S1, mu = 0.1: 0.120, 1.319, 2.168

int si(const std::string& s) { return s[1] - '1'; }
double contacts(const std::string& s, double v) {
  const double n0 = 40.0 + 2 * si(s);
  return v <= 8.0 ? n0 * std::exp(-kMinusEps * v) : n0 * 0.3;
}
double drag(const std::string& s, double v) {
  const double fy = 100.0 + 5 * si(s);
  if (v <= 1.2) return fy;
  if (v <= 8.0) return fy + 20.0 * std::exp(-kMinusEps * v) * std::pow(v, kZeta1);
  return fy + 3.0 * std::pow(v, kZeta2);
}
double lift(const std::string& s, double v) { return (1.0 + si(s)) * v / 10.0 * std::exp(1.0 - v / 10.0); }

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
CREATE TABLE cases(id INTEGER PRIMARY KEY, series TEXT NOT NULL, shape TEXT NOT NULL, mu REAL NOT NULL,
  velocity REAL NOT NULL, depth REAL NOT NULL, replica INTEGER NOT NULL, status TEXT NOT NULL, dir TEXT NOT NULL,
  attempts INTEGER NOT NULL DEFAULT 0, error TEXT, started REAL, finished REAL, wall_seconds REAL, summary TEXT,
  F_D REAL, F_D_err REAL, F_L REAL, F_L_err REAL, N REAL, N_err REAL, depth_achieved REAL, steady INTEGER,
  torque REAL, torque_err REAL, case_spec TEXT, bed_key TEXT, cost REAL,
  UNIQUE(series, shape, mu, velocity, depth, replica));
)";

std::string spec(const std::string& shape, double v) {
  std::ostringstream o;
  o << "bed.grains = 500\nbed.width = 30\nintruder.depth = 10.0\nintruder.shape = \"" << shape
    << "\"\nintruder.travel = " << (v < 2 ? 20 : 40) << "\nintruder.velocity = " << v
    << "\nmaterial.mu = 0.1\nrun.seed = 1\n";
  return o.str();
}

struct Case {
  std::string shape, status;
  double v;
  int steady;
  std::string error;
};

void insert(sqlite3* db, sqlite3_stmt* st, long long id, const Case& c) {
  sqlite3_reset(st);
  sqlite3_bind_int64(st, 1, id);
  sqlite3_bind_text(st, 2, c.shape.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_double(st, 3, c.v);
  sqlite3_bind_text(st, 4, c.status.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 5, ("cases/velocity/" + std::to_string(id)).c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 6, spec(c.shape, c.v).c_str(), -1, SQLITE_TRANSIENT);
  if (c.error.empty())
    sqlite3_bind_null(st, 7);
  else
    sqlite3_bind_text(st, 7, c.error.c_str(), -1, SQLITE_TRANSIENT);
  const bool done = c.status == "done";
  const double vals[6] = {drag(c.shape, c.v), 0.01 * drag(c.shape, c.v), lift(c.shape, c.v), 0.05,
                          contacts(c.shape, c.v), 0.01 * contacts(c.shape, c.v)};
  for (int k = 0; k < 6; ++k)
    if (done)
      sqlite3_bind_double(st, 8 + k, vals[k]);
    else
      sqlite3_bind_null(st, 8 + k);
  if (done)
    sqlite3_bind_int(st, 14, c.steady);
  else
    sqlite3_bind_null(st, 14);
  if (sqlite3_step(st) != SQLITE_DONE) throw std::runtime_error(sqlite3_errmsg(db));
}

// The campaign: every case done and steady except S4 at v = 2 (no steady
// state), one failed and one pending case at v = 30.
void make_campaign(const fs::path& db_path) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(db_path.c_str(), &db), SQLITE_OK);
  exec(db, kSchema);
  exec(db, R"(INSERT INTO meta VALUES('name','synthetic-repro'),('created','2024-02-03T04:05:06Z'),
              ('campaign_toml','[campaign]
name = "synthetic-repro"'),('campaign_file','/nowhere/synthetic.toml'),('replicas','1'),
              ('analysis','{"regime1":[0.1,1.2],"regime2":[1.5,8.0],"regime3":[10.0,20.0],"nsat":[10.0,20.0]}'))");
  exec(db, "BEGIN");
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db,
                               "INSERT INTO cases(id, series, shape, mu, velocity, depth, replica, status, dir, "
                               "case_spec, error, F_D, F_D_err, F_L, F_L_err, N, N_err, steady) "
                               "VALUES(?1, 'velocity', ?2, 0.1, ?3, 10, 0, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, "
                               "?13, ?14)",
                               -1, &st, nullptr),
            SQLITE_OK);
  long long id = 1;
  for (const auto& s : kShapes)
    for (double v : kVels) insert(db, st, id++, {s, "done", v, (s == "S4" && v == 2.0) ? 0 : 1, ""});
  insert(db, st, id++, {"S1", "failed", 30.0, 0, "pouring...\ndragdem: simulation stopped: overlap 0.3 of a radius\n"});
  insert(db, st, id++, {"S2", "pending", 30.0, 0, ""});
  sqlite3_finalize(st);
  exec(db, "COMMIT");
  sqlite3_close(db);
}

using dragdem::testing::slurp;

fs::path temp_dir() { return dragdem::testing::make_temp_dir("repro"); }

// The Markdown table row that starts with `prefix` in the section headed `heading`.
std::string row_after(const std::string& md, const std::string& heading, const std::string& prefix) {
  const auto h = md.find(heading);
  if (h == std::string::npos) return "";
  const auto r = md.find("\n" + prefix, h);
  if (r == std::string::npos) return "";
  return md.substr(r + 1, md.find('\n', r + 1) - r - 1);
}

std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out;
  std::stringstream ss(row);
  std::string c;
  std::getline(ss, c, '|');
  while (std::getline(ss, c, '|')) {
    const auto a = c.find_first_not_of(' '), b = c.find_last_not_of(' ');
    out.push_back(a == std::string::npos ? "" : c.substr(a, b - a + 1));
  }
  return out;
}

class ReproduceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = temp_dir();
    make_campaign(dir_ / "campaign.sqlite");
    // One figure present, the others missing.
    fs::create_directories(dir_ / "out" / "figures");
    std::ofstream(dir_ / "out" / "figures" / "fig3_drag.png") << "png";
    ::testing::internal::CaptureStdout();
    rc_ = reproduce(dir_ / "campaign.sqlite", dir_ / "out");
    ::testing::internal::GetCapturedStdout();
    md_ = slurp(dir_ / "out" / "REPRODUCTION.md");
  }
  static void TearDownTestSuite() { dragdem::testing::finish_temp_dir(dir_, dragdem::testing::suite_failed()); }
  static inline fs::path dir_;
  static inline int rc_ = -1;
  static inline std::string md_;
};

TEST_F(ReproduceTest, WritesTheReportAndAnalyzesTables) {
  ASSERT_EQ(rc_, 0);
  ASSERT_FALSE(md_.empty());
  for (const char* f : {"report.md", "table1.csv", "table2.csv", "orderings_summary.csv", "excluded.csv"})
    EXPECT_TRUE(fs::exists(dir_ / "out" / "tables" / f)) << f;
  for (const char* h : {"## The campaign beside the paper's", "## Table 1", "## Table 2", "## Yield drag",
                        "## The paper's claims on our data", "## Figures", "## Cases left out",
                        "## What differs and why", "## Misprints"})
    EXPECT_NE(md_.find(h), std::string::npos) << h;
}

TEST_F(ReproduceTest, HeaderNamesCampaignScaleCommitAndCommand) {
  EXPECT_NE(md_.find("synthetic-repro"), std::string::npos);
  EXPECT_NE(md_.find("created 2024-02-03T04:05:06Z"), std::string::npos);
  // The scale, from each case's case_spec: two travels by velocity.
  EXPECT_NE(md_.find("velocity: W = 30 d, 500 grains, h = 10 d, travel 20 d (v = 0.1, 0.5, 1); 40 d"), std::string::npos);
  EXPECT_NE(md_.find("| generated | "), std::string::npos);
  const std::string gen = row_after(md_, "# Reproduction", "| generated |");
  EXPECT_NE(gen.find(" by dragdem "), std::string::npos) << gen;
  EXPECT_EQ(gen.find("by dragdem  "), std::string::npos) << gen;  // a describe, or 'unknown'
  EXPECT_NE(md_.find("dragdem reproduce "), std::string::npos);
  EXPECT_NE(md_.find("dragdem plot "), std::string::npos);
  EXPECT_NE(md_.find("`dragdem sweep /nowhere/synthetic.toml`"), std::string::npos);
  EXPECT_NE(md_.find("72 cases: 70 done, 1 failed, 1 pending"), std::string::npos);
}

TEST_F(ReproduceTest, Table1HasThePapersValuesAndOurs) {
  // The paper's S1, mu = 0.1 row (tex line 147): -eps 0.120, zeta1 1.319, zeta2 2.168.
  const auto eps = cells(row_after(md_, "### -eps", "| S1 | 0.1 |"));
  ASSERT_GE(eps.size(), 5u);
  EXPECT_EQ(eps[2], "0.12 (l. 147)");
  EXPECT_NEAR(std::stod(eps[3]), kMinusEps, 1e-6) << eps[3];  // ours: the model's
  EXPECT_LT(std::stod(eps[4]), -2.0) << "z = (0.1 - 0.12) / err";
  const auto z1 = cells(row_after(md_, "### zeta1", "| S1 | 0.1 |"));
  ASSERT_GE(z1.size(), 7u);
  EXPECT_EQ(z1[2], "1.319 (l. 147)");
  EXPECT_NEAR(std::stod(z1[3]), kZeta1, 1e-6) << z1[3];
  EXPECT_EQ(z1[5], "0.993");  // the paper's R^2
  const auto z2 = cells(row_after(md_, "### zeta2", "| S5 | 0.1 |"));
  ASSERT_GE(z2.size(), 4u);
  EXPECT_EQ(z2[2], "1.746 (l. 163)");
  EXPECT_NEAR(std::stod(z2[3]), kZeta2, 1e-6) << z2[3];
  // zeta1 = F_K's own power - eps c: with eps = -0.1 the drag's own power lies below zeta1.
  const std::string own = "F_K's own power (no exp(eps v) factor): ";
  const auto at = md_.find(own, md_.find("### zeta1"));
  ASSERT_NE(at, std::string::npos);
  EXPECT_LT(std::stod(md_.substr(at + own.size())), kZeta1 - 0.2);
  EXPECT_NE(md_.find("fits)", at), std::string::npos);
  EXPECT_NE(md_.find("7 fits). zeta1 with eps fixed at the paper's value", at), std::string::npos);
  EXPECT_NE(md_.find(" of 7 within 2 errors of the paper's value", at), std::string::npos);
  // A friction this campaign lacks.
  const auto none = cells(row_after(md_, "### zeta1", "| S5 | 0.5 |"));
  ASSERT_GE(none.size(), 4u);
  EXPECT_EQ(none[2], "1.191 (l. 164)");
  EXPECT_EQ(none[3], "not in this campaign");
  // The misprinted Mean row, shown as printed and flagged.
  const auto mean = cells(row_after(md_, "### zeta2", "| Mean | 0.1 |"));
  ASSERT_GE(mean.size(), 4u);
  EXPECT_NE(mean[2].find("1.807 printed (l. 175; = S7's row)"), std::string::npos) << mean[2];
  EXPECT_NEAR(std::stod(mean[3]), kZeta2, 1e-6);
}

TEST_F(ReproduceTest, Table2HasThePapersPhiAndOurs) {
  const auto s7 = cells(row_after(md_, "## Table 2", "| S7 |"));
  ASSERT_GE(s7.size(), 7u);
  EXPECT_EQ(s7[1], "0.34 (l. 132)");
  EXPECT_NEAR(std::stod(s7[2]), 0.3, 1e-6) << s7[2];  // N_inf / N0 of the model
  EXPECT_EQ(s7[5], "n/a");  // contact pairs: the synthetic cases have no profile_theta.csv
  EXPECT_EQ(s7[6], "0.33");
  const auto s2 = cells(row_after(md_, "## Table 2", "| S2 |"));
  ASSERT_GE(s2.size(), 8u);
  EXPECT_EQ(s2[6], "0.2");
  EXPECT_EQ(s2[7], "0.167");
}

TEST_F(ReproduceTest, LinksEveryFigureRelativeAndSaysWhichAreMissing) {
  for (const auto& f : figure_specs()) {
    EXPECT_NE(md_.find("](figures/" + f.name + ".png)"), std::string::npos) << f.name;
    const bool missing = md_.find("(figures/" + f.name + ".png is missing") != std::string::npos;
    EXPECT_EQ(missing, f.name != "fig3_drag") << f.name;
  }
  EXPECT_NE(md_.find("### Fig. 3: "), std::string::npos);
  EXPECT_NE(md_.find("### Fig. 9: "), std::string::npos);
  EXPECT_NE(md_.find("### Fig. 6: "), std::string::npos);  // not drawn, but named
}

TEST_F(ReproduceTest, ListsTheExcludedAndTheFailedCase) {
  const std::string s4 = row_after(md_, "Without a steady state", "| 34 |");  // S4 is the 4th shape: 30 + 4
  EXPECT_EQ(s4, "| 34 | velocity | S4 | 0.1 | 2 | 10 | 0 |");
  EXPECT_NE(md_.find("Without a steady state (excluded from every fit and ordering; shown hollow in the figures): 1."),
            std::string::npos);
  const std::string failed = row_after(md_, "Failed: 1.", "| 71 |");
  EXPECT_NE(failed.find("dragdem: simulation stopped: overlap 0.3 of a radius"), std::string::npos) << failed;
  EXPECT_NE(md_.find("Not run yet: 1 pending, 0 running"), std::string::npos);
}

TEST_F(ReproduceTest, ClaimsHaveThePapersWordsAndAVerdict) {
  for (const auto& c : claims()) {
    const std::string row = row_after(md_, "## The paper's claims on our data", std::string("| `") + c.id + "` |");
    ASSERT_FALSE(row.empty()) << c.id;
    const auto v = cells(row);
    ASSERT_GE(v.size(), 3u);
    // Every verdict but "not testable" may say what the campaign lacks: "(none at mu = 0.5)".
    const auto is = [&](const std::string& words) {
      return v[2] == "**" + words + "**" || v[2].rfind("**" + words + " (", 0) == 0;
    };
    EXPECT_TRUE(is("reproduced") || is("reproduced where tested") ||
                is("not reproduced at this scale (W = 30, h = 10)") || is("consistent, not resolved") ||
                v[2] == "**not testable on this campaign**" ||
                (v[2] == "**not testable yet**" && c.evaluate == nullptr))
        << c.id << ": " << v[2];
  }
  // No depth series here: the depth claims cannot be tested.
  EXPECT_NE(md_.find("| `depth_linear` | l. 225 | **not testable on this campaign** |"), std::string::npos);
  // The model's zeta1 = 1.1 lies within 0.44 of 1 (the paper's own spread): "zeta1 ≈ 1" is reproduced; its eps =
  // -0.1 too; but this campaign has mu = 0.1 alone, and the sentences speak of mu > 0 and of every mu.
  EXPECT_NE(md_.find("| `table1_zeta1` | l. 194 | **reproduced where tested (none at mu = 0.5)** |"), std::string::npos);
  EXPECT_NE(md_.find("| `table1_eps` | l. 139 | **reproduced where tested (none at mu = 0, 0.5)** |"),
            std::string::npos);
  // A verdict that fails names its scale, and what the campaign lacks.
  EXPECT_NE(md_.find("**not reproduced at this scale (W = 30, h = 10) (none at mu = 0, 0.5)**"), std::string::npos);
  // The paper's wording is quoted.
  EXPECT_NE(md_.find("The S7 has higher F_L than the S6 for all the friction coefficients"), std::string::npos);
}

TEST_F(ReproduceTest, StatesTheReductionsAndTheMisprints) {
  EXPECT_NE(md_.find("- Bed drift: not recorded"), std::string::npos);
  EXPECT_NE(md_.find("- Box: W = 30 d against the paper's 300 d (x 0.1), 500 grains against 63000"), std::string::npos);
  EXPECT_NE(md_.find("- Depth: h = 10 d against 105 d (x 0.0952)"), std::string::npos);
  EXPECT_NE(md_.find("- Travel: 20 d (v = 0.1, 0.5, 1); 40 d (v = 2, 4, 6, 8, 10, 14, 20, 30) against 1200 d"),
            std::string::npos);
  EXPECT_NE(md_.find("F_{D,S5} where F_{L,S5}"), std::string::npos);
  EXPECT_NE(md_.find("labelled \"Regime II\" again"), std::string::npos);
  EXPECT_NE(md_.find("Mean\" rows repeat S7's"), std::string::npos);
  EXPECT_NE(md_.find("the regime bounds overlap"), std::string::npos);
}

TEST_F(ReproduceTest, EveryCheckOfAnalyzeIsAPaperClaim) {
  std::set<std::string> ids;
  for (const auto& c : claims()) ids.insert(c.id);
  std::ifstream in(dir_ / "out" / "tables" / "orderings_summary.csv");
  std::string line;
  std::getline(in, line);
  int n = 0;
  while (std::getline(in, line)) {
    EXPECT_TRUE(ids.count(line.substr(0, line.find(',')))) << line;
    ++n;
  }
  EXPECT_GT(n, 5);
}

// ---------------------------------------------------------------- the transcription

TEST(PaperReference, FiguresMapOntoPlotsFigures) {
  std::map<std::string, int> used;
  for (const auto& f : paper::figures())
    for (const auto& n : f.ours) used[n]++;
  for (const auto& f : figure_specs()) EXPECT_EQ(used[f.name], 1) << f.name;
  EXPECT_EQ(used.size(), figure_specs().size());
  EXPECT_EQ(paper::figures().size(), 9u);
}

// Splits a tex table row "a & b & c\\" into its cells.
std::vector<std::string> tex_cells(std::string line) {
  line = line.substr(0, line.find("\\\\"));
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string c;
  while (std::getline(ss, c, '&')) {
    const auto a = c.find_first_not_of(" \t"), b = c.find_last_not_of(" \t");
    out.push_back(a == std::string::npos ? "" : c.substr(a, b - a + 1));
  }
  return out;
}

std::vector<std::string> tex_lines() {
  const fs::path tex = DRAGDEM_PAPER_TEX;
  std::vector<std::string> lines{""};  // 1-based
  std::ifstream in(tex);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

TEST(PaperReference, Table1MatchesTheTexCellByCell) {
  const auto lines = tex_lines();
  if (lines.size() < 200) GTEST_SKIP() << "the paper's tex is not at " << DRAGDEM_PAPER_TEX;
  ASSERT_EQ(paper::table1().size(), 21u);
  for (const auto& r : paper::table1()) {
    SCOPED_TRACE(std::string(r.shape) + " line " + std::to_string(r.line));
    const auto c = tex_cells(lines.at(r.line));
    ASSERT_EQ(c.size(), 7u);
    if (c[0].find("multirow") != std::string::npos) {
      EXPECT_NE(c[0].find(std::string("{") + r.shape + "}"), std::string::npos);
    }
    EXPECT_DOUBLE_EQ(std::stod(c[1]), r.mu);
    EXPECT_DOUBLE_EQ(std::stod(c[2]), r.minus_eps);
    EXPECT_DOUBLE_EQ(std::stod(c[3]), r.zeta1);
    EXPECT_DOUBLE_EQ(std::stod(c[4]), r.r2_zeta1);
    EXPECT_DOUBLE_EQ(std::stod(c[5]), r.zeta2);
    EXPECT_DOUBLE_EQ(std::stod(c[6]), r.r2_zeta2);
  }
  for (const auto& r : paper::table1_mean_rows()) {
    const auto c = tex_cells(lines.at(r.line));
    ASSERT_EQ(c.size(), 7u);
    EXPECT_EQ(c[2], "-");
    EXPECT_DOUBLE_EQ(std::stod(c[3]), r.zeta1);
    EXPECT_DOUBLE_EQ(std::stod(c[5]), r.zeta2);
  }
  EXPECT_NE(lines.at(174).find("Mean"), std::string::npos);
}

TEST(PaperReference, Table2MatchesTheTex) {
  const auto lines = tex_lines();
  if (lines.size() < 200) GTEST_SKIP() << "the paper's tex is not at " << DRAGDEM_PAPER_TEX;
  ASSERT_EQ(paper::table2().size(), 7u);
  for (const auto& r : paper::table2()) {
    const auto c = tex_cells(lines.at(r.line));
    ASSERT_EQ(c.size(), 3u) << r.line;
    EXPECT_EQ(c[0], r.shape);
    EXPECT_DOUBLE_EQ(std::stod(c[1]), r.phi_sim);
    EXPECT_DOUBLE_EQ(std::stod(c[2]), r.lcs_over_S);
  }
}

TEST(PaperReference, CitedLinesHoldWhatIsCited) {
  const auto lines = tex_lines();
  if (lines.size() < 200) GTEST_SKIP() << "the paper's tex is not at " << DRAGDEM_PAPER_TEX;
  EXPECT_NE(lines.at(203).find("F_{D,S5}"), std::string::npos);
  EXPECT_NE(lines.at(191).find("Regime II:"), std::string::npos);
  EXPECT_NE(lines.at(184).find("$1<v/\\sqrt{dg}<4$"), std::string::npos);
  EXPECT_NE(lines.at(184).find("$10<v/\\sqrt{dg}<12$"), std::string::npos);
  EXPECT_NE(lines.at(49).find("63000"), std::string::npos);
  EXPECT_NE(lines.at(49).find("300d"), std::string::npos);
  EXPECT_NE(lines.at(57).find("1200$d$"), std::string::npos);
  for (const auto& f : paper::figures()) EXPECT_NE(lines.at(f.line).find("caption"), std::string::npos) << f.number;
}

// --beside: a second campaign whose S7 lift is turned negative, so that
// lift_s7_s6 fails on it and not on ours; every other verdict is the same.
TEST(ReproduceBeside, PutsTheOtherCampaignsVerdictInAColumn) {
  const fs::path d = temp_dir();
  make_campaign(d / "ours.sqlite");
  make_campaign(d / "other.sqlite");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((d / "other.sqlite").c_str(), &db), SQLITE_OK);
  exec(db, "UPDATE cases SET F_L = -F_L WHERE shape = 'S7'; UPDATE meta SET value = 'other' WHERE key = 'name'");
  sqlite3_close(db);
  ReproduceOptions o;
  o.beside = (d / "other.sqlite").string();
  ::testing::internal::CaptureStdout();
  ASSERT_EQ(reproduce(d / "ours.sqlite", d / "out", o), 0);
  ::testing::internal::GetCapturedStdout();
  const std::string md = slurp(d / "out" / "REPRODUCTION.md");
  EXPECT_NE(md.find("| claim | tex | verdict | deciding relation | relations | on other (h = 10) |"), std::string::npos);
  for (const auto& c : claims()) {
    const auto v = cells(row_after(md, "## The paper's claims on our data", std::string("| `") + c.id + "` |"));
    ASSERT_EQ(v.size(), 6u) << c.id;
    if (std::string(c.id) == "lift_s7_s6") {
      EXPECT_NE(v[2], "**not reproduced at this scale (W = 30, h = 10)**");
      EXPECT_EQ(v[5], "not reproduced at this scale (W = 30, h = 10) (none at mu = 0, 0.5)");
    } else if (c.family != Family::lift) {  // the other lift claims involve S7's lift too
      EXPECT_EQ("**" + v[5] + "**", v[2]) << c.id;
    }
  }
  EXPECT_NE(md.find("--beside"), std::string::npos);  // the regenerate command names it
  o.beside = (d / "none.sqlite").string();
  EXPECT_THROW(reproduce(d / "ours.sqlite", d / "out2", o), Error);
  dragdem::testing::finish_temp_dir(d, HasFailure());
}

// A campaign whose summaries record bed_drift gets it counted in "What differs";
// one without says it is not recorded; a summary that is no JSON is skipped.
TEST(ReproduceBedDrift, CountsTheCasesWhoseBedWasCarried) {
  const fs::path d = temp_dir();
  make_campaign(d / "c.sqlite");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((d / "c.sqlite").c_str(), &db), SQLITE_OK);
  exec(db, R"(UPDATE cases SET summary = '{"bed_drift": {"overburden_vx_over_v": 0.05, "carried": false}}' WHERE status = 'done';
              UPDATE cases SET summary = '{"bed_drift": {"overburden_vx_over_v": 0.64, "carried": true}}'
                WHERE status = 'done' AND shape = 'S2' AND velocity IN (1, 2);
              UPDATE cases SET summary = 'not json' WHERE status = 'done' AND shape = 'S3' AND velocity = 1;
              UPDATE cases SET summary = '{"bed_drift": {"overburden_vx_over_v": 0.9, "carried": true}}' WHERE status = 'failed')");
  long long done = 0;
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "SELECT count(*) FROM cases WHERE status = 'done'", -1, &st, nullptr);
  if (sqlite3_step(st) == SQLITE_ROW) done = sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  sqlite3_close(db);
  ::testing::internal::CaptureStdout();
  ASSERT_EQ(reproduce(d / "c.sqlite", d / "out"), 0);
  ::testing::internal::GetCapturedStdout();
  const std::string md = slurp(d / "out" / "REPRODUCTION.md");
  EXPECT_NE(md.find(fmt::format("- Bed drift: in 2 of {} done cases the grains above the intruder moved at more than "
                                "0.1 of its speed at the end of the run (over/v from 0.05 to 0.64)",
                                done - 1)),
            std::string::npos)
      << md.substr(md.find("## What differs"));
  dragdem::testing::finish_temp_dir(d, HasFailure());
}

// ---------------------------------------------------------------- bad input

TEST(ReproduceBadInput, MissingOrForeignDatabaseIsAnError) {
  const fs::path d = temp_dir();
  EXPECT_THROW(reproduce(d / "missing.sqlite", d / "out"), Error);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((d / "other.sqlite").c_str(), &db), SQLITE_OK);
  exec(db, "CREATE TABLE other(a INTEGER)");
  sqlite3_close(db);
  try {
    reproduce(d / "other.sqlite", d / "out");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a dragdem campaign database"), std::string::npos) << e.what();
  }
  std::ofstream(d / "text.sqlite") << "not a database at all\n";
  EXPECT_THROW(reproduce(d / "text.sqlite", d / "out"), Error);
  EXPECT_FALSE(fs::exists(d / "out" / "REPRODUCTION.md"));
  dragdem::testing::finish_temp_dir(d, HasFailure());
}

int run_cli(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string("'") + DRAGDEM_CLI + "' " + args + " > '" + log.string() + "' 2>&1";
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

TEST(ReproduceBadInput, CommandLine) {
  const fs::path d = temp_dir();
  make_campaign(d / "campaign.sqlite");
  const std::string db = "'" + (d / "campaign.sqlite").string() + "'", out = "'" + (d / "cli").string() + "'";
  EXPECT_EQ(run_cli("reproduce " + db + " --out " + out, d / "log.txt"), 0) << slurp(d / "log.txt");
  EXPECT_TRUE(fs::exists(d / "cli" / "REPRODUCTION.md"));
  EXPECT_TRUE(fs::exists(d / "cli" / "tables" / "table1.csv"));
  EXPECT_EQ(run_cli("reproduce " + db + " --out " + out + " --figures figs --tables t", d / "log.txt"), 0);
  EXPECT_NE(slurp(d / "cli" / "REPRODUCTION.md").find("](figs/fig3_drag.png)"), std::string::npos);
  EXPECT_TRUE(fs::exists(d / "cli" / "t" / "report.md"));

  EXPECT_NE(run_cli("reproduce '" + (d / "missing.sqlite").string() + "' --out " + out, d / "log.txt"), 0);
  EXPECT_NE(slurp(d / "log.txt").find("missing.sqlite"), std::string::npos) << slurp(d / "log.txt");
  std::ofstream(d / "text.sqlite") << "not a database at all\n";
  EXPECT_EQ(run_cli("reproduce '" + (d / "text.sqlite").string() + "' --out " + out, d / "log.txt"), 1);
  EXPECT_NE(slurp(d / "log.txt").find("dragdem: error:"), std::string::npos) << slurp(d / "log.txt");
  EXPECT_EQ(run_cli("reproduce " + db + " --out " + out + " --figures /abs", d / "log.txt"), 1);
  EXPECT_NE(slurp(d / "log.txt").find("must be a relative path"), std::string::npos) << slurp(d / "log.txt");
  EXPECT_NE(run_cli("reproduce " + db, d / "log.txt"), 0);  // --out is required
  dragdem::testing::finish_temp_dir(d, HasFailure());
}

}  // namespace
}  // namespace dragdem::report

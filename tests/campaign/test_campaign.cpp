// The campaign layer: parsing and validating campaign files (every mistake
// refused with a message naming the file and key, nothing run, no database
// written), the expansion into cases, the combination of replicas, and
// `dragdem sweep` end to end on examples/smoke.toml: a full sweep, a resume
// that reruns nothing, a changed file refused, a sweep killed with SIGKILL
// mid-case and restarted, a sweep stopped with SIGINT and restarted, and
// failing cases (with a stand-in for the dragdem binary).
//
// Every sweep runs in a fresh temporary directory.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <fmt/format.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "campaign/campaign.hpp"
#include "campaign/case_lock.hpp"
#include "campaign/database.hpp"
#include "campaign/records.hpp"
#include "campaign/reuse.hpp"
#include "campaign/slurm_task.hpp"
#include "campaign/sweep.hpp"
#include "io/file_lock.hpp"
#include "core/error.hpp"
#include "nlohmann/json.hpp"
#include "../support/command.hpp"
#include "../support/temp_dir.hpp"

namespace fs = std::filesystem;
using namespace dragdem;
using ::testing::HasSubstr;

namespace {

const fs::path kCli = DRAGDEM_CLI;
const fs::path kExamples = DRAGDEM_EXAMPLES;

using dragdem::testing::quote;
using dragdem::testing::slurp;
using dragdem::testing::spit;
using Result = dragdem::testing::CommandResult;
using dragdem::testing::shell;

Result sweep(const fs::path& file, const std::string& extra = "") {
  return shell(quote(kCli.string()) + " sweep " + quote(file.string()) + " " + extra);
}

// A read-only view of a campaign database.
class Db {
 public:
  explicit Db(const fs::path& file) {
    if (sqlite3_open_v2(file.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
      sqlite3_close(db_);
      db_ = nullptr;
    }
    if (db_) sqlite3_busy_timeout(db_, 10000);
  }
  ~Db() { sqlite3_close(db_); }
  bool ok() const { return db_ != nullptr; }
  // Rows as maps column -> text ("" for NULL); NULL-ness in `nulls`.
  std::vector<std::map<std::string, std::string>> rows(const std::string& sql) {
    std::vector<std::map<std::string, std::string>> out;
    if (!db_) return out;
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
      ADD_FAILURE() << "cannot prepare " << sql << ": " << sqlite3_errmsg(db_);
      return out;
    }
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
      std::map<std::string, std::string> row;
      for (int c = 0; c < sqlite3_column_count(st); ++c) {
        const auto* t = sqlite3_column_text(st, c);
        row[sqlite3_column_name(st, c)] = t ? reinterpret_cast<const char*>(t) : "";
        if (sqlite3_column_type(st, c) == SQLITE_NULL) row[std::string(sqlite3_column_name(st, c)) + ".null"] = "1";
      }
      out.push_back(std::move(row));
    }
    if (rc != SQLITE_DONE) ADD_FAILURE() << sql << ": " << sqlite3_errmsg(db_);
    sqlite3_finalize(st);
    return out;
  }
  double real(const std::string& sql) {
    sqlite3_stmt* st = nullptr;
    double v = NAN;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW)
      v = sqlite3_column_double(st, 0);
    sqlite3_finalize(st);
    return v;
  }
  long count(const std::string& sql) { return std::lround(real(sql)); }
  std::string text(const std::string& sql) {
    auto r = rows(sql);
    return r.empty() ? "" : r.front().begin()->second;
  }

 private:
  sqlite3* db_ = nullptr;
};

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override { dir = dragdem::testing::make_temp_dir("campaign"); }
  void TearDown() override { dragdem::testing::finish_temp_dir(dir, HasFailure()); }
  // examples/smoke.toml with its output in this test's directory.
  fs::path smoke(const std::string& edit_from = "", const std::string& edit_to = "") {
    std::string text = slurp(kExamples / "smoke.toml");
    EXPECT_FALSE(text.empty()) << "cannot read examples/smoke.toml";
    text = std::regex_replace(text, std::regex(R"(\noutput = "[^"]*")"), "\noutput = \"out\"");
    if (!edit_from.empty()) {
      const auto at = text.find(edit_from);
      EXPECT_NE(at, std::string::npos) << edit_from;
      if (at != std::string::npos) text.replace(at, edit_from.size(), edit_to);
    }
    const fs::path f = dir / "smoke.toml";
    spit(f, text);
    return f;
  }
  fs::path out() const { return dir / "out"; }
  fs::path db() const { return dir / "out" / "campaign.sqlite"; }
  fs::path dir;
};

// A case that never started may change the keys that only observe it
// (fields.*: they change no bit of a run), so that a long campaign can give
// the grids it has not reached coarse-grained fields; any other key, or a
// case that started or was handed to Slurm, is refused as before.
TEST_F(TempDir, ACaseThatNeverStartedMayChangeOnlyItsFieldsKeys) {
  const auto first = campaign::load_campaign(smoke());
  fs::create_directories(out());
  {
    campaign::Database d(db().string(), true);
    ASSERT_EQ(campaign::insert_cases(d, first, {}), static_cast<int>(first.cases.size()));
    d.exec("UPDATE cases SET attempts = 1 WHERE id = 1");  // the first case has started
  }
  const std::string fields = "intruder.travel = 6\nfields.every = 20\nfields.x_min = -5";
  const auto with_fields = campaign::load_campaign(smoke("intruder.travel = 6", fields));
  try {
    (void)campaign::check_compatible(with_fields);
    ADD_FAILURE() << "a started case changed its fields keys";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("was set up differently"));
    EXPECT_THAT(e.what(), HasSubstr("fields.every"));
  }
  {
    campaign::Database d(db().string(), false);
    d.exec("UPDATE cases SET attempts = 0 WHERE id = 1");
  }
  auto rows = campaign::check_compatible(with_fields);
  for (const auto& c : with_fields.cases) EXPECT_EQ(rows.at(c.dir).new_spec, c.spec) << c.dir;
  {
    campaign::Database d(db().string(), false);
    EXPECT_EQ(campaign::insert_cases(d, with_fields, rows), 0) << "no case is new";
    EXPECT_EQ(d.scalar("SELECT count(*) FROM cases WHERE case_spec LIKE '%fields.every = 20%'"),
              static_cast<std::int64_t>(with_fields.cases.size()));
    EXPECT_EQ(d.scalar("SELECT count(*) FROM events WHERE event = 'respecified'"),
              static_cast<std::int64_t>(with_fields.cases.size()));
  }
  EXPECT_NO_THROW((void)campaign::check_compatible(with_fields)) << "the database now holds the new keys";
  // Another key, even of a case that never started, is what it runs: refused.
  const auto longer = campaign::load_campaign(smoke("intruder.travel = 6", "intruder.travel = 7\nfields.every = 20\nfields.x_min = -5"));
  EXPECT_THROW((void)campaign::check_compatible(longer), Error);
}

// Every consistency rule a finished campaign must satisfy.
void expect_complete(const fs::path& out, std::size_t cases) {
  Db db(out / "campaign.sqlite");
  ASSERT_TRUE(db.ok());
  EXPECT_EQ(db.text("PRAGMA integrity_check"), "ok");
  EXPECT_EQ(db.text("PRAGMA journal_mode"), "wal");
  EXPECT_EQ(db.count("SELECT count(*) FROM cases"), static_cast<long>(cases));
  EXPECT_EQ(db.count("SELECT count(*) FROM cases WHERE status = 'done'"), static_cast<long>(cases));
  EXPECT_EQ(db.count("SELECT count(*) FROM cases WHERE status = 'running'"), 0);
  // Done exactly once: one 'done' event per case, and no case started again after it.
  for (const auto& r : db.rows("SELECT c.id, count(e.id) AS n FROM cases c LEFT JOIN events e ON e.case_id = c.id "
                               "AND e.event IN ('done', 'adopted') GROUP BY c.id"))
    EXPECT_EQ(r.at("n"), "1") << "case " << r.at("id");
  EXPECT_EQ(db.count("SELECT count(*) FROM events s JOIN events d ON s.case_id = d.case_id AND d.event = 'done' "
                     "WHERE s.event = 'started' AND s.id > d.id"),
            0);
  for (const auto& r : db.rows("SELECT * FROM cases")) {
    const fs::path d = out / r.at("dir");
    ASSERT_TRUE(fs::is_directory(d)) << d;
    for (const char* f : {"summary.json", "config.toml", "case.toml", "final.ckpt", "run.log"})
      EXPECT_TRUE(fs::exists(d / f)) << d / f;
    const auto s = nlohmann::json::parse(slurp(d / "summary.json"));
    EXPECT_EQ(r.at("summary"), slurp(d / "summary.json"));
    EXPECT_EQ(s.at("status"), "ok");
    EXPECT_EQ(s.at("shape").get<std::string>(), r.at("shape"));
    EXPECT_DOUBLE_EQ(s.at("velocity").get<double>(), std::stod(r.at("velocity")));
    EXPECT_DOUBLE_EQ(s.at("mu").get<double>(), std::stod(r.at("mu")));
    // The database's numbers are the summary's, bit for bit.
    Db one(out / "campaign.sqlite");
    const std::string id = r.at("id");
    auto col = [&](const char* c) { return one.real(std::string("SELECT ") + c + " FROM cases WHERE id = " + id); };
    const auto& m = s.at("means");
    for (const char* k : {"F_D", "F_L", "N"}) {
      EXPECT_EQ(col(k), m.at(k).at("mean").get<double>()) << k << " of " << d;
      EXPECT_EQ(col((std::string(k) + "_err").c_str()), m.at(k).at("stderr").get<double>()) << k << " of " << d;
    }
    EXPECT_EQ(col("depth_achieved"), s.at("depth").get<double>());
    EXPECT_EQ(col("steady"), s.at("steady_state").at("reached").get<bool>() ? 1.0 : 0.0);
    EXPECT_GE(std::stoi(r.at("attempts")), 1);
    EXPECT_GT(std::stod(r.at("wall_seconds")), 0);
  }
  // No half-written case is left behind.
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    const auto n = e.path().filename().string();
    EXPECT_EQ(n.find(".partial"), std::string::npos) << e.path();
    EXPECT_EQ(n.find(".failed"), std::string::npos) << e.path();
  }
  EXPECT_EQ(db.count("SELECT count(*) FROM results WHERE replicas_done = replicas"), db.count("SELECT count(*) FROM results"));
}

// ---------------------------------------------------------------- parsing

TEST(CampaignParse, SmokeExpandsIntoItsCases) {
  const auto cp = campaign::load_campaign(kExamples / "smoke.toml");
  EXPECT_EQ(cp.name, "smoke");
  EXPECT_EQ(cp.output, (kExamples / ".." / "runs" / "smoke").lexically_normal());
  EXPECT_EQ(cp.beds, cp.output / "beds");
  ASSERT_EQ(cp.cases.size(), 4u);
  std::set<std::string> beds, dirs;
  for (const auto& c : cp.cases) {
    beds.insert(c.bed_key);
    dirs.insert(c.dir);
    EXPECT_EQ(c.config.intruder.shape, c.shape);
    EXPECT_EQ(c.config.intruder.velocity, c.velocity);
    EXPECT_EQ(c.config.material.contact.mu, c.mu);
    EXPECT_EQ(c.config.intruder.depth, c.depth);
    EXPECT_EQ(c.config.run.seed, 1u);
    EXPECT_EQ(c.config.bed.cache, (cp.output / "beds").string());
    EXPECT_EQ(c.bed_file, (cp.output / "beds" / ("bed-" + c.bed_key + ".ckpt")).string());
    EXPECT_GT(c.cost, 0);
    EXPECT_THAT(c.spec, HasSubstr("bed.width = 20\n"));
    EXPECT_THAT(c.spec, HasSubstr("intruder.velocity = "));
  }
  EXPECT_EQ(beds.size(), 2u) << "cases that differ only by velocity share a bed";
  EXPECT_EQ(dirs.size(), 4u);
  EXPECT_TRUE(dirs.count("cases/velocity/S1_mu0.1_v2_h4_r0")) << *dirs.begin();
  const auto a = nlohmann::json::parse(campaign::analysis_json(cp.analysis));
  EXPECT_EQ(a.at("regime2"), nlohmann::json::array({1.5, 8.0}));
}

TEST(CampaignParse, EveryPresetIsValid) {
  for (const char* f : {"smoke.toml", "quick.toml", "paper.toml", "study.toml", "replicas.toml", "finite-size.toml",
                        "surface.toml", "study-wide.toml", "paper-box.toml", "settle-check.toml",
                        "settle-check-deep.toml", "paper-scale-replicas.toml",
                        "paper-scale-undamped.toml"}) {
    SCOPED_TRACE(f);
    campaign::Campaign cp;
    ASSERT_NO_THROW(cp = campaign::load_campaign(kExamples / f));
    EXPECT_FALSE(cp.cases.empty());
  }
  const auto quick = campaign::load_campaign(kExamples / "quick.toml");
  std::set<std::string> shapes;
  std::set<double> mus, velocities;
  for (const auto& c : quick.cases)
    if (c.series == "velocity") shapes.insert(c.shape), mus.insert(c.mu), velocities.insert(c.velocity);
  EXPECT_EQ(shapes.size(), 7u);
  EXPECT_EQ(mus, (std::set<double>{0.0, 0.1, 0.5}));
  EXPECT_GE(velocities.size(), 8u);
  EXPECT_EQ(*velocities.begin(), 0.1);
  EXPECT_EQ(*velocities.rbegin(), 20.0);
}

// Issue 18's study: 7 shapes x 3 frictions x at least 9 velocities from 0.1 to 20
// in a 100 d box at h = 30, and the depth series h = 15 .. 60 at v = 1 and 5;
// every run under the run-length control and shorter than the box.
TEST(CampaignParse, TheStudyHasTheScaleAndCasesTheIssueAsks) {
  const auto cp = campaign::load_campaign(kExamples / "study.toml");
  std::set<std::string> shapes;
  std::set<double> mus, velocities, depths, depth_velocities;
  for (const auto& c : cp.cases) {
    EXPECT_EQ(c.config.bed.width, 100.0);
    EXPECT_GT(c.config.intruder.target_error, 0.0);
    EXPECT_LT(c.config.intruder.travel, c.config.bed.width) << case_label(c) << ": would cross its own wake";
    if (c.series == "velocity") {
      EXPECT_EQ(c.depth, 30.0);
      shapes.insert(c.shape), mus.insert(c.mu), velocities.insert(c.velocity);
    } else {
      EXPECT_EQ(c.series, "depth");
      EXPECT_EQ(c.mu, 0.1);
      depths.insert(c.depth), depth_velocities.insert(c.velocity);
    }
  }
  EXPECT_EQ(shapes.size(), 7u);
  EXPECT_EQ(mus, (std::set<double>{0.0, 0.1, 0.5}));
  for (double v : {0.1, 0.5, 1.0, 2.0, 4.0, 8.0, 12.0, 16.0, 20.0}) EXPECT_TRUE(velocities.count(v)) << v;
  EXPECT_EQ(depths, (std::set<double>{15.0, 30.0, 45.0, 60.0}));
  EXPECT_EQ(depth_velocities, (std::set<double>{1.0, 5.0}));
}

// Issue 16's side-by-side study: S1, S3, S4, S6, S7 x mu = 0.1 x v = 0.5, 2, 12 with exact
// outlines; the particle-built side is the study's own case, which must be the same
// configuration but for the surface (tools/surface-compare checks it again on the databases).
TEST(CampaignParse, EveryExactSurfaceCaseHasAStudyCaseThatDiffersOnlyInTheSurface) {
  const auto surface = campaign::load_campaign(kExamples / "surface.toml");
  const auto study = campaign::load_campaign(kExamples / "study.toml");
  auto without_surface = [](const std::string& spec) {
    std::string kept;
    std::istringstream in(spec);
    for (std::string line; std::getline(in, line);)
      if (line.rfind("intruder.surface", 0) != 0 && line.rfind("intruder.corner_radius", 0) != 0) kept += line + "\n";
    return kept;
  };
  std::map<std::string, std::string> study_spec;
  for (const auto& c : study.cases)
    if (c.series == "velocity") study_spec[c.shape + " v=" + std::to_string(c.velocity) + " mu=" + std::to_string(c.mu)] = c.spec;
  std::set<std::string> beds, pairs;
  for (const auto& c : surface.cases) {
    EXPECT_EQ(c.config.intruder.surface, body::SurfaceKind::Exact) << case_label(c);
    EXPECT_EQ(c.series, "exact") << case_label(c);
    beds.insert(c.bed_key);
    const std::string key = c.shape + " v=" + std::to_string(c.velocity) + " mu=" + std::to_string(c.mu);
    pairs.insert(key);
    ASSERT_TRUE(study_spec.count(key)) << key << " has no study case";
    EXPECT_EQ(without_surface(c.spec), without_surface(study_spec[key])) << key;
  }
  EXPECT_EQ(pairs.size(), 15u);
  EXPECT_EQ(beds.size(), 5u);  // one per shape; the grains settle around the body
}

// Issue 18's finite-size series takes its W = 100, h = 30 points from the
// study: W50's cases with the study's box (width 100, 7000 grains) and its
// maximum travel (40 d at v = 0.5, 80 d faster) must be the study's velocity
// cases key for key, or tools/finite-size would mix two configurations.
TEST(CampaignParse, FiniteSizeW100IsTheStudysOwnCases) {
  const auto fs_cp = campaign::load_campaign(kExamples / "finite-size.toml");
  const auto study = campaign::load_campaign(kExamples / "study.toml");
  std::map<std::string, std::string> study_spec;
  for (const auto& c : study.cases)
    if (c.series == "velocity" && c.depth == 30.0)
      study_spec[c.shape + " v=" + std::to_string(c.velocity) + " mu=" + std::to_string(c.mu)] = c.spec;
  int compared = 0;
  for (const auto& c : fs_cp.cases) {
    EXPECT_NE(c.series, "W100") << "W100 is the study's: " << case_label(c);
    if (c.series != "W50") continue;
    // Where the beds are kept is no part of the physics.
    std::string spec = std::regex_replace(c.spec, std::regex("bed\\.cache = [^\n]*\n"), "");
    spec = std::regex_replace(spec, std::regex("bed\\.width = 50\n"), "bed.width = 100\n");
    spec = std::regex_replace(spec, std::regex("bed\\.grains = 3500\n"), "bed.grains = 7000\n");
    spec = std::regex_replace(spec, std::regex("intruder\\.travel = 40\n"),
                              c.velocity == 0.5 ? "intruder.travel = 40\n" : "intruder.travel = 80\n");
    const std::string key = c.shape + " v=" + std::to_string(c.velocity) + " mu=" + std::to_string(c.mu);
    ASSERT_TRUE(study_spec.count(key)) << key << " has no study case";
    EXPECT_EQ(spec, study_spec[key]) << key;
    ++compared;
  }
  EXPECT_EQ(compared, 12);
}

// The wide study is the study in a 200 d box: every case is a study case with
// the box and the grains doubled, nothing else changed, so that the two
// campaigns compare box for box.
TEST(CampaignParse, TheWideStudyIsTheStudyInABoxTwiceAsWide) {
  const auto wide = campaign::load_campaign(kExamples / "study-wide.toml");
  const auto study = campaign::load_campaign(kExamples / "study.toml");
  auto key = [](const campaign::Case& c) {
    return fmt::format("{} {} mu={} v={} h={}", c.series, c.shape, c.mu, c.velocity, c.depth);
  };
  std::map<std::string, const campaign::Case*> by_key;
  for (const auto& c : study.cases) by_key[key(c)] = &c;
  ASSERT_EQ(wide.cases.size(), study.cases.size());
  for (const auto& c : wide.cases) {
    ASSERT_TRUE(by_key.count(key(c))) << key(c) << " has no study case";
    const auto& s = *by_key[key(c)];
    EXPECT_EQ(c.config.bed.width, 2 * s.config.bed.width) << key(c);
    EXPECT_EQ(c.config.bed.grains, 2 * s.config.bed.grains) << key(c);
    std::string spec = std::regex_replace(c.spec, std::regex("bed\\.(width|grains|cache) = [^\n]*\n"), "");
    EXPECT_EQ(spec, std::regex_replace(s.spec, std::regex("bed\\.(width|grains|cache) = [^\n]*\n"), "")) << key(c);
    EXPECT_LT(c.config.intruder.travel, c.config.bed.width) << key(c);
  }
}

TEST(CampaignParse, ReplicasGetTheirOwnSeedsAndBeds) {
  const std::string text = R"(
[campaign]
name = "rep"
output = "somewhere"
replicas = 3
[base]
run.seed = 7
bed.width = 20
bed.grains = 250
intruder.length_x = 4
intruder.length_y = 4
[[grid]]
name = "v"
shapes = ["S3"]
mu = [0.1]
velocities = [1, 2]
depths = [4]
[[grid]]
name = "deep"
shapes = ["S1"]
mu = [0]
velocities = [1]
depths = [6]
base.bed.grains = 400
[grid.base.intruder]
travel = 3
)";
  const auto cp = campaign::parse_campaign(text, "/tmp/x/rep.toml");
  EXPECT_EQ(cp.output, fs::path("/tmp/x/somewhere"));
  ASSERT_EQ(cp.cases.size(), 9u);
  std::map<std::string, std::set<std::string>> beds_by_velocity;
  for (const auto& c : cp.cases) {
    EXPECT_EQ(c.config.run.seed, 7u + static_cast<unsigned>(c.replica));
    EXPECT_THAT(c.dir, HasSubstr("_r" + std::to_string(c.replica)));
    if (c.series == "v") {
      EXPECT_EQ(c.config.bed.grains, 250);
      EXPECT_EQ(c.config.intruder.travel, 60);  // the default
      beds_by_velocity[std::to_string(c.velocity)].insert(c.bed_key);
    } else {
      EXPECT_EQ(c.config.bed.grains, 400);
      EXPECT_EQ(c.config.intruder.travel, 3);
      EXPECT_EQ(c.config.bed.width, 20);
    }
  }
  // Replicas are independent beds; velocities of one replica share one.
  for (const auto& [v, keys] : beds_by_velocity) EXPECT_EQ(keys.size(), 3u);
  EXPECT_EQ(beds_by_velocity.begin()->second, beds_by_velocity.rbegin()->second);
}

// Replicas by position: one shared bed, each replica carved a quarter of the
// box further along (a carving instead of a pour per replica).
TEST(CampaignParse, PositionReplicasShareTheSeedAndTheBedAndStartAlongTheBox) {
  const std::string text = R"(
[campaign]
name = "rep"
output = "somewhere"
replicas = 4
replicas_vary = "position"
[base]
run.seed = 7
bed.width = 20
bed.grains = 250
bed.placement = "inserted"
intruder.length_x = 4
intruder.length_y = 4
[[grid]]
name = "v"
shapes = ["S3"]
mu = [0.1]
velocities = [1, 2]
depths = [4]
)";
  const auto cp = campaign::parse_campaign(text, "/tmp/x/rep.toml");
  ASSERT_EQ(cp.cases.size(), 8u);
  std::map<int, std::set<std::string>> keys_by_replica;
  std::set<std::string> shared;
  for (const auto& c : cp.cases) {
    EXPECT_EQ(c.config.run.seed, 7u);
    if (c.replica == 0) EXPECT_FALSE(c.config.intruder.x.has_value());
    else EXPECT_DOUBLE_EQ(*c.config.intruder.x, std::fmod(5.0 + 5.0 * c.replica, 20.0));
    keys_by_replica[c.replica].insert(c.bed_key);
    shared.insert(c.base_bed_file);
  }
  EXPECT_EQ(shared.size(), 1u) << "every replica is carved from the one shared bed";
  std::set<std::string> all;
  for (const auto& [r, keys] : keys_by_replica) {
    EXPECT_EQ(keys.size(), 1u) << "the velocities of one replica share its carving";
    all.insert(*keys.begin());
  }
  EXPECT_EQ(all.size(), 4u) << "each replica has its own carving";
  // Replica 0 is the case a seed-replica campaign has: reuse can take it.
  const auto by_seed = campaign::parse_campaign(
      std::regex_replace(text, std::regex("replicas_vary = \"position\""), "replicas_vary = \"seed\""),
      "/tmp/x/rep.toml");
  EXPECT_EQ(by_seed.cases[0].replica, 0);
  EXPECT_EQ(by_seed.cases[0].spec, cp.cases[0].spec);
  EXPECT_EQ(by_seed.cases[0].config_toml, cp.cases[0].config_toml);
  EXPECT_NE(by_seed.cases[1].config.run.seed, 7u);
}

TEST(CampaignParse, ReplicasCombine) {
  auto one = campaign::combine_replicas({5.0}, {0.5});
  EXPECT_EQ(one.n, 1);
  EXPECT_EQ(one.mean, 5.0);
  EXPECT_EQ(one.err, 0.5);
  // Scatter larger than the propagated errors: s / sqrt(n).
  auto two = campaign::combine_replicas({11.0, 12.0}, {0.1, 0.1});
  EXPECT_DOUBLE_EQ(two.mean, 11.5);
  EXPECT_DOUBLE_EQ(two.err, 0.5);
  // Propagated errors larger than the scatter: sqrt(sum e^2) / n.
  auto tight = campaign::combine_replicas({3.0, 3.0, 3.0}, {0.3, 0.3, 0.3});
  EXPECT_DOUBLE_EQ(tight.err, std::sqrt(0.27) / 3);
}

// --------------------------------------------------------- bad campaigns

// A valid campaign, then `from` replaced by `to`.
std::string good_campaign() {
  return R"([campaign]
name = "bad"
output = "out"
jobs = 1
[base]
bed.width = 20
bed.grains = 250
intruder.length_x = 4
intruder.length_y = 4
intruder.travel = 1
[[grid]]
name = "velocity"
shapes = ["S1", "S3"]
mu = [0.1]
velocities = [1.0, 2.0]
depths = [4.0]
[analysis]
regime1 = [0.1, 1.2]
)";
}

struct BadCase {
  const char* name;
  const char* from;  // replaced in good_campaign() ("" = append `to`)
  const char* to;
  std::vector<std::string> needles;
};

void PrintTo(const BadCase& b, std::ostream* os) { *os << b.name; }

class BadCampaign : public TempDir, public ::testing::WithParamInterface<BadCase> {};

TEST_P(BadCampaign, IsRefusedWithAClearMessageAndNothingWritten) {
  const auto& p = GetParam();
  std::string text = good_campaign();
  if (std::string(p.from).empty()) {
    text += p.to;
  } else {
    const auto at = text.find(p.from);
    ASSERT_NE(at, std::string::npos) << p.from;
    text.replace(at, std::string(p.from).size(), p.to);
  }
  const fs::path f = dir / "bad.toml";
  spit(f, text);
  // The library's message...
  try {
    (void)campaign::load_campaign(f);
    ADD_FAILURE() << "accepted:\n" << text;
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_THAT(msg, HasSubstr(f.string())) << "the message must name the file";
    for (const auto& n : p.needles) EXPECT_THAT(msg, HasSubstr(n));
  }
  // ...and the command line's: exit code 1, nothing run, no database, no output directory.
  const auto r = sweep(f);
  EXPECT_EQ(r.code, 1) << r;
  EXPECT_THAT(r.output, HasSubstr("dragdem: error: "));
  for (const auto& n : p.needles) EXPECT_THAT(r.output, HasSubstr(n)) << r;
  EXPECT_FALSE(fs::exists(dir / "out")) << "a refused campaign must write nothing";
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1u) << "only the campaign file itself";
}

INSTANTIATE_TEST_SUITE_P(
    Campaign, BadCampaign,
    ::testing::Values(
        BadCase{"UnknownShape", R"(["S1", "S3"])", R"(["S1", "S9"])",
                {"grid \"velocity\".shapes[1] = \"S9\": unknown shape", "S1 (square)"}},
        BadCase{"LowercaseShape", R"(["S1", "S3"])", R"(["s1"])", {"unknown shape", "did you mean \"S1\"?"}},
        BadCase{"EmptyShapes", R"(["S1", "S3"])", "[]", {"grid \"velocity\".shapes = []", "the grid is empty"}},
        BadCase{"EmptyVelocities", "velocities = [1.0, 2.0]", "velocities = []",
                {"grid \"velocity\".velocities = []", "empty"}},
        BadCase{"EmptyDepths", "depths = [4.0]", "depths = []", {"grid \"velocity\".depths = []", "empty"}},
        BadCase{"NegativeVelocity", "velocities = [1.0, 2.0]", "velocities = [1.0, -2.0]",
                {"grid \"velocity\".velocities[1] = -2.0", "a velocity must be > 0"}},
        BadCase{"ZeroVelocity", "velocities = [1.0, 2.0]", "velocities = [0]",
                {"velocities[0] = 0", "a velocity must be > 0"}},
        BadCase{"NegativeFriction", "mu = [0.1]", "mu = [-0.1]", {"grid \"velocity\".mu[0] = -0.1", "[0, 100]"}},
        BadCase{"NegativeDepth", "depths = [4.0]", "depths = [-1]", {"depths[0] = -1", "a depth"}},
        BadCase{"VelocityNotANumber", "velocities = [1.0, 2.0]", "velocities = [\"fast\"]",
                {"velocities[0] = \"fast\"", "expected a velocity"}},
        BadCase{"VelocitiesNotAnArray", "velocities = [1.0, 2.0]", "velocities = 2.0",
                {"grid \"velocity\".velocities = 2.0", "non-empty array"}},
        BadCase{"DuplicateVelocity", "velocities = [1.0, 2.0]", "velocities = [1.0, 1]", {"appears twice"}},
        BadCase{"MissingGridKey", "depths = [4.0]\n", "", {"grid \"velocity\": missing key 'depths'"}},
        BadCase{"NoGrid", "[[grid]]\nname = \"velocity\"\nshapes = [\"S1\", \"S3\"]\nmu = [0.1]\nvelocities = [1.0, "
                          "2.0]\ndepths = [4.0]\n",
                "", {"no [[grid]]"}},
        BadCase{"UnknownGridKey", "velocities = [1.0, 2.0]", "velocity = [1.0, 2.0]",
                {"grid[0]: unknown key 'velocity' (did you mean 'velocities'?)"}},
        BadCase{"UnknownCampaignKey", "jobs = 1", "jbos = 1", {"[campaign]: unknown key 'jbos' (did you mean 'jobs'?)"}},
        BadCase{"UnknownSection", "[analysis]", "[analyss]", {"unknown section 'analyss' (did you mean 'analysis'?)"}},
        BadCase{"UnknownAnalysisKey", "regime1 = [0.1, 1.2]", "regim1 = [0.1, 1.2]",
                {"[analysis]: unknown key 'regim1' (did you mean 'regime1'?)"}},
        BadCase{"UnknownBaseKey", "bed.grains = 250", "bed.grians = 250",
                {"[base]", "unknown key 'bed.grians' (did you mean 'bed.grains'?)"}},
        BadCase{"UnknownBaseSection", "bed.grains = 250", "bead.grains = 250",
                {"[base]", "unknown section 'bead' (did you mean 'bed'?)"}},
        BadCase{"BaseWrongType", "bed.grains = 250", "bed.grains = \"many\"",
                {"[base]: bed.grains = \"many\": expected an integer"}},
        BadCase{"BaseOutOfRange", "bed.width = 20", "bed.width = -20", {"[base]: bed.width = -20: expected a number in (0, 1000000]"}},
        BadCase{"BaseSetsAGridKey", "bed.width = 20", "bed.width = 20\nintruder.velocity = 3",
                {"base.intruder.velocity = 3: this key is set by each [[grid]]'s velocities"}},
        BadCase{"WrongType", "jobs = 1", "jobs = \"two\"", {"campaign.jobs = \"two\": expected an integer"}},
        BadCase{"ReplicasOutOfRange", "jobs = 1", "replicas = 0", {"campaign.replicas = 0: expected an integer in [1, 1000]"}},
        BadCase{"ReplicasVaryUnknown", "jobs = 1", "replicas_vary = \"bed\"",
                {"campaign.replicas_vary = \"bed\"", "\"seed\"", "\"position\""}},
        BadCase{"PositionReplicasOfPouredBeds", "jobs = 1", "replicas_vary = \"position\"",
                {"campaign.replicas_vary = \"position\" needs bed.placement = \"inserted\""}},
        BadCase{"ThreadsOutOfRange", "jobs = 1", "threads_per_case = 0", {"campaign.threads_per_case = 0"}},
        BadCase{"BadName", "name = \"bad\"", "name = \"a/b\"", {"campaign.name = \"a/b\"", "letters, digits"}},
        BadCase{"DuplicateGridName", "", "[[grid]]\nname = \"velocity\"\nshapes = [\"S2\"]\nmu = [0]\nvelocities = "
                                         "[1]\ndepths = [4]\n",
                {"grid[1].name = \"velocity\": two grids have this name"}},
        BadCase{"BadRegime", "regime1 = [0.1, 1.2]", "regime1 = [1.2, 0.1]",
                {"analysis.regime1 = [1.2, 0.1]", "[lo, hi] with 0 <= lo < hi"}},
        BadCase{"TooDeep", "depths = [4.0]", "depths = [40.0]",
                {"case velocity S1 mu=0.1 v=1 h=40 r0", "would touch the wall"}},
        BadCase{"InvalidToml", "jobs = 1", "jobs = = 1", {"invalid TOML"}},
        BadCase{"ReuseNotAnArray", "jobs = 1", "jobs = 1\nreuse = \"a.sqlite\"",
                {"campaign.reuse = \"a.sqlite\": expected an array of paths"}},
        BadCase{"ReuseEmptyPath", "jobs = 1", "jobs = 1\nreuse = [\"\"]",
                {"campaign.reuse[0] = \"\": expected a non-empty string"}},
        BadCase{"KeyOutsideSections", "[campaign]", "jobs = 3\n[campaign]", {"key 'jobs' is outside any section"}},
        // Issue 34, defect 15: the run-length checks of `dragdem run`, case by case, before anything is poured.
        BadCase{"TinyVelocity", "velocities = [1.0, 2.0]", "velocities = [1e-300]",
                {"(case ", "intruder.velocity = 1e-300", "more than the"}},
        BadCase{"TinyTimeStep", "intruder.travel = 1\n", "intruder.travel = 1\ntime.dt = 1e-300\n",
                {"(case ", "more than the"}},
        BadCase{"EndlessTravel", "intruder.travel = 1\n", "intruder.travel = 1e308\n",
                {"(case ", "intruder.travel = 1e+308", "more than the"}},
        BadCase{"LongTimeStep", "intruder.travel = 1\n",
                "intruder.travel = 1\ntime.dt = 0.005\noutput.sample_interval = 0.01\n",
                {"(case ", "time.dt = 0.005 is longer than"}}),
    [](const ::testing::TestParamInfo<BadCase>& i) { return std::string(i.param.name); });

// ------------------------------------------------------------- sweeping

using Sweep = TempDir;

TEST_F(Sweep, SmokeRunsEveryCaseOnceAndAResumeRerunsNothing) {
  const auto f = smoke();
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = sweep(f);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.code, 0) << r;
  std::printf("smoke sweep: %.1f s\n", secs);
  EXPECT_THAT(r.output, HasSubstr("4/4 done, 0 running, 0 left, 0 failed"));
  EXPECT_THAT(r.output, HasSubstr("ETA"));
  EXPECT_THAT(r.output, HasSubstr("all 4 cases done"));
  expect_complete(out(), 4);
  {
    Db db(this->db());
    EXPECT_EQ(db.count("SELECT count(*) FROM cases WHERE attempts = 1"), 4);
    EXPECT_EQ(db.text("SELECT value FROM meta WHERE key = 'name'"), "smoke");
    EXPECT_EQ(db.text("SELECT value FROM meta WHERE key = 'campaign_toml'"), slurp(f));
    EXPECT_EQ(nlohmann::json::parse(db.text("SELECT value FROM meta WHERE key = 'analysis'")).at("regime3"),
              nlohmann::json::array({10.0, 20.0}));
    EXPECT_FALSE(db.text("SELECT value FROM meta WHERE key = 'created'").empty());
    EXPECT_EQ(db.count("SELECT count(*) FROM results"), 4);
  }
  // The whole chain CI runs: the tables and the figures from this database.
  const auto an = shell(quote(kCli.string()) + " analyze " + quote(db().string()) + " -o " + quote((out() / "analysis").string()));
  EXPECT_EQ(an.code, 0) << an;
  EXPECT_TRUE(fs::exists(out() / "analysis" / "report.md"));
  EXPECT_TRUE(fs::exists(out() / "analysis" / "table1.csv"));
  const auto pl = shell(quote(kCli.string()) + " plot " + quote(db().string()) + " -o " + quote((out() / "figures").string()));
  EXPECT_EQ(pl.code, 0) << pl;
  std::size_t pngs = 0;
  if (fs::exists(out() / "figures"))
    for (const auto& e : fs::directory_iterator(out() / "figures")) pngs += e.path().extension() == ".png";
  EXPECT_GE(pngs, 3u) << pl;

  // One bed per shape, prepared once, and every case started from the cache.
  std::size_t beds = 0;
  for (const auto& e : fs::directory_iterator(out() / "beds")) beds += e.path().extension() == ".ckpt";
  EXPECT_EQ(beds, 2u);
  for (const auto& e : fs::recursive_directory_iterator(out() / "cases"))
    if (e.path().filename() == "summary.json") {
      EXPECT_THAT(nlohmann::json::parse(slurp(e.path())).at("bed").get<std::string>(), HasSubstr("(cached)"));
    }

  // Again: nothing to do, nothing rerun.
  Db before(db());
  const long events = before.count("SELECT count(*) FROM events");
  const std::string bytes = slurp(db());
  const auto again = sweep(f);
  EXPECT_EQ(again.code, 0) << again;
  EXPECT_THAT(again.output, HasSubstr("4 done, 0 failed, 0 to run"));
  EXPECT_EQ(Db(db()).count("SELECT count(*) FROM events"), events);
  // Not a byte changed: a committed finished campaign stays clean when its report is regenerated.
  EXPECT_TRUE(slurp(db()) == bytes) << "the database file changed";

  // A changed case is refused, and the database is left alone.
  spit(f, std::regex_replace(slurp(f), std::regex(R"(intruder\.travel = \S+)"), "intruder.travel = 7"));
  const auto changed = sweep(f);
  EXPECT_EQ(changed.code, 1) << changed;
  EXPECT_THAT(changed.output, HasSubstr("no longer matches its database"));
  EXPECT_THAT(changed.output, HasSubstr("intruder.travel: 6 in the database, 7 in the file"));
  EXPECT_EQ(Db(db()).count("SELECT count(*) FROM events"), events);
  // So is a dropped one.
  spit(f, std::regex_replace(slurp(smoke()), std::regex(R"(velocities = \[1\.0, 2\.0\])"), "velocities = [1.0]"));
  const auto dropped = sweep(f);
  EXPECT_EQ(dropped.code, 1) << dropped;
  EXPECT_THAT(dropped.output, HasSubstr("2 cases of the database are not in the file"));
  expect_complete(out(), 4);
}

// With one job the order is plain: the first bed, every case on it, and
// only then the second bed, though the queue runs the most expensive case
// of each bed first. Beds are not kept in the repository, so a sweep
// stopped early (the end of a session, a job's time limit) leaves no half-
// used beds behind to pour again.
TEST_F(Sweep, EachBedIsPreparedWhenTheBedsInHandHaveNoCaseLeft) {
  const auto r = sweep(smoke(), "-j 1");
  ASSERT_EQ(r.code, 0) << r;
  const std::regex preparing(R"(\[sweep\] preparing bed \S+ \((S\d),)"), done(R"(\[sweep\] done \S+ (S\d) )");
  std::vector<std::string> order;  // "bed S1", "case S1", ...
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_search(line, m, preparing)) order.push_back("bed " + m[1].str());
    else if (std::regex_search(line, m, done)) order.push_back("case " + m[1].str());
  }
  ASSERT_EQ(order.size(), 6u) << r;
  const std::string a = order.front().substr(4), b = order.back().substr(5);  // "bed S1", "case S3"
  EXPECT_NE(a, b) << r;
  EXPECT_EQ(order, (std::vector<std::string>{"bed " + a, "case " + a, "case " + a, "bed " + b, "case " + b,
                                             "case " + b}))
      << r;
  expect_complete(out(), 4);
  // Each bed's log says how its pour went.
  int logs = 0;
  for (const auto& e : fs::directory_iterator(out() / "beds"))
    if (e.path().extension() == ".log") {
      ++logs;
      const auto log = slurp(e.path());
      EXPECT_THAT(log, HasSubstr("[prepare] pouring 250 grains")) << e.path();
      EXPECT_THAT(log, HasSubstr("[prepare] settled after t = ")) << e.path();
    }
  EXPECT_EQ(logs, 2);
}

// bed.placement = "inserted" in a sweep on two jobs: the two shapes' beds are
// carved from one shared bed, poured once (the second carving waits for it
// instead of pouring it too, and no job slot waits on a lock), and every case
// records the placement. With campaign.order = "grids" the cases run grid by
// grid in the file's order, the cheap grid first here.
TEST_F(Sweep, InsertedBedsShareOnePourAndGridsRunInTheirOrder) {
  const auto f = smoke("intruder.travel = 6", "intruder.travel = 6\nbed.placement = \"inserted\"");
  spit(f, std::regex_replace(slurp(f), std::regex("replicas = 1"), "replicas = 1\norder = \"grids\""));
  spit(f, std::regex_replace(slurp(f), std::regex(R"(velocities = \[1\.0, 2\.0\])"), "velocities = [2.0]"));
  // A second grid of the expensive velocity, after the cheap one.
  spit(f, std::regex_replace(slurp(f), std::regex(R"(\[analysis\])"),
                             "[[grid]]\nname = \"slow\"\nshapes = [\"S1\", \"S3\"]\nmu = [0.1]\nvelocities = [1.0]\n"
                             "depths = [4.0]\n\n[analysis]"));
  const auto r = sweep(f, "-j 2");
  ASSERT_EQ(r.code, 0) << r;
  expect_complete(out(), 4);
  std::size_t shared = 0, carved = 0, pours = 0;
  for (const auto& e : fs::directory_iterator(out() / "beds")) {
    const auto n = e.path().filename().string();
    if (e.path().extension() == ".ckpt") (n.rfind("bed-base-", 0) == 0 ? shared : carved)++;
    if (e.path().extension() == ".log") {
      const auto log = slurp(e.path());
      pours += log.find("with no intruder") != std::string::npos;
      EXPECT_THAT(log, HasSubstr("placed into the shared bed")) << e.path();
      EXPECT_THAT(log, Not(HasSubstr("waiting for the shared bed"))) << e.path();
    }
  }
  EXPECT_EQ(shared, 1u);
  EXPECT_EQ(carved, 2u);
  EXPECT_EQ(pours, 1u) << "the shared bed was poured more than once";
  for (const auto& e : fs::recursive_directory_iterator(out() / "cases")) {
    if (e.path().filename() == "summary.json") {
      EXPECT_EQ(nlohmann::json::parse(slurp(e.path())).at("bed_placement"), "inserted") << e.path();
    }
  }
  // Grid order: both v = 2 cases start before the second v = 1 case (by cost alone both v = 1
  // cases would go first). One v = 1 case may overtake: a slot runs it rather than idle while
  // the other carves the second v = 2 bed.
  Db d(db());
  EXPECT_LE(d.real("SELECT max(started) FROM cases WHERE velocity = 2"),
            d.real("SELECT max(started) FROM cases WHERE velocity = 1"))
      << r;
  EXPECT_LE(d.real("SELECT min(started) FROM cases WHERE velocity = 2"),
            d.real("SELECT min(started) FROM cases WHERE velocity = 1"))
      << r;
}

// A campaign that shares cases with a finished one (campaign.reuse) takes
// them, runs only the rest, and records where each came from. The run name
// and the bed cache differ between the two, as they do between any two
// campaigns; nothing else may.
TEST_F(Sweep, IdenticalFinishedCasesOfAnotherCampaignAreTakenNotRun) {
  ASSERT_EQ(sweep(smoke()).code, 0);
  // As if the first campaign ran before bed.settle_window existed: its default is the same physics.
  for (const auto& e : fs::recursive_directory_iterator(out() / "cases"))
    if (e.path().filename() == "case.toml") {
      const std::string t = slurp(e.path());
      ASSERT_THAT(t, HasSubstr("settle_window = 0.0\n"));
      spit(e.path(), std::regex_replace(t, std::regex("settle_window = 0\\.0\n"), ""));
    }
  std::string text = slurp(dir / "smoke.toml");
  text = std::regex_replace(text, std::regex(R"(name = "smoke")"), "name = \"more\"");
  text = std::regex_replace(text, std::regex(R"(\noutput = "out")"), "\noutput = \"out2\"\nreuse = [\"out/campaign.sqlite\"]");
  text = std::regex_replace(text, std::regex(R"(velocities = \[1\.0, 2\.0\])"), "velocities = [1.0, 2.0, 3.0]");
  const fs::path more = dir / "more.toml";
  spit(more, text);

  const auto est = sweep(more, "--estimate");
  ASSERT_EQ(est.code, 0) << est;
  EXPECT_THAT(est.output, HasSubstr("6 cases (2 left)")) << est;
  const auto r = sweep(more);
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_THAT(r.output, HasSubstr("more: 4 cases taken from identical finished cases of " + db().string())) << r;
  const fs::path out2 = dir / "out2";
  Db a(db()), b(out2 / "campaign.sqlite");
  EXPECT_EQ(b.count("SELECT count(*) FROM cases WHERE status = 'done'"), 6);
  EXPECT_EQ(b.count("SELECT count(*) FROM cases WHERE attempts = 0 AND velocity < 3"), 4) << "taken, not run";
  EXPECT_EQ(b.count("SELECT count(*) FROM cases WHERE attempts = 1 AND velocity = 3"), 2) << "the new velocity ran";
  EXPECT_EQ(b.count("SELECT count(*) FROM events WHERE event = 'reused' AND detail LIKE '%out/campaign.sqlite%'"), 4);
  for (const auto& row : a.rows("SELECT dir, summary, F_D FROM cases")) {
    EXPECT_EQ(b.text("SELECT summary FROM cases WHERE dir = '" + row.at("dir") + "'"), row.at("summary")) << row.at("dir");
    EXPECT_EQ(slurp(out2 / row.at("dir") / "summary.json"), row.at("summary")) << row.at("dir");
  }
  EXPECT_EQ(b.count("SELECT count(*) FROM results WHERE F_D IS NOT NULL"), 6);

  // A database that is not there is refused before anything is written.
  spit(more, std::regex_replace(text, std::regex(R"(out/campaign\.sqlite)"), "nowhere/campaign.sqlite"));
  fs::remove_all(out2);
  const auto missing = sweep(more);
  EXPECT_EQ(missing.code, 1) << missing;
  EXPECT_THAT(missing.output, HasSubstr("campaign.reuse: '" + (dir / "nowhere" / "campaign.sqlite").string() +
                                        "': no such campaign database"))
      << missing;
  EXPECT_FALSE(fs::exists(out2));
}

// --rerun-unsteady wants a new run of each case without a steady state; an
// unsteady copy from another campaign is not taken for it.
TEST_F(Sweep, RerunUnsteadyTakesNoUnsteadyCaseFromAnotherCampaign) {
  ASSERT_EQ(sweep(smoke()).code, 0);
  {  // S1 at v = 1 unsteady, the other three steady (the smoke's tiny runs may be either)
    sqlite3* w = nullptr;
    ASSERT_EQ(sqlite3_open(db().c_str(), &w), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(w,
                           "UPDATE cases SET summary = json_set(summary, '$.steady_state.reached', "
                           "json(CASE WHEN shape = 'S1' AND velocity = 1 THEN 'false' ELSE 'true' END))",
                           nullptr, nullptr, nullptr),
              SQLITE_OK)
        << sqlite3_errmsg(w);
    sqlite3_close(w);
  }
  std::string text = slurp(dir / "smoke.toml");
  text = std::regex_replace(text, std::regex(R"(name = "smoke")"), "name = \"more\"");
  text = std::regex_replace(text, std::regex(R"(\noutput = "out")"), "\noutput = \"out2\"\nreuse = [\"out/campaign.sqlite\"]");
  const fs::path more = dir / "more.toml";
  spit(more, text);
  const auto r = sweep(more, "--rerun-unsteady");
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_THAT(r.output, HasSubstr("3 cases taken")) << r;
  Db b(dir / "out2" / "campaign.sqlite");
  EXPECT_EQ(b.count("SELECT attempts FROM cases WHERE shape = 'S1' AND velocity = 1"), 1) << "it ran";
  EXPECT_EQ(b.count("SELECT count(*) FROM cases WHERE attempts = 0"), 3);
}

// A change to anything but the run's name and the bed cache is another case.
TEST(Reuse, OnlyTheRunNameAndTheBedCacheAreNotPhysics) {
  const std::string a = "# a comment\n[run]\nname = \"a\"\nseed = 1\n\n[bed]\ncache = \"/x\"\nwidth = 20.0\n";
  const std::string b = "[run]\nname = \"b\"\nseed = 1\n[bed]\ncache = \"/y\"\nwidth = 20.0\n";
  EXPECT_EQ(campaign::physics_of(a), campaign::physics_of(b));
  EXPECT_NE(campaign::physics_of(a), campaign::physics_of(std::regex_replace(b, std::regex("seed = 1"), "seed = 2")));
  EXPECT_NE(campaign::physics_of(a), campaign::physics_of(std::regex_replace(b, std::regex("width = 20.0"), "width = 21.0")));
  // A key named like an ignored one in another section still counts.
  EXPECT_NE(campaign::physics_of(a + "[intruder]\nname = \"x\"\n"), campaign::physics_of(a + "[intruder]\nname = \"y\"\n"));
}

// Polls the database until a case is running (its child started), or gives up.
bool wait_for_running(const fs::path& db, pid_t sweep, double timeout) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout) {
    if (::waitpid(sweep, nullptr, WNOHANG) == sweep) return false;  // ended already
    if (fs::exists(db)) {
      Db d(db);
      if (d.ok() && d.count("SELECT count(*) FROM sqlite_master WHERE name = 'cases'") == 1)
        for (const auto& r : d.rows("SELECT dir FROM cases WHERE status = 'running'"))
          if (fs::exists(db.parent_path() / (r.at("dir") + ".partial") / "run.log")) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// Starts `dragdem sweep FILE -q` as the leader of its own process group.
pid_t start_sweep(const fs::path& file, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    std::FILE* out = std::freopen(log.c_str(), "w", stdout);
    if (!out || ::dup2(::fileno(stdout), 2) < 0) ::_exit(99);
    ::execl(kCli.c_str(), kCli.c_str(), "sweep", file.c_str(), "-q", static_cast<char*>(nullptr));
    ::_exit(98);
  }
  if (pid > 0) ::setpgid(pid, pid);  // no race with the child's own call
  return pid;
}

// True once no live process (zombies do not count: an init that is slow to
// reap them is not the sweep's fault) is left in the process group.
bool group_alive(pid_t pgid) {
  if (::kill(-pgid, 0) != 0 && errno == ESRCH) return false;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string stat = slurp(e.path() / "stat");
    const auto close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream in(stat.substr(close + 1));
    char state = 0;
    long ppid = 0, pgrp = 0;
    if (in >> state >> ppid >> pgrp && pgrp == pgid && state != 'Z' && state != 'X') return true;
  }
  return false;
}

bool group_gone(pid_t pgid, double timeout) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout) {
    if (!group_alive(pgid)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

TEST_F(Sweep, KilledWithSigkillMidCaseResumesWithEveryCaseDoneExactlyOnce) {
  const auto f = smoke();
  const pid_t pid = start_sweep(f, dir / "first.log");
  ASSERT_GT(pid, 0);
  const bool mid_case = wait_for_running(db(), pid, 120);
  if (mid_case) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  // kill -9 the sweep and every child in its process group at once.
  ::kill(-pid, SIGKILL);
  int st = 0;
  ASSERT_EQ(::waitpid(pid, &st, 0), pid);
  ASSERT_TRUE(mid_case) << "no case was running before the sweep ended:\n" << slurp(dir / "first.log");
  ASSERT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL);
  EXPECT_TRUE(group_gone(pid, 10)) << "a child of the killed sweep is still running";

  // The state the kill left: a case 'running', its half-written .partial directory.
  std::set<std::string> killed;
  {
    Db d(db());
    for (const auto& r : d.rows("SELECT dir FROM cases WHERE status = 'running'")) killed.insert(r.at("dir"));
  }
  ASSERT_FALSE(killed.empty());
  for (const auto& k : killed) EXPECT_TRUE(fs::exists(out() / (k + ".partial"))) << k;

  const auto r = sweep(f);
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_THAT(r.output, HasSubstr("left running by a stopped sweep will run again"));
  expect_complete(out(), 4);
  Db d(db());
  for (const auto& row : d.rows("SELECT dir, attempts, id FROM cases")) {
    const bool was_killed = killed.count(row.at("dir")) > 0;
    EXPECT_EQ(row.at("attempts"), was_killed ? "2" : "1") << row.at("dir");
    EXPECT_EQ(d.count("SELECT count(*) FROM events WHERE event = 'reset' AND case_id = " + row.at("id")),
              was_killed ? 1 : 0);
  }
}

TEST_F(Sweep, InterruptedWithSigintStopsItsCasesAndResumes) {
  const auto f = smoke();
  const pid_t pid = start_sweep(f, dir / "first.log");
  ASSERT_GT(pid, 0);
  const bool mid_case = wait_for_running(db(), pid, 120);
  // SIGINT to the sweep alone: it must pass it on to its cases.
  ::kill(pid, SIGINT);
  int st = 0;
  ASSERT_EQ(::waitpid(pid, &st, 0), pid);
  ASSERT_TRUE(mid_case) << slurp(dir / "first.log");
  const std::string log = slurp(dir / "first.log");
  ASSERT_TRUE(WIFEXITED(st)) << log;
  EXPECT_EQ(WEXITSTATUS(st), 130) << log;
  EXPECT_THAT(log, HasSubstr("Run the same command again to resume"));
  EXPECT_TRUE(group_gone(pid, 10)) << "a case outlived the interrupted sweep";
  {
    Db d(db());
    EXPECT_EQ(d.count("SELECT count(*) FROM cases WHERE status = 'running'"), 0);
    EXPECT_GE(d.count("SELECT count(*) FROM events WHERE event = 'interrupted'"), 1);
    EXPECT_EQ(d.text("PRAGMA integrity_check"), "ok");
  }
  // An interrupted case keeps its .partial directory only with the
  // checkpoint its run wrote on the signal, and continues from it.
  int kept = 0;
  for (const auto& e : fs::recursive_directory_iterator(out()))
    if (e.path().extension() == ".partial") {
      ++kept;
      EXPECT_TRUE(fs::exists(e.path() / "checkpoint.ckpt")) << e.path();
    }
  const auto r = sweep(f, "-q");
  ASSERT_EQ(r.code, 0) << r;
  expect_complete(out(), 4);
  Db d(db());
  EXPECT_EQ(d.count("SELECT count(*) FROM events WHERE event = 'resumed'"), kept);
  for (const auto& e : fs::recursive_directory_iterator(out()))
    EXPECT_NE(e.path().extension(), ".partial") << e.path();
}

// A case interrupted after its run wrote a checkpoint continues from it on
// the next sweep (dragdem run --resume) and ends byte-identical to the same
// case run straight through.
TEST_F(Sweep, AnInterruptedCaseContinuesFromItsCheckpointAsIfNeverStopped) {
  const auto f = smoke("intruder.travel = 6", "intruder.travel = 6\noutput.checkpoint_steps = 2000");
  const pid_t pid = start_sweep(f, dir / "first.log");
  ASSERT_GT(pid, 0);
  bool checkpointed = false;
  for (int k = 0; k < 6000 && !checkpointed; ++k) {
    std::error_code ec;
    for (const auto& e : fs::recursive_directory_iterator(out(), ec))
      if (e.path().filename() == "checkpoint.ckpt" && e.path().parent_path().extension() == ".partial")
        checkpointed = true;
    if (!checkpointed) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid, SIGINT);
  int st = 0;
  ASSERT_EQ(::waitpid(pid, &st, 0), pid);
  ASSERT_TRUE(checkpointed) << slurp(dir / "first.log");
  // As if the case had been started by an older dragdem, which lacked a key
  // since added: the resolved configuration, not the text, decides.
  for (const auto& e : fs::recursive_directory_iterator(out()))
    if (e.path().filename() == "case.toml" && e.path().parent_path().extension() == ".partial") {
      const auto text = slurp(e.path());
      const auto at = text.find("allow_unsettled = false\n");
      ASSERT_NE(at, std::string::npos);
      spit(e.path(), text.substr(0, at) + text.substr(at + 24));
    }
  const auto r = sweep(f, "-q");
  ASSERT_EQ(r.code, 0) << r;
  expect_complete(out(), 4);
  Db d(db());
  const auto resumed = d.rows("SELECT c.dir AS dir FROM events e JOIN cases c ON c.id = e.case_id WHERE e.event = 'resumed'");
  ASSERT_GE(resumed.size(), 1u) << "no case continued from its checkpoint";
  const fs::path run = out() / resumed.front().at("dir");
  const fs::path straight = dir / "straight";
  const auto s = shell(quote(kCli.string()) + " run " + quote((run / "case.toml").string()) + " -o " +
                    quote(straight.string()) + " -q -j 1");
  ASSERT_EQ(s.code, 0) << s;
  EXPECT_EQ(slurp(run / "series.csv"), slurp(straight / "series.csv"));
  EXPECT_EQ(slurp(run / "profile_theta.csv"), slurp(straight / "profile_theta.csv"));
}

// The status line's "pour at t = ..." comes from the last line of the bed's log.
TEST(PourProgress, ReadsTheSettlingTimeFromTheBedsLogOnly) {
  EXPECT_EQ(campaign::pour_time_of("[prepare] settling: t = 85.5, kinetic energy per grain 2.1e-06 (target 1e-06)"),
            85.5);
  EXPECT_EQ(campaign::pour_time_of("[prepare] settling: t = 120, kinetic energy per grain 1e-05"), 120.0);
  EXPECT_EQ(campaign::pour_time_of("[prepare] pouring 63000 grains into a 300 d wide box"), std::nullopt);
  EXPECT_EQ(campaign::pour_time_of("(no log)"), std::nullopt);
  EXPECT_EQ(campaign::pour_time_of("dragdem: [prepare] settling: t = 3"), std::nullopt) << "only a line of its own";
}

// What the fake binary does at velocity = 2.
enum class AtTwo { Fail, Unsteady };

// A stand-in for the dragdem binary: `run` writes a summary whose drag is
// 10 + the case's seed; when the configuration says velocity = 2 it fails,
// or reports no steady state.
fs::path fake_program(const fs::path& dir, AtTwo at_two = AtTwo::Fail) {
  const fs::path p = dir / "fake-dragdem";
  const std::string two = at_two == AtTwo::Fail ? R"(echo "fake: boom at v = 2" >&2; exit 2)" : "reached=false";
  spit(p, R"(#!/bin/sh
[ "$1" = run ] || { echo "fake: only run" >&2; exit 1; }
cfg="$2"; out="$4"
seed=$(sed -n 's/^seed = //p' "$cfg")
reached=true
if grep -q '^velocity = 2.0$' "$cfg"; then )" + two + R"(; fi
mkdir -p "$out"
cat > "$out/summary.json" <<EOF
{"status": "ok", "depth": 3.5, "wall_seconds": 0.01,
 "steady_state": {"reached": $reached},
 "means": {"F_D": {"mean": 1$seed.0, "stderr": 0.1}, "F_L": {"mean": -1.0, "stderr": 0.5},
           "N": {"mean": 2.0, "stderr": 0.0}, "torque": {"mean": 0.0, "stderr": 0.0}}}
EOF
echo "fake: done"
)");
  fs::permissions(p, fs::perms::owner_all);
  return p;
}

// dir/c.toml: S3 at v = 1 and 2 with `replicas` replicas, run by the fake binary.
campaign::SweepOptions fake_sweep(const fs::path& dir, int replicas, AtTwo at_two) {
  spit(dir / "c.toml", "[campaign]\nname = \"fake\"\noutput = \"out\"\nreplicas = " + std::to_string(replicas) + R"(
[base]
run.seed = 1
bed.cache = ""
bed.width = 20
bed.grains = 250
intruder.length_x = 4
intruder.length_y = 4
[[grid]]
name = "v"
shapes = ["S3"]
mu = [0.1]
velocities = [1, 2]
depths = [4]
)");
  campaign::SweepOptions opt;
  opt.jobs = 2;
  opt.quiet = true;
  opt.program = fake_program(dir, at_two);
  return opt;
}

TEST_F(Sweep, FailedCasesAreRecordedWithTheirLogAndRetried) {
  const auto opt = fake_sweep(dir, 2, AtTwo::Fail);
  EXPECT_EQ(campaign::run_sweep(dir / "c.toml", opt), 2) << "a failed case makes the sweep's exit code non-zero";
  {
    Db d(db());
    EXPECT_EQ(d.count("SELECT count(*) FROM cases WHERE status = 'done'"), 2);
    EXPECT_EQ(d.count("SELECT count(*) FROM cases WHERE status = 'failed'"), 2);
    for (const auto& r : d.rows("SELECT dir, error FROM cases WHERE status = 'failed'")) {
      EXPECT_THAT(r.at("error"), HasSubstr("exit code 2"));
      EXPECT_THAT(r.at("error"), HasSubstr("fake: boom at v = 2"));
      EXPECT_TRUE(fs::exists(out() / (r.at("dir") + ".failed") / "run.log"));
      EXPECT_FALSE(fs::exists(out() / (r.at("dir") + ".partial")));
    }
    // Two replicas (seeds 1 and 2: drag 11 and 12) make one mean.
    auto res = d.rows("SELECT * FROM results WHERE velocity = 1.0");
    ASSERT_EQ(res.size(), 1u);
    EXPECT_EQ(res[0].at("replicas"), "2");
    EXPECT_EQ(res[0].at("replicas_done"), "2");
    EXPECT_DOUBLE_EQ(std::stod(res[0].at("F_D")), 11.5);
    EXPECT_DOUBLE_EQ(std::stod(res[0].at("F_D_err")), 0.5);
    EXPECT_DOUBLE_EQ(std::stod(res[0].at("depth_achieved")), 3.5);
  }
  // A new start retries the failed cases only.
  EXPECT_EQ(campaign::run_sweep(dir / "c.toml", opt), 2);
  Db d(db());
  EXPECT_EQ(d.count("SELECT count(*) FROM cases WHERE status = 'failed' AND attempts = 2"), 2);
  EXPECT_EQ(d.count("SELECT count(*) FROM cases WHERE status = 'done' AND attempts = 1"), 2);
  EXPECT_EQ(d.count("SELECT count(*) FROM cases WHERE status = 'running'"), 0);
}

// Issue 34, defect 5: a case that another process runs now (a Slurm task,
// or a sweep on another machine: the case's lock locks/<dir>.lock, or its run's
// run.lock in <dir>.partial, is held) is neither started nor cleared by a
// local sweep, which says so and exits 3 (kRunningElsewhere); once it is free
// the next sweep runs it. A Slurm task leaves such a case alone too.
TEST_F(Sweep, ACaseRunningElsewhereIsLeftAloneAndRunOnceItIsFree) {
  auto opt = fake_sweep(dir, 1, AtTwo::Fail);
  ASSERT_EQ(campaign::run_sweep(dir / "c.toml", opt), 2);  // v = 2 failed: the next sweep retries it
  const auto cp = campaign::load_campaign(dir / "c.toml");
  const auto& two = cp.cases[0].velocity == 2.0 ? cp.cases[0] : cp.cases[1];
  const fs::path partial = campaign::partial_dir_of(cp, two);
  fs::create_directories(partial);
  spit(partial / "marker", "the other process's files\n");
  opt.program = fake_program(dir, AtTwo::Unsteady);  // v = 2 would succeed now
  const auto attempts = [&] {
    return Db(db()).count("SELECT attempts FROM cases WHERE velocity = 2.0");
  };
  const auto sweep_leaves_it_alone = [&](const fs::path& lock_file) {
    std::optional<io::FileLock> held;
    held.emplace(lock_file, io::FileLock::Mode::Try, [] { return std::string("the test holds it"); });
    ::testing::internal::CaptureStderr();
    const int code = campaign::run_sweep(dir / "c.toml", opt);
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(code, campaign::kRunningElsewhere) << err;
    EXPECT_THAT(err, HasSubstr("1 case running elsewhere")) << err;
    EXPECT_EQ(attempts(), 1) << "started again while another process runs it";
    EXPECT_EQ(slurp(partial / "marker"), "the other process's files\n") << lock_file;
    EXPECT_TRUE(fs::exists(out() / (two.dir + ".failed"))) << "a directory of the case was cleared";
    EXPECT_EQ(Db(db()).text("SELECT status FROM cases WHERE velocity = 2.0"), "pending");
    // A Slurm task given the case leaves it alone too, its result file unwritten.
    EXPECT_EQ(campaign::run_slurm_task(cp, two.dir, 1, opt.program), campaign::kTaskInterrupted);
    EXPECT_FALSE(fs::exists(campaign::result_file(cp, two)));
    EXPECT_EQ(slurp(partial / "marker"), "the other process's files\n");
  };
  sweep_leaves_it_alone(partial / "run.lock");                // a run there (an older task's)
  sweep_leaves_it_alone(campaign::case_lock_file(cp, two));  // the case claimed by a task
  ASSERT_EQ(campaign::run_sweep(dir / "c.toml", opt), 0);    // free now: it runs
  EXPECT_EQ(attempts(), 2);
  EXPECT_EQ(Db(db()).count("SELECT count(*) FROM cases WHERE status = 'done'"), 2);
  EXPECT_FALSE(fs::exists(partial));
}

// Issue 34, defect 21: the database deleted or emptied after its cases
// finished. Their directories are the record: --status shows them done and a
// sweep records them (event 'adopted') instead of running them over their
// results; a finished directory that is not its case's is refused, named,
// and left as it is.
TEST_F(Sweep, FinishedCaseDirectoriesOutliveTheirDatabase) {
  const auto opt = fake_sweep(dir, 1, AtTwo::Unsteady);
  ASSERT_EQ(campaign::run_sweep(dir / "c.toml", opt), 0);
  const auto cp = campaign::load_campaign(dir / "c.toml");
  std::map<std::string, std::string> summaries;
  for (const auto& c : cp.cases) summaries[c.dir] = slurp(out() / c.dir / "summary.json");
  const auto lose_database = [&](bool emptied) {
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(db().string() + suffix);
    if (emptied) spit(db(), "");
  };
  for (const bool emptied : {false, true}) {
    lose_database(emptied);
    const auto status = sweep(dir / "c.toml", "--status");
    EXPECT_EQ(status.code, 0) << status;
    EXPECT_THAT(status.output, HasSubstr("2 cases: 2 done, 0 running, 0 queued, 0 pending")) << status;
    lose_database(emptied);
    EXPECT_EQ(campaign::run_sweep(dir / "c.toml", opt), 0);
    Db d(db());
    EXPECT_EQ(d.count("SELECT count(*) FROM cases WHERE status = 'done' AND attempts = 0"), 2) << "a case ran again";
    EXPECT_EQ(d.count("SELECT count(*) FROM events WHERE event = 'adopted'"), 2);
    EXPECT_EQ(d.count("SELECT count(*) FROM results WHERE replicas_done = 1"), 2);
    for (const auto& c : cp.cases) EXPECT_EQ(slurp(out() / c.dir / "summary.json"), summaries[c.dir]) << c.dir;
  }
  // A finished directory whose case.toml is another case's (or missing) is never run over.
  const fs::path one = out() / cp.cases[0].dir;
  spit(one / "case.toml", std::regex_replace(slurp(one / "case.toml"), std::regex("\nseed = 1\n"), "\nseed = 7\n"));
  for (const bool missing : {false, true}) {
    if (missing) fs::remove(one / "case.toml");
    lose_database(false);
    std::string message;
    try {
      campaign::run_sweep(dir / "c.toml", opt);
    } catch (const Error& e) {
      message = e.what();
    }
    EXPECT_THAT(message, HasSubstr(one.string() + " holds a finished run (summary.json)"));
    EXPECT_THAT(message, HasSubstr(missing ? "it has no case.toml" : "run.seed = 7 there, 1 in the campaign"));
    EXPECT_THAT(message, HasSubstr("Move the directory elsewhere"));
    EXPECT_EQ(slurp(one / "summary.json"), summaries[cp.cases[0].dir]);
  }
}

// After a change to the steady-state rule: --rerun-unsteady runs again the
// done cases without a steady state, and only those, keeping the old summary
// in the events table.
TEST_F(Sweep, RerunUnsteadyRunsOnlyTheCasesWithoutASteadyStateAgain) {
  auto opt = fake_sweep(dir, 1, AtTwo::Unsteady);
  ASSERT_EQ(campaign::run_sweep(dir / "c.toml", opt), 0);
  EXPECT_EQ(Db(db()).count("SELECT count(*) FROM cases WHERE status = 'done' AND steady = 0"), 1);
  ASSERT_EQ(campaign::run_sweep(dir / "c.toml", opt), 0);
  EXPECT_EQ(Db(db()).count("SELECT max(attempts) FROM cases"), 1) << "a plain sweep reruns nothing";

  opt.rerun_unsteady = true;
  ASSERT_EQ(campaign::run_sweep(dir / "c.toml", opt), 0);
  Db d(db());
  EXPECT_EQ(d.count("SELECT count(*) FROM cases WHERE status = 'done'"), 2);
  EXPECT_EQ(d.count("SELECT attempts FROM cases WHERE velocity = 2.0"), 2);
  EXPECT_EQ(d.count("SELECT attempts FROM cases WHERE velocity = 1.0"), 1);
  const auto rerun = d.rows("SELECT c.velocity AS v, e.detail AS detail FROM events e JOIN cases c ON c.id = e.case_id "
                            "WHERE e.event = 'rerun'");
  ASSERT_EQ(rerun.size(), 1u);
  EXPECT_DOUBLE_EQ(std::stod(rerun[0].at("v")), 2.0);
  EXPECT_THAT(rerun[0].at("detail"), HasSubstr("\"reached\": false"));
  EXPECT_EQ(d.count("SELECT replicas_done FROM results WHERE velocity = 2.0"), 1);
  EXPECT_TRUE(fs::exists(out() / d.text("SELECT dir FROM cases WHERE velocity = 2.0") / "summary.json"));
}

// Issue 34: listing its own database said "no such campaign database" until
// its first sweep had made it; before and after, it is named for what it is.
TEST_F(Sweep, ReuseListingTheCampaignsOwnDatabaseIsNamedAsSuch) {
  const auto opt = fake_sweep(dir, 1, AtTwo::Unsteady);
  spit(dir / "own.toml", std::regex_replace(slurp(dir / "c.toml"), std::regex("replicas = 1"),
                                            "replicas = 1\nreuse = [\"out/../out/campaign.sqlite\"]"));
  for (int pass = 0; pass < 2; ++pass) {
    std::string message;
    try {
      (void)campaign::find_reusable(campaign::load_campaign(dir / "own.toml"));
    } catch (const Error& e) {
      message = e.what();
    }
    EXPECT_THAT(message, HasSubstr("campaign.sqlite' is this campaign's own database"))
        << "pass " << pass;
    ASSERT_EQ(campaign::run_sweep(dir / "c.toml", opt), 0);  // the database exists for the second pass
  }
}

// Also: a sweep killed alone (kill -9 of its pid, not of its group) takes its
// running cases with it, so they cannot race the next sweep.
TEST_F(Sweep, ASecondSweepIsRefusedWhileTheFirstRunsAndKillingTheFirstKillsItsCases) {
  spit(dir / "c.toml", R"([campaign]
name = "slow"
output = "out"
[base]
bed.cache = ""
[[grid]]
name = "v"
shapes = ["S3"]
mu = [0.1]
velocities = [1]
depths = [4]
)");
  const fs::path slow = dir / "slow-dragdem";
  spit(slow, "#!/bin/sh\nexec sleep 30\n");
  fs::permissions(slow, fs::perms::owner_all);
  campaign::SweepOptions opt;
  opt.quiet = true;
  opt.program = slow;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    ::_exit(campaign::run_sweep(dir / "c.toml", opt));
  }
  ASSERT_GT(pid, 0);
  ::setpgid(pid, pid);
  const bool running = wait_for_running(db(), pid, 30);
  std::string message;
  if (running) {
    try {
      campaign::run_sweep(dir / "c.toml", opt);
    } catch (const Error& e) {
      message = e.what();
    }
  }
  ::kill(pid, SIGKILL);  // the sweep only
  ::waitpid(pid, nullptr, 0);
  const bool gone = group_gone(pid, 10);
  if (!gone) ::kill(-pid, SIGKILL);
  ASSERT_TRUE(running);
  EXPECT_THAT(message, HasSubstr("another `dragdem sweep` is running this campaign"));
  EXPECT_TRUE(gone) << "the case outlived its sweep";
  Db d(db());
  EXPECT_EQ(d.count("SELECT count(*) FROM cases WHERE status = 'running'"), 1);  // until the next start resets it
}

}  // namespace

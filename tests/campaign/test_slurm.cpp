// The Slurm side of campaigns without a Slurm: the job-array scripts
// (`dragdem sweep --slurm`: a time limit per case from the cost model, one
// task per case to submit, each bed once, each missing shared bed of
// inserted beds once in an array of its own before them, --dry-run writes
// and submits nothing), `dragdem prepare --shared`, the choice of what to
// submit again, and the merge of the tasks' result files into the database
// (each once, idempotent). The real Slurm is exercised by tools/slurm-test
// (ctest: Tools.SlurmTest).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <filesystem>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "../support/command.hpp"
#include "../support/temp_dir.hpp"
#include "../support/text.hpp"
#include "../support/tiny_config.hpp"
#include "campaign/campaign.hpp"
#include "campaign/database.hpp"
#include "campaign/estimate.hpp"
#include "campaign/records.hpp"
#include "campaign/slurm.hpp"
#include "campaign/slurm_script.hpp"
#include "campaign/slurm_task.hpp"
#include "campaign/sweep.hpp"
#include "core/error.hpp"
#include "fmt/format.h"
#include "io/atomic_file.hpp"

namespace fs = std::filesystem;
using namespace dragdem;
using namespace dragdem::campaign;
using dragdem::testing::quote;
using dragdem::testing::slurp;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

const fs::path kCli = DRAGDEM_CLI;
const fs::path kExamples = DRAGDEM_EXAMPLES;

class Slurm : public ::testing::Test {
 protected:
  void SetUp() override { dir = dragdem::testing::make_temp_dir("slurm"); }
  void TearDown() override { dragdem::testing::finish_temp_dir(dir, HasFailure()); }
  // examples/smoke.toml with its output in this test's directory.
  fs::path smoke_file() {
    std::string text = slurp(kExamples / "smoke.toml");
    text = std::regex_replace(text, std::regex(R"(\noutput = "[^"]*")"), "\noutput = \"out\"");
    const fs::path f = dir / "smoke.toml";
    io::write_file_atomically(f, text);
    return f;
  }
  Campaign smoke() { return load_campaign(smoke_file()); }
  // The smoke campaign with bed.placement = "inserted" and frictions `mu`
  // (a shared bed each); `base_extra` goes under [base].
  fs::path inserted_file(const std::string& mu, const std::string& base_extra = "") {
    std::string text = slurp(smoke_file());
    text = std::regex_replace(text, std::regex(R"(\nmu = \[[^\]]*\])"), "\nmu = " + mu);
    text = std::regex_replace(text, std::regex("\nintruder.travel = 6"),
                              "\nintruder.travel = 6\nbed.placement = \"inserted\"\n" + base_extra);
    const fs::path f = dir / "inserted.toml";
    io::write_file_atomically(f, text);
    return f;
  }
  fs::path dir;
};

std::vector<std::size_t> all_cases(const Campaign& cp) {
  std::vector<std::size_t> all(cp.cases.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  return all;
}

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(SlurmTime, ParsesSlurmsFormatsAndRefusesOthersNamingTheOption) {
  EXPECT_EQ(parse_slurm_time("30", "--time"), 1800);
  EXPECT_EQ(parse_slurm_time("5:30", "--time"), 330);
  EXPECT_EQ(parse_slurm_time("01:00:00", "--time"), 3600);
  EXPECT_EQ(parse_slurm_time("2-00", "--time"), 2 * 86400);
  EXPECT_EQ(parse_slurm_time("1-02:03:04", "--time"), 86400 + 7384);
  EXPECT_EQ(format_slurm_time(3600), "01:00:00");
  EXPECT_EQ(format_slurm_time(86400 + 7384), "1-02:03:04");
  // Issue 34, defect 16: the last two wrapped to 10:59:44 and said "stol".
  for (const char* bad : {"", "abc", "1h", "0", "-5", "1:2:3:4", "5124095576030442:00:00", "99999999999999999999",
                          "1--2", ":5", "5:", "366-00"}) {
    try {
      parse_slurm_time(bad, "--time");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("--time")) << bad;
    }
  }
}

// Issue 34, defect 3: every value that reaches a script. A newline, a
// space or a quote in an #SBATCH value is refused naming its option (before
// the database or any script is written); the paths that are quoted keep a
// quote harmless and refuse only control characters.
TEST_F(Slurm, NoValueCanEndALineOrAQuoteOfTheScript) {
  const auto cp = smoke();
  std::vector<std::size_t> all(cp.cases.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  const std::vector<std::string> bad = {"long\ntouch /tmp/PWNED", "a b", "it's", "x\"y", "back`tick`", "tab\tx",
                                        "cr\rx", "back\\slash", std::string("nul\0x", 5)};
  struct Field {
    const char* option;
    std::string SlurmOptions::*member;
  };
  for (const Field f : {Field{"--partition", &SlurmOptions::partition}, Field{"--account", &SlurmOptions::account},
                        Field{"--extra", &SlurmOptions::extra}}) {
    for (const auto& value : bad) {
      if (std::string(f.option) == "--extra" && value == "a b") continue;  // words of --extra are spaced
      SCOPED_TRACE(std::string(f.option) + " " + value);
      SlurmOptions o;
      o.program = kCli;
      o.dry_run = true;
      o.*(f.member) = value;
      try {
        plan_slurm(cp, all, o, dir / "scripts", "stamp");
        ADD_FAILURE() << "accepted";
      } catch (const Error& e) {
        EXPECT_THAT(e.what(), HasSubstr(f.option));
      }
      EXPECT_THROW(submit_slurm(smoke_file(), o), Error);
      EXPECT_FALSE(fs::exists(dir / "out")) << "something was written before the refusal";
    }
  }
  // A campaign name that would end the #SBATCH --job-name line.
  Campaign named = cp;
  named.name = "smoke\n#SBATCH --uid=0";
  SlurmOptions o;
  o.program = kCli;
  EXPECT_THROW(plan_slurm(named, all, o, dir / "scripts", "stamp"), Error);
  // Quoted values: a quote in the program's path stays inside its quotes.
  o.program = "/opt/it's here/dragdem";
  o.partition = "long";
  o.extra = "--qos=long --mem 4G";
  const auto plan = plan_slurm(cp, all, o, dir / "scripts", "stamp");
  ASSERT_FALSE(plan.cases.empty());
  EXPECT_THAT(plan.cases[0].text, HasSubstr("DRAGDEM='/opt/it'\\''s here/dragdem'\n"));
  for (const auto& line : {"#SBATCH --partition=long\n", "#SBATCH --qos=long\n", "#SBATCH --mem 4G\n"})
    EXPECT_THAT(plan.cases[0].text, HasSubstr(line));
  o.program = "/opt/new\nline/dragdem";
  EXPECT_THROW(plan_slurm(cp, all, o, dir / "scripts", "stamp"), Error);
}

TEST_F(Slurm, TimeLimitsComeFromTheCostModelWithTheMarginAndAreCapped) {
  const auto cp = smoke();
  SlurmOptions opt;
  const auto& c = cp.cases.front();
  ASSERT_GT(c.cost, 0);
  // A smoke case is seconds: the first step of the ladder.
  EXPECT_EQ(case_time_limit(c, opt, 1), 600);
  // At a speed that makes it 2 hours on one thread: 2 h x 1.5 + start-up, up the ladder to 4 h.
  opt.ns_per_grain_step = 2 * 3600 / (c.cost * 1e-9);
  EXPECT_NEAR(case_seconds(c, opt.ns_per_grain_step, 1), 7200, 1e-6);
  EXPECT_EQ(case_time_limit(c, opt, 1), 4 * 3600);
  EXPECT_EQ(case_time_limit(c, opt, 2), 2 * 3600);  // 1 h on 2 threads: 1.5 h + start-up -> 2 h
  opt.time = "45";                                   // capped at --time; the rest by requeueing
  EXPECT_EQ(case_time_limit(c, opt, 1), 45 * 60);
}

TEST_F(Slurm, OneTaskPerCaseToSubmitEachMissingBedOnceAndTheWarningSignal) {
  const auto cp = smoke();
  SlurmOptions opt;
  opt.program = "/opt/dragdem/bin/dragdem";
  opt.partition = "short";
  opt.extra = "--qos=long --mem 4G";
  const std::vector<std::size_t> some = {0, 1, 3};
  const auto plan = plan_slurm(cp, some, opt, dir / "slurm", "T");
  ASSERT_TRUE(plan.beds.has_value());
  std::set<std::string> beds;
  for (std::size_t i : some) beds.insert(cp.cases[i].bed_file);
  EXPECT_EQ(plan.beds->items.size(), beds.size());
  EXPECT_THAT(plan.beds->text, HasSubstr(fmt::format("#SBATCH --array=0-{}\n", beds.size() - 1)));
  EXPECT_THAT(plan.beds->text, HasSubstr("prepare \"$ITEM\""));
  EXPECT_THAT(plan.beds->text, HasSubstr("--set output.progress_every=30")) << "a bed's log says how far its pour is";
  std::size_t tasks = 0;
  for (const auto& j : plan.cases) {
    tasks += j.items.size();
    EXPECT_THAT(j.text, HasSubstr(fmt::format("#SBATCH --array=0-{}\n", j.items.size() - 1)));
    EXPECT_THAT(j.text, HasSubstr(fmt::format("#SBATCH --time={}\n", format_slurm_time(j.time_limit))));
    EXPECT_THAT(j.text, HasSubstr(fmt::format("#SBATCH --signal=B:USR1@{}\n", j.warn)));
    EXPECT_THAT(j.text, HasSubstr("#SBATCH --requeue\n"));
    EXPECT_THAT(j.text, HasSubstr("#SBATCH --partition=short\n"));
    EXPECT_THAT(j.text, HasSubstr("#SBATCH --qos=long\n#SBATCH --mem 4G\n"));
    EXPECT_THAT(j.text, HasSubstr("DRAGDEM='/opt/dragdem/bin/dragdem'"));
    EXPECT_THAT(j.text, HasSubstr("scontrol requeue"));
    EXPECT_LT(j.warn, j.time_limit);
    for (std::size_t k = 0; k < j.items.size(); ++k) EXPECT_EQ(count_of(j.text, "'" + j.items[k] + "'"), 1);
  }
  EXPECT_EQ(tasks, some.size());
  EXPECT_EQ(count_of(plan.cases.front().text, cp.cases[2].dir), 0);  // not asked for
}

struct Output {
  int code = -1;
  std::string text;
};

Output run_shell(const std::string& cmd) {
  Output o;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return o;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) o.text.append(buf, n);
  const int st = ::pclose(p);
  o.code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return o;
}

TEST_F(Slurm, ATaskWhoseBedIsMissingIsRecordedFailedWithoutRunning) {
  const auto f = smoke_file();
  const auto cp = load_campaign(f);
  const auto& c = cp.cases.front();
  const auto r = run_shell(fmt::format("{} sweep {} --run-case {}", quote(kCli.string()), quote(f.string()), c.dir));
  EXPECT_EQ(r.code, 1) << r.text;
  const auto res = read_result(result_file(cp, c));
  ASSERT_TRUE(res.has_value());
  EXPECT_EQ(res->outcome, TaskOutcome::Failed);
  EXPECT_THAT(res->error, HasSubstr("was not prepared"));
  EXPECT_FALSE(fs::exists(cp.output / (c.dir + ".partial")));
  const auto col = run_shell(fmt::format("{} sweep {} --collect", quote(kCli.string()), quote(f.string())));
  EXPECT_EQ(col.code, 0) << col.text;
  EXPECT_THAT(col.text, HasSubstr("collected 0 done and 1 failed case"));
  Database db(cp.database(), false);
  EXPECT_EQ(read_rows(db).at(c.dir).status, "failed");
}

TEST_F(Slurm, ATaskOfAnUnknownCaseIsRefusedNamingTheOption) {
  const auto f = smoke_file();
  const auto r = run_shell(fmt::format("{} sweep {} --run-case cases/velocity/nope", quote(kCli.string()), quote(f.string())));
  EXPECT_EQ(r.code, 1) << r.text;
  EXPECT_THAT(r.text, HasSubstr("--run-case cases/velocity/nope: the campaign has no such case directory"));
}

TEST_F(Slurm, SlurmOptionsWithoutSlurmAreRefused) {
  const auto f = smoke_file();
  const auto r = run_shell(fmt::format("{} sweep {} --partition short", quote(kCli.string()), quote(f.string())));
  EXPECT_EQ(r.code, 1) << r.text;
  EXPECT_THAT(r.text, HasSubstr("go with --slurm"));
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST_F(Slurm, MoreCasesThanOneArrayMayHoldBecomeSeveralArrays) {
  std::string text = slurp(smoke_file());
  std::string v = "velocities = [";
  for (int k = 1; k <= 150; ++k) v += fmt::format("{}{}", k == 1 ? "" : ", ", 0.5 + 0.01 * k);
  text = std::regex_replace(text, std::regex(R"(velocities = \[[^\]]*\])"), v + "]");
  text = std::regex_replace(text, std::regex(R"(shapes = \[[^\]]*\])"), R"(shapes = ["S1", "S2", "S3", "S4", "S5", "S6", "S7"])");
  io::write_file_atomically(dir / "many.toml", text);
  const auto cp = load_campaign(dir / "many.toml");
  ASSERT_EQ(cp.cases.size(), 1050u);
  std::vector<std::size_t> all(cp.cases.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  const auto plan = plan_slurm(cp, all, SlurmOptions{}, dir / "slurm", "T");
  ASSERT_EQ(plan.cases.size(), 2u);  // every smoke-sized case has the 10-minute limit
  EXPECT_EQ(plan.cases[0].items.size(), 1000u);
  EXPECT_EQ(plan.cases[1].items.size(), 50u);
  EXPECT_THAT(plan.cases[1].text, HasSubstr("#SBATCH --array=0-49\n"));
  EXPECT_NE(plan.cases[0].script, plan.cases[1].script);
}

TEST_F(Slurm, DryRunWritesTheScriptsAndSubmitsNothing) {
  const auto f = smoke_file();
  // A stand-in sbatch and squeue on the PATH that record being called.
  const fs::path bin = dir / "bin";
  fs::create_directories(bin);
  for (const char* tool : {"sbatch", "squeue"}) {
    io::write_file_atomically(bin / tool, fmt::format("#!/bin/sh\necho {} >> {}\necho 99\n", tool, (dir / "called").string()));
    fs::permissions(bin / tool, fs::perms::owner_all);
  }
  const std::string cmd = fmt::format("PATH={}:$PATH {} sweep {} --slurm --dry-run 2>&1", quote(bin.string()),
                                      quote(kCli.string()), quote(f.string()));
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int st = ::pclose(p);
  ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << out;
  EXPECT_THAT(out, HasSubstr("--dry-run: 4 cases in 2 scripts written, nothing submitted"));
  EXPECT_FALSE(fs::exists(dir / "called") && slurp(dir / "called").find("sbatch") != std::string::npos)
      << slurp(dir / "called");
  int scripts = 0;
  for (const auto& e : fs::directory_iterator(dir / "out" / "slurm"))
    if (e.path().extension() == ".sh") ++scripts;
  EXPECT_EQ(scripts, 2);
  EXPECT_FALSE(fs::exists(dir / "out" / "slurm" / "jobs.tsv"));
  // Issue 34, defect 19: a dry run changes nothing, so the campaign can be edited after a look.
  EXPECT_FALSE(fs::exists(dir / "out" / "campaign.sqlite")) << "a dry run wrote the database";
  io::write_file_atomically(f, std::regex_replace(slurp(f), std::regex(R"(\nmu = \[[^\]]*\])"), "\nmu = [0.3]"));
  const auto again = ::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(again) && WEXITSTATUS(again) == 0);
  EXPECT_FALSE(fs::exists(dir / "out" / "campaign.sqlite"));
}

TEST_F(Slurm, SubmittingAgainTakesOnlyUnfinishedAndFailedCasesNotQueuedOnes) {
  auto cp = smoke();
  ASSERT_EQ(cp.cases.size(), 4u);
  std::map<std::string, Row> rows;
  const char* st[] = {"done", "failed", "pending", "pending"};
  for (std::size_t i = 0; i < 4; ++i) rows[cp.cases[i].dir] = Row{static_cast<std::int64_t>(i + 1), st[i], ""};
  const std::set<std::string> active = {cp.cases[3].dir};  // still queued in Slurm
  EXPECT_EQ(cases_to_submit(cp, rows, active), (std::vector<std::size_t>{1, 2}));
  EXPECT_EQ(cases_to_submit(cp, rows, {}), (std::vector<std::size_t>{1, 2, 3}));
  cp.retry_failed = false;
  EXPECT_EQ(cases_to_submit(cp, rows, active), (std::vector<std::size_t>{2}));
}

// A stand-in for what a task leaves when its case is done.
void fake_done_case(const Campaign& cp, const Case& c, double f_d) {
  const fs::path d = cp.output / c.dir;
  fs::create_directories(d);
  io::write_file_atomically(
      d / "summary.json",
      fmt::format(R"({{"status": "ok", "depth": 4.1, "wall_seconds": 2.5, "steady_state": {{"reached": true}},
 "means": {{"F_D": {{"mean": {}, "stderr": 0.5}}, "F_L": {{"mean": 1, "stderr": 0.1}}, "N": {{"mean": 7, "stderr": 1}}}}}})",
                  f_d));
  TaskResult r;
  r.outcome = TaskOutcome::Done;
  r.dir = c.dir;
  r.job = "7_0";
  r.attempts = 2;
  r.started = 1000;
  r.finished = 1010;
  r.wall = 9.5;
  write_result(result_file(cp, c), r);
}

TEST_F(Slurm, CollectMergesEachResultFileOnceAndAgainChangesNothing) {
  const auto cp = smoke();
  fs::create_directories(cp.output);
  Database db(cp.database(), true);
  insert_cases(db, cp, {});
  fake_done_case(cp, cp.cases[0], 42.0);
  TaskResult failed;
  failed.outcome = TaskOutcome::Failed;
  failed.dir = cp.cases[1].dir;
  failed.job = "7_1";
  failed.finished = 2000;
  failed.error = "dragdem run: exit code 2; the intruder blew up";
  write_result(result_file(cp, cp.cases[1]), failed);
  TaskResult running;
  running.dir = cp.cases[2].dir;
  write_result(result_file(cp, cp.cases[2]), running);

  const auto n = collect_results(cp, db);
  EXPECT_EQ(n.done, 1);
  EXPECT_EQ(n.failed, 1);
  auto rows = read_rows(db);
  EXPECT_EQ(rows.at(cp.cases[0].dir).status, "done");
  EXPECT_EQ(rows.at(cp.cases[1].dir).status, "failed");
  EXPECT_EQ(rows.at(cp.cases[2].dir).status, "pending");  // a running task changes nothing
  EXPECT_EQ(rows.at(cp.cases[3].dir).status, "pending");
  EXPECT_EQ(db.scalar("SELECT count(*) FROM results WHERE replicas_done = 1"), 1);
  auto f = db.prepare("SELECT F_D, wall_seconds, attempts, started, finished FROM cases WHERE dir = ?");
  f.bind(1, cp.cases[0].dir);
  ASSERT_TRUE(f.step());
  EXPECT_EQ(f.real(0), 42.0);
  EXPECT_EQ(f.real(1), 9.5);
  EXPECT_EQ(f.integer(2), 2);
  EXPECT_EQ(f.real(3), 1000);
  EXPECT_EQ(f.real(4), 1010);
  const auto events = db.scalar("SELECT count(*) FROM events");

  const auto again = collect_results(cp, db);
  EXPECT_EQ(again.done, 0);
  EXPECT_EQ(again.failed, 0);
  EXPECT_EQ(db.scalar("SELECT count(*) FROM events"), events);
  auto check = db.prepare("PRAGMA integrity_check");
  ASSERT_TRUE(check.step());
  EXPECT_EQ(check.text(0), "ok");
}

// A local sweep after Slurm tasks: what they finished is recorded, not taken
// for a leftover directory and removed.
TEST_F(Slurm, ALocalSweepRecordsWhatSlurmTasksFinishedAndRunsOnlyTheRest) {
  const auto f = smoke_file();
  const auto cp = load_campaign(f);
  fs::create_directories(cp.output);
  {
    Database db(cp.database(), true);
    insert_cases(db, cp, {});
  }
  fake_done_case(cp, cp.cases[0], 42.0);
  SweepOptions opt;
  opt.quiet = true;
  opt.program = kCli;
  ASSERT_EQ(run_sweep(f, opt), 0);
  Database db(cp.database(), false);
  for (const auto& [case_dir, row] : read_rows(db)) EXPECT_EQ(row.status, "done") << case_dir;
  auto q = db.prepare("SELECT F_D, attempts FROM cases WHERE dir = ?");
  q.bind(1, cp.cases[0].dir);
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.real(0), 42.0);     // the task's summary, not a new run's
  EXPECT_EQ(q.integer(1), 2);     // the task's attempts: the local sweep never started it
  EXPECT_TRUE(fs::exists(cp.output / cp.cases[0].dir / "summary.json"));
}

TEST_F(Slurm, ResultFilesRoundTripAndAMalformedOneIsNamed) {
  const auto cp = smoke();
  const fs::path file = result_file(cp, cp.cases[0]);
  EXPECT_FALSE(read_result(file).has_value());
  TaskResult r;
  r.outcome = TaskOutcome::Interrupted;
  r.dir = cp.cases[0].dir;
  r.restarts = 3;
  r.checkpoint = true;
  write_result(file, r);
  const auto back = read_result(file);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->outcome, TaskOutcome::Interrupted);
  EXPECT_EQ(back->restarts, 3);
  EXPECT_TRUE(back->checkpoint);
  io::write_file_atomically(file, "{ not json");
  try {
    read_result(file);
    ADD_FAILURE() << "a malformed result file was read";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(file.string()));
  }
  // Every number is checked, named with its key (attempts = 1e308 was stored as -2147483648).
  for (const auto& [field, key] : std::vector<std::pair<std::string, std::string>>{
           {R"("attempts": 1e308)", "attempts = 1e+308"}, {R"("attempts": -1)", "attempts = -1"},
           {R"("attempts": 2.5)", "attempts = 2.5"}, {R"("restarts": "3")", "restarts = \"3\""},
           {R"("started": -5)", "started = -5"}, {R"("wall_seconds": 1e300)", "wall_seconds = 1e+300"},
           {R"("finished": true)", "finished = true"}}) {
    io::write_file_atomically(file, R"({"outcome": "failed", "dir": "x", )" + field + "}");
    try {
      read_result(file);
      ADD_FAILURE() << "read " << field;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(file.string())) << field;
      EXPECT_THAT(e.what(), HasSubstr(key)) << field;
    }
  }
}

// --status shows what a result file says escaped: an ANSI escape in a task's
// error reaches the terminal as text, not as a colour.
TEST_F(Slurm, StatusShowsAResultFilesErrorEscaped) {
  const auto f = smoke_file();
  const auto cp = load_campaign(f);
  TaskResult r;
  r.outcome = TaskOutcome::Failed;
  r.dir = cp.cases[0].dir;
  r.finished = 1000;
  r.error = "\x1b[31mred\x1b[0m and a bell \a";
  write_result(result_file(cp, cp.cases[0]), r);
  const std::string out = dragdem::testing::shell(quote(kCli.string()) + " sweep " + quote(f.string()) + " --status").output;
  EXPECT_THAT(out, HasSubstr("\\x1b[31mred\\x1b[0m and a bell \\x07")) << out;
  EXPECT_EQ(out.find('\x1b'), std::string::npos) << out;
}

// bed.placement = "inserted" with shared beds missing: an array that pours
// each shared bed once (prepare --shared), the carvings after it, which may
// not pour one (--no-shared-pour) and so have a carving's limit, not a
// pour's; the shared beds present, the two stages of before, as before.
TEST_F(Slurm, MissingSharedBedsArePouredOnceEachInAnArrayBeforeTheCarvings) {
  const auto cp = load_campaign(inserted_file("[0.1, 0.5]"));
  ASSERT_EQ(cp.cases.size(), 8u);  // 2 shapes x 2 frictions x 2 velocities
  std::set<std::string> bases, carved;
  for (const auto& c : cp.cases) {
    ASSERT_FALSE(c.base_bed_file.empty()) << c.dir;
    bases.insert(c.base_bed_file);
    carved.insert(c.bed_file);
  }
  ASSERT_EQ(bases.size(), 2u) << "one shared bed per friction";
  ASSERT_EQ(carved.size(), 4u);
  SlurmOptions opt;
  opt.program = "/opt/dragdem";
  // A speed at which the first case's pour is an hour, so the limits are above the one-hour floor.
  EstimateOptions eo;
  const auto& c0 = cp.cases.front();
  opt.ns_per_grain_step = eo.ns_per_grain_step = 3600 / (bed_grain_steps(c0, eo) * 1e-9);
  const double pour_s = 3600, carve_s = carve_grain_steps(c0, eo) * opt.ns_per_grain_step * 1e-9;
  ASSERT_LT(carve_s, pour_s / 2);

  const auto plan = plan_slurm(cp, all_cases(cp), opt, dir / "slurm", "T");
  ASSERT_TRUE(plan.shared.has_value());
  ASSERT_TRUE(plan.beds.has_value());
  std::set<std::string> shared_items(plan.shared->items.begin(), plan.shared->items.end());
  EXPECT_EQ(plan.shared->items.size(), 2u);
  for (const auto& b : bases) EXPECT_EQ(shared_items.count(bed_config_file(b).string()), 1u) << b;
  EXPECT_THAT(plan.shared->text, HasSubstr("#SBATCH --array=0-1\n"));
  EXPECT_THAT(plan.shared->text, HasSubstr("prepare --shared \"$ITEM\""));
  EXPECT_THAT(plan.shared->text, HasSubstr("2 shared beds to pour"));
  EXPECT_THAT(plan.shared->text, Not(HasSubstr("--requeue")));
  EXPECT_EQ(plan.shared->script, dir / "slurm" / "smoke-T-shared-beds.sh");
  EXPECT_EQ(plan.beds->items.size(), 4u);
  EXPECT_THAT(plan.beds->text, HasSubstr("prepare --no-shared-pour \"$ITEM\""));
  EXPECT_GE(plan.shared->time_limit, 4 * opt.margin * pour_s);
  EXPECT_GE(plan.beds->time_limit, 4 * opt.margin * carve_s);
  EXPECT_LT(plan.beds->time_limit, plan.shared->time_limit) << "a carving was given a pour's time";
  std::size_t tasks = 0;
  for (const auto& j : plan.cases) tasks += j.items.size();
  EXPECT_EQ(tasks, 8u);

  // One shared bed there: only the other is poured; every carving is still to do.
  fs::create_directories(fs::path(*bases.begin()).parent_path());
  io::write_file_atomically(*bases.begin(), "present");
  const auto one = plan_slurm(cp, all_cases(cp), opt, dir / "slurm", "T");
  ASSERT_TRUE(one.shared.has_value());
  EXPECT_EQ(one.shared->items, std::vector<std::string>{bed_config_file(*bases.rbegin()).string()});
  ASSERT_TRUE(one.beds.has_value());
  EXPECT_EQ(one.beds->items.size(), 4u);

  // Both there: beds and cases only, the beds' script as it always was, but a
  // carving from a cached shared bed is given a carving's time, not a pour's.
  io::write_file_atomically(*bases.rbegin(), "present");
  const auto none = plan_slurm(cp, all_cases(cp), opt, dir / "slurm", "T");
  EXPECT_FALSE(none.shared.has_value());
  ASSERT_TRUE(none.beds.has_value());
  EXPECT_EQ(none.beds->items.size(), 4u);
  EXPECT_THAT(none.beds->text, HasSubstr("prepare \"$ITEM\""));
  EXPECT_THAT(none.beds->text, Not(HasSubstr("--no-shared-pour")));
  EXPECT_EQ(none.beds->time_limit, plan.beds->time_limit);
  EXPECT_LT(none.beds->time_limit, plan.shared->time_limit);
}

// A stand-in sbatch that records its arguments and answers job ids 101,
// 102, ... as `sbatch --parsable` does, and a squeue that knows no job.
fs::path fake_slurm(const fs::path& dir) {
  const fs::path bin = dir / "bin";
  fs::create_directories(bin);
  io::write_file_atomically(bin / "sbatch", fmt::format("#!/bin/sh\nn=$(( $(cat {0}/count 2>/dev/null || echo 100) + 1 ))\n"
                                                        "echo $n > {0}/count\necho \"$n $*\" >> {0}/calls\necho \"$n;c\"\n",
                                                        quote(dir.string())));
  io::write_file_atomically(bin / "squeue", "#!/bin/sh\nexit 0\n");
  for (const char* tool : {"sbatch", "squeue"}) fs::permissions(bin / tool, fs::perms::owner_all);
  return bin;
}

TEST_F(Slurm, SubmittingAnInsertedCampaignChainsSharedBedsThenCarvingsThenCases) {
  const auto f = inserted_file("[0.1, 0.5]");
  const fs::path bin = fake_slurm(dir);
  const std::string sweep = fmt::format("PATH={}:$PATH {} sweep {} --slurm", quote(bin.string()), quote(kCli.string()),
                                        quote(f.string()));
  const auto dry = dragdem::testing::shell(sweep + " --dry-run");
  ASSERT_EQ(dry.code, 0) << dry;
  EXPECT_THAT(dry.output, HasSubstr("-shared-beds.sh   # 2 shared beds, "));
  EXPECT_THAT(dry.output, HasSubstr("--dependency=afterany:<shared beds job> "));
  EXPECT_THAT(dry.output, HasSubstr("-beds.sh   # 4 beds\n"));
  EXPECT_THAT(dry.output, HasSubstr("--dependency=afterany:<beds job> "));
  EXPECT_THAT(dry.output, HasSubstr("--dry-run: 8 cases in 3 scripts written, nothing submitted"));
  EXPECT_FALSE(fs::exists(dir / "calls")) << slurp(dir / "calls");

  const auto r = dragdem::testing::shell(sweep);
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_THAT(r.output, HasSubstr("submitted job 101: 2 shared beds to prepare"));
  EXPECT_THAT(r.output, HasSubstr("submitted job 102: 4 beds to prepare"));
  const std::string calls = slurp(dir / "calls");
  std::vector<std::string> lines;
  std::istringstream in(calls);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 3u) << calls;  // every smoke-sized case has the 10-minute limit: one array
  // (The stamp before "-beds" ends in a digit: the shared beds' script is not the beds'.)
  EXPECT_THAT(lines[0], ::testing::MatchesRegex(R"(101 --parsable .*/smoke-[0-9T]*-shared-beds\.sh)"));
  EXPECT_THAT(lines[1], ::testing::MatchesRegex(R"(102 --parsable --dependency=afterany:101 .*/smoke-[0-9T]*-beds\.sh)"));
  EXPECT_THAT(lines[2], ::testing::MatchesRegex(R"(103 --parsable --dependency=afterany:102 .*-cases-10m\.sh)"));
  // Only the cases' tasks are the campaign's jobs; each shared bed's configuration is written for its task.
  const std::string jobs = slurp(dir / "out" / "slurm" / "jobs.tsv");
  EXPECT_EQ(count_of(jobs, "103\t"), 8) << jobs;
  EXPECT_EQ(count_of(jobs, "\n"), 8) << jobs;
  const auto cp = load_campaign(f);
  for (const auto& c : cp.cases) EXPECT_TRUE(fs::exists(bed_config_file(c.base_bed_file))) << c.base_bed_file;
}

// What the shared beds' task runs, with the beds cut short (a few seconds):
// the carving may not pour (it fails naming the shared bed); prepare
// --shared pours the shared bed the campaign expects, and a second time does
// nothing; then the carving carves, and a new submission has no shared stage.
TEST_F(Slurm, PrepareSharedPoursTheSharedBedOnceAndTheCarvingNeedsNoPour) {
  const auto f = inserted_file("[0.1]", "bed.settle_max_time = 20\nbed.allow_unsettled = true\n");
  const auto cp = load_campaign(f);
  const Case& c = cp.cases.front();
  const auto cli = [&](const std::string& args) {
    return dragdem::testing::shell(fmt::format("{} {}", quote(kCli.string()), args));
  };
  const auto dry = cli(fmt::format("sweep {} --slurm --dry-run", quote(f.string())));
  ASSERT_EQ(dry.code, 0) << dry;
  EXPECT_THAT(dry.output, HasSubstr("# 1 shared beds"));
  const fs::path carving = bed_config_file(c.bed_file), shared = bed_config_file(c.base_bed_file);
  ASSERT_TRUE(fs::exists(carving) && fs::exists(shared)) << dry;

  const auto refused = cli(fmt::format("prepare --no-shared-pour {} -q", quote(carving.string())));
  EXPECT_EQ(refused.code, 1) << refused;
  EXPECT_THAT(refused.output, HasSubstr(c.base_bed_file));
  EXPECT_THAT(refused.output, HasSubstr("prepare --shared"));
  EXPECT_FALSE(fs::exists(c.base_bed_file));
  EXPECT_FALSE(fs::exists(c.bed_file));

  const auto poured = cli(fmt::format("prepare --shared {} -q", quote(shared.string())));
  ASSERT_EQ(poured.code, 0) << poured;
  EXPECT_THAT(poured.output, HasSubstr("shared bed written to " + c.base_bed_file));
  ASSERT_TRUE(fs::exists(c.base_bed_file));
  EXPECT_FALSE(fs::exists(c.bed_file)) << "--shared carved a bed";
  const std::string bytes = slurp(c.base_bed_file);
  const auto again = cli(fmt::format("prepare --shared {}", quote(shared.string())));
  EXPECT_EQ(again.code, 0) << again;
  EXPECT_THAT(again.output, HasSubstr("is in the cache already: nothing to do"));
  EXPECT_THAT(again.output, Not(HasSubstr("[prepare] pouring")));
  EXPECT_EQ(slurp(c.base_bed_file), bytes);

  const auto carved = cli(fmt::format("prepare --no-shared-pour {} -q", quote(carving.string())));
  EXPECT_EQ(carved.code, 0) << carved;
  EXPECT_TRUE(fs::exists(c.bed_file));
  EXPECT_EQ(slurp(c.base_bed_file), bytes);
  const auto next = cli(fmt::format("sweep {} --slurm --dry-run", quote(f.string())));
  ASSERT_EQ(next.code, 0) << next;
  EXPECT_THAT(next.output, Not(HasSubstr("shared beds")));
  EXPECT_THAT(next.output, Not(HasSubstr("--dependency=afterany:<shared beds job>")));
}

// `prepare --shared` of a bed that has no shared bed, or to where no
// carving would look for it, is refused before anything is written, naming
// the file and the key; so is a carving that may not pour its missing shared bed.
TEST_F(Slurm, PrepareSharedRefusesWhatHasNoSharedBedNamingTheKey) {
  const auto cli = [&](const std::string& args) {
    return dragdem::testing::shell(fmt::format("cd {} && {} {}", quote(dir.string()), quote(kCli.string()), args));
  };
  const auto write = [&](const std::string& name, const std::string& bed) {
    std::string t = dragdem::testing::tiny_config("tiny");
    t = std::regex_replace(t, std::regex("cache = \"\""), bed);
    io::write_file_atomically(dir / name, t);
  };
  write("poured.toml", "cache = \"beds\"");
  write("uncached.toml", "cache = \"\"\nplacement = \"inserted\"");
  write("inserted.toml", "cache = \"beds\"\nplacement = \"inserted\"");
  const auto poured = cli("prepare --shared poured.toml");
  EXPECT_EQ(poured.code, 1) << poured;
  EXPECT_THAT(poured.output, HasSubstr("poured.toml: bed.placement = \"poured\""));
  const auto uncached = cli("prepare --shared uncached.toml");
  EXPECT_EQ(uncached.code, 1) << uncached;
  EXPECT_THAT(uncached.output, HasSubstr("uncached.toml: bed.cache = \"\""));
  EXPECT_THAT(uncached.output, HasSubstr("bed-base-"));
  const auto to_file = cli("prepare --shared inserted.toml -o base.ckpt");
  EXPECT_EQ(to_file.code, 1) << to_file;
  EXPECT_THAT(to_file.output, HasSubstr("-o base.ckpt given"));
  const auto both = cli("prepare --shared --no-shared-pour inserted.toml");
  EXPECT_EQ(both.code, 1) << both;
  EXPECT_THAT(both.output, HasSubstr("--no-shared-pour"));
  EXPECT_FALSE(fs::exists(dir / "beds")) << "a refused preparation wrote into the cache";
  EXPECT_FALSE(fs::exists(dir / "base.ckpt"));
  // Without a cached shared bed a carving that may not pour one names it.
  const auto carve = cli("prepare --no-shared-pour uncached.toml");
  EXPECT_EQ(carve.code, 1) << carve;
  EXPECT_THAT(carve.output, HasSubstr("uncached.toml: the shared bed bed-base-"));
}

}  // namespace

#include "campaign/slurm.hpp"

#include <sys/stat.h>
#include <unistd.h>
#include <sys/wait.h>

#include <cstdio>
#include <ctime>
#include <fstream>
#include <optional>
#include <sstream>

#include "campaign/adopt.hpp"
#include "campaign/reuse.hpp"
#include "campaign/slurm_task.hpp"
#include "core/error.hpp"
#include "core/printable.hpp"
#include "fmt/format.h"
#include "io/atomic_file.hpp"

namespace fs = std::filesystem;

namespace dragdem::campaign {
namespace {

struct Captured {
  int code = -1;
  std::string out;
};

// Runs a shell command; its stdout (stderr goes to ours).
Captured capture(const std::string& cmd) {
  Captured c;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return c;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) c.out.append(buf, n);
  const int st = ::pclose(p);
  c.code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return c;
}

fs::path slurm_dir(const Campaign& cp) { return cp.output / "slurm"; }
fs::path jobs_file(const Campaign& cp) { return slurm_dir(cp) / "jobs.tsv"; }

// jobs.tsv: case directory -> "<job>_<task>" of its latest submission.
std::map<std::string, std::string> submitted_tasks(const Campaign& cp) {
  std::map<std::string, std::string> tasks;
  std::ifstream in(jobs_file(cp));
  std::string job, task, dir;
  while (std::getline(in, job, '\t') && std::getline(in, task, '\t') && std::getline(in, dir))
    tasks[dir] = job + "_" + task;
  return tasks;
}

std::string time_text(double t) {
  if (t <= 0) return "-";
  const std::time_t s = static_cast<std::time_t>(t);
  std::tm tm{};
  ::gmtime_r(&s, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M:%S", &tm);
  return b;
}

std::string stamp_now() {
  const std::time_t s = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&s, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y%m%dT%H%M%S", &tm);
  return b;
}

// The database opened under the campaign's lock, every case inserted, the
// tasks' results merged.
struct Opened {
  std::unique_ptr<CampaignLock> lock;
  std::unique_ptr<Database> db;
  std::map<std::string, Row> rows;
  CollectCounts merged;
  std::size_t adopted = 0;
};

// `db`: the database to open, cp.database() but for a dry run's scratch copy.
Opened open_and_collect(const Campaign& cp, const fs::path& db) {
  Opened o;
  const auto existing = check_compatible(cp);
  fs::create_directories(cp.output);
  o.lock = std::make_unique<CampaignLock>(cp.output / "campaign.lock");
  o.db = std::make_unique<Database>(db, true);
  insert_cases(*o.db, cp, existing);
  o.merged = collect_results(cp, *o.db);
  // A finished case directory the database forgot is done, not pending (issue 34, defect 21).
  o.adopted = adopt_finished_dirs(*o.db, cp).size();
  if (o.adopted)
    fmt::print("[sweep] {}: {} finished case{} that the database did not record recorded from {} director{}\n", cp.name,
               o.adopted, o.adopted == 1 ? "" : "s", o.adopted == 1 ? "its" : "their", o.adopted == 1 ? "y" : "ies");
  o.rows = read_rows(*o.db);
  return o;
}

std::optional<std::string> sbatch(const fs::path& script, const std::string& dependency) {
  const std::string cmd = fmt::format("sbatch --parsable {}{}", dependency.empty() ? "" : "--dependency=" + dependency + " ",
                                      shell_quote(script.string()));
  const auto c = capture(cmd);
  if (c.code != 0) return std::nullopt;
  std::string id = c.out.substr(0, c.out.find_first_of(";\n"));
  if (id.empty()) return std::nullopt;
  return id;
}

void write_script(const ArrayJob& j) {
  io::write_file_atomically(j.script, j.text);
  ::chmod(j.script.c_str(), 0755);
}

void write_bed_config(const fs::path& toml, const std::string& text) {
  fs::create_directories(toml.parent_path());
  io::write_file_atomically(toml, text);
}

// The bed configurations the beds job prepares (as the local sweep writes
// them), and those of the shared beds job: a case's own configuration, of
// which `prepare --shared` takes only the keys of the shared bed's key.
void write_bed_configs(const Campaign& cp, const std::vector<std::size_t>& cases) {
  for (std::size_t i : cases) {
    const auto& c = cp.cases[i];
    if (c.bed_file.empty() || fs::exists(c.bed_file)) continue;
    write_bed_config(bed_config_file(c.bed_file), fmt::format("# the bed of {} (campaign {}), prepared by a Slurm task\n{}",
                                                              case_label(c), cp.name, c.config_toml));
    if (needs_shared_pour(c))
      write_bed_config(bed_config_file(c.base_bed_file),
                       fmt::format("# the shared bed that the bed of {} is carved from (campaign {}), poured by a "
                                   "Slurm task (dragdem prepare --shared)\n{}",
                                   case_label(c), cp.name, c.config_toml));
  }
}

// Submits a bed array after `dep` (none when ""); the dependency of what follows it.
// afterany, not afterok: what follows runs even when a task of this one
// failed, and fails at once naming what is missing (a carving its shared
// bed, under --no-shared-pour; a case its bed, naming the bed's log), so
// every case is recorded failed and submitting again retries it; afterok
// would leave them pending in Slurm for ever, recorded nowhere.
std::string submit_beds(const Campaign& cp, const ArrayJob& j, const std::string& dep, const std::string& what) {
  const auto id = sbatch(j.script, dep);
  if (!id)
    throw Error(fmt::format("sbatch {} failed (its message is above); {}", j.script.string(),
                            dep.empty() ? "nothing submitted" : "the job submitted before it stands; no case was submitted"));
  fmt::print("[sweep] {}: submitted job {}: {} {}{} to prepare ({} each)\n", cp.name, *id, j.items.size(), what,
             j.items.size() == 1 ? "" : "s", format_slurm_time(j.time_limit));
  return "afterany:" + *id;
}

// Submits the plan (shared beds, beds, the cases, each after the one before) and records each task.
int submit_plan(const Campaign& cp, const SlurmPlan& plan, Database& db, const std::map<std::string, Row>& rows) {
  std::string dep;
  if (plan.shared) dep = submit_beds(cp, *plan.shared, dep, "shared bed");
  if (plan.beds) dep = submit_beds(cp, *plan.beds, dep, "bed");
  std::ofstream jobs(jobs_file(cp), std::ios::app);
  for (const auto& j : plan.cases) {
    const auto id = sbatch(j.script, dep);
    if (!id) throw Error(fmt::format("sbatch {} failed (its message is above); the jobs submitted before it stand",
                                     j.script.string()));
    db.transaction([&] {
      for (std::size_t k = 0; k < j.items.size(); ++k) {
        jobs << *id << '\t' << k << '\t' << j.items[k] << '\n';
        add_event(db, rows.at(j.items[k]).id, "submitted", fmt::format("slurm job {}_{}, time limit {}", *id, k,
                                                                        format_slurm_time(j.time_limit)));
      }
    });
    jobs.flush();
    fmt::print("[sweep] {}: submitted job {}: {} case{}, time limit {} each (warned {} s before)\n", cp.name, *id,
               j.items.size(), j.items.size() == 1 ? "" : "s", format_slurm_time(j.time_limit), j.warn);
  }
  if (!jobs) throw Error(fmt::format("cannot write {}", jobs_file(cp).string()));
  std::fflush(stdout);
  return 0;
}

// The tasks' starts of a case (each requeue one more), as a local sweep counts its starts.
void set_attempts(Database& db, std::int64_t id, int attempts) {
  db.prepare("UPDATE cases SET attempts = ? WHERE id = ?").bind(1, attempts).bind(2, id).run();
}

ClusterState state_of(const Row& row, const std::optional<TaskResult>& r, const std::string* slurm) {
  const auto st = case_status(row.status);
  if (st == CaseStatus::Done) return ClusterState::Done;
  if (slurm) {
    if (*slurm == "RUNNING" || *slurm == "COMPLETING") return ClusterState::Running;
    return ClusterState::Queued;  // PENDING, REQUEUED, CONFIGURING, SUSPENDED, ...
  }
  if (st == CaseStatus::Failed) return ClusterState::Failed;
  if (r && r->outcome == TaskOutcome::Running) return ClusterState::Running;  // no squeue to ask
  return ClusterState::Pending;
}

void print_status(const Campaign& cp, const std::map<std::string, Row>& rows,
                  const std::optional<std::map<std::string, std::string>>& slurm) {
  const auto tasks = submitted_tasks(cp);
  std::map<ClusterState, int> n;
  for (const auto& c : cp.cases) {
    const auto r = read_result(result_file(cp, c));
    const std::string* s = nullptr;
    if (slurm)
      if (auto it = slurm->find(c.dir); it != slurm->end()) s = &it->second;
    const auto state = state_of(rows.at(c.dir), r, s);
    ++n[state];
    const auto t = tasks.find(c.dir);
    std::string line = fmt::format("{:<8} {:<48} job {:<10}", to_string(state), c.dir, t == tasks.end() ? "-" : t->second);
    if (r) line += fmt::format(" started {} wall {:.0f} s, {} attempt{}", time_text(r->started), r->wall, r->attempts,
                               r->attempts == 1 ? "" : "s");
    if (state == ClusterState::Failed && r) line += " | " + r->error.substr(0, r->error.find('\n'));
    fmt::print("{}\n", printable(line));  // a result file's error, shown escaped
  }
  fmt::print("[sweep] {}: {} cases: {} done, {} running, {} queued, {} pending, {} failed{}\n", cp.name, cp.cases.size(),
             n[ClusterState::Done], n[ClusterState::Running], n[ClusterState::Queued], n[ClusterState::Pending],
             n[ClusterState::Failed], slurm ? "" : " (squeue not available: queued tasks show as pending)");
}

}  // namespace

const char* to_string(ClusterState s) {
  switch (s) {
    case ClusterState::Pending: return "pending";
    case ClusterState::Queued: return "queued";
    case ClusterState::Running: return "running";
    case ClusterState::Done: return "done";
    case ClusterState::Failed: return "failed";
  }
  return "?";
}

CollectCounts collect_results(const Campaign& cp, Database& db) {
  CollectCounts n;
  const auto rows = read_rows(db);
  for (const auto& c : cp.cases) {
    const auto r = read_result(result_file(cp, c));
    if (!r) continue;
    const Row& row = rows.at(c.dir);
    const auto st = case_status(row.status);
    if (st == CaseStatus::Done) continue;
    if (r->outcome == TaskOutcome::Done) {
      std::string why;
      const auto s = read_summary(cp.output / c.dir, &why);
      if (!s) {  // its directory was removed or damaged since: leave the case to be run again
        fmt::print(stderr, "[sweep] {}: warning: {} says done but {}; the case is not recorded\n", cp.name,
                   result_file(cp, c).string(), printable(why));
        continue;
      }
      record_done(db, cp, c, row.id, s->first, s->second, r->started, r->finished, r->wall, "done",
                  fmt::format("{:.3f} s; slurm job {}, {} attempt{}", r->wall, r->job, r->attempts,
                              r->attempts == 1 ? "" : "s"));
      set_attempts(db, row.id, r->attempts);
      ++n.done;
    } else if (r->outcome == TaskOutcome::Failed) {
      auto q = db.prepare("SELECT finished FROM cases WHERE id = ?");
      q.bind(1, row.id);
      const bool same = q.step() && !q.is_null(0) && q.real(0) == r->finished && st == CaseStatus::Failed;
      if (same) continue;
      record_failed(db, row.id, fmt::format("slurm job {}: {}", r->job, r->error), r->finished, r->wall);
      set_attempts(db, row.id, r->attempts);
      ++n.failed;
    }
  }
  return n;
}

std::vector<std::size_t> cases_to_submit(const Campaign& cp, const std::map<std::string, Row>& rows,
                                         const std::set<std::string>& active) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < cp.cases.size(); ++i) {
    const auto& c = cp.cases[i];
    const auto st = case_status(rows.at(c.dir).status);
    if (st == CaseStatus::Done || (st == CaseStatus::Failed && !cp.retry_failed) || active.count(c.dir)) continue;
    out.push_back(i);
  }
  return out;
}

std::optional<std::map<std::string, std::string>> slurm_states(const Campaign& cp) {
  const auto tasks = submitted_tasks(cp);
  std::map<std::string, std::string> states;
  if (tasks.empty()) return states;
  // All of this user's tasks: naming the jobs fails once one of them has left Slurm's memory.
  const auto c = capture("squeue -h -r --me -o '%i|%T' 2>/dev/null");
  if (c.code != 0) return std::nullopt;
  std::map<std::string, std::string> by_task;
  std::istringstream in(c.out);
  std::string line;
  while (std::getline(in, line))
    if (auto bar = line.find('|'); bar != std::string::npos) by_task[line.substr(0, bar)] = line.substr(bar + 1);
  for (const auto& [dir, t] : tasks)
    if (auto it = by_task.find(t); it != by_task.end()) states[dir] = it->second;
  return states;
}

namespace {

// The sbatch commands a submission would run, each after the one before.
void print_dry_run(const Campaign& cp, const SlurmPlan& plan, std::size_t cases) {
  if (plan.shared)
    fmt::print("sbatch --parsable {}   # {} shared beds, {} each\n", plan.shared->script.string(),
               plan.shared->items.size(), format_slurm_time(plan.shared->time_limit));
  if (plan.beds)
    fmt::print("sbatch --parsable {}{}   # {} beds\n", plan.shared ? "--dependency=afterany:<shared beds job> " : "",
               plan.beds->script.string(), plan.beds->items.size());
  for (const auto& j : plan.cases)
    fmt::print("sbatch --parsable {}{}   # {} cases, {} each\n", plan.beds ? "--dependency=afterany:<beds job> " : "",
               j.script.string(), j.items.size(), format_slurm_time(j.time_limit));
  const std::size_t scripts = plan.cases.size() + (plan.beds ? 1 : 0) + (plan.shared ? 1 : 0);
  fmt::print("[sweep] {}: --dry-run: {} case{} in {} script{} written, nothing submitted\n", cp.name, cases,
             cases == 1 ? "" : "s", scripts, scripts == 1 ? "" : "s");
}

}  // namespace

// A dry run changes nothing of the campaign's state (issue 34, defect 19):
// it plans on a copy of the database (none when there is none yet), removed
// when it ends, so "look first, then edit the campaign" stays possible.
class ScratchDatabase {
 public:
  explicit ScratchDatabase(const Campaign& cp)
      : path_(fs::temp_directory_path() / fmt::format("dragdem-dry-run-{}-{}.sqlite", ::getpid(), cp.name)) {
    std::error_code ec;
    fs::remove(path_, ec);
    if (fs::exists(cp.database())) fs::copy_file(cp.database(), path_);
  }
  ~ScratchDatabase() {
    std::error_code ec;
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path_.string() + suffix, ec);
  }
  ScratchDatabase(const ScratchDatabase&) = delete;
  ScratchDatabase& operator=(const ScratchDatabase&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

int submit_slurm(const fs::path& campaign_file, const SlurmOptions& opt) {
  const auto cp = load_campaign(campaign_file);
  check_script_values(cp, opt);  // before the database or a script is written
  const auto reusable = find_reusable(cp);  // before anything is written
  std::optional<ScratchDatabase> scratch;
  if (opt.dry_run) scratch.emplace(cp);
  auto o = open_and_collect(cp, scratch ? scratch->path() : cp.database());
  const auto slurm = slurm_states(cp);
  if (!slurm && !opt.dry_run) throw Error("dragdem sweep --slurm: squeue cannot be run here (is Slurm installed?)");
  std::set<std::string> active;
  if (slurm)
    for (const auto& [dir, s] : *slurm) active.insert(dir);
  const auto taken = take_reusable(*o.db, cp, reusable, o.rows, [&](std::size_t i) {
    const auto& dir = cp.cases[i].dir;
    return o.rows.at(dir).status == "pending" && !active.count(dir);
  });
  if (!taken.taken.empty()) {
    fmt::print("{}\n", taken_message(cp, taken));
    o.rows = read_rows(*o.db);
  }
  const auto cases = cases_to_submit(cp, o.rows, active);
  if (o.merged.done || o.merged.failed)
    fmt::print("[sweep] {}: collected {} done and {} failed case{} from earlier tasks\n", cp.name, o.merged.done,
               o.merged.failed, o.merged.done + o.merged.failed == 1 ? "" : "s");
  if (cases.empty()) {
    fmt::print("[sweep] {}: nothing to submit ({} queued or running in Slurm, the rest done{})\n", cp.name,
               active.size(), cp.retry_failed ? "" : " or failed");
    return 0;
  }
  fs::create_directories(slurm_dir(cp) / "logs");
  const auto plan = plan_slurm(cp, cases, opt, slurm_dir(cp), stamp_now());
  if (plan.shared) write_script(*plan.shared);
  if (plan.beds) write_script(*plan.beds);
  for (const auto& j : plan.cases) write_script(j);
  write_bed_configs(cp, cases);
  if (opt.dry_run) {
    print_dry_run(cp, plan, cases.size());
    return 0;
  }
  return submit_plan(cp, plan, *o.db, o.rows);
}

int collect_slurm(const fs::path& campaign_file, bool show_status) {
  const auto cp = load_campaign(campaign_file);
  auto o = open_and_collect(cp, cp.database());
  fmt::print("[sweep] {}: collected {} done and {} failed case{}\n", cp.name, o.merged.done, o.merged.failed,
             o.merged.done + o.merged.failed == 1 ? "" : "s");
  if (show_status) print_status(cp, o.rows, slurm_states(cp));
  return 0;
}

}  // namespace dragdem::campaign

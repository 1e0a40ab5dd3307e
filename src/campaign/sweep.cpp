// dragdem sweep: run (or resume) a campaign. One event loop in the parent
// starts `dragdem run` for each pending case, and `dragdem prepare` for a
// bed that is not cached yet when no case is left on the beds in hand, up
// to `jobs` children at once, and
// records every state change in the database in one transaction. Killing
// the sweep at any point loses at most the cases that were running: they
// are found 'running' at the next start and run again.
#include "core/clock.hpp"
#include "campaign/sweep.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <ctime>
#include <map>
#include <regex>
#include <set>
#include <thread>

#include "campaign/adopt.hpp"
#include "campaign/campaign.hpp"
#include "campaign/case_lock.hpp"
#include "campaign/database.hpp"
#include "campaign/process.hpp"
#include "campaign/records.hpp"
#include "campaign/reuse.hpp"
#include "campaign/slurm.hpp"
#include "core/error.hpp"
#include "core/printable.hpp"
#include "fmt/format.h"
#include "fmt/ranges.h"
#include "io/atomic_file.hpp"
#include "nlohmann/json.hpp"
#include "run/run_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dragdem::campaign {
namespace {

volatile std::sig_atomic_t g_signal = 0;
volatile std::sig_atomic_t g_signals = 0;
void sweep_on_signal(int s) {
  g_signal = s;
  g_signals = g_signals + 1;
}

// SIGINT, SIGTERM and SIGHUP set a flag for the loop (no SA_RESTART, so a
// sleep ends early); the previous handlers come back at the end.
class SignalGuard {
 public:
  SignalGuard() {
    g_signal = 0;
    g_signals = 0;
    struct sigaction sa {};
    sa.sa_handler = sweep_on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;
    for (int i = 0; i < 3; ++i) sigaction(kSignals[i], &sa, &old_[i]);
  }
  ~SignalGuard() {
    for (int i = 0; i < 3; ++i) sigaction(kSignals[i], &old_[i], nullptr);
  }
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  static constexpr int kSignals[3] = {SIGINT, SIGTERM, SIGHUP};
  struct sigaction old_[3];
};

double mono_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string duration_text(double s) {
  if (!(s >= 0)) return "?";
  const auto t = static_cast<long>(s + 0.5);
  if (t < 60) return fmt::format("{}s", t);
  if (t < 3600) return fmt::format("{}m{:02}s", t / 60, t % 60);
  if (t < 86400) return fmt::format("{}h{:02}m", t / 3600, (t / 60) % 60);
  return fmt::format("{}d{:02}h", t / 86400, (t / 3600) % 24);
}

// A child stopped by a signal (or `dragdem run`'s own exit code 130 after
// SIGINT / SIGTERM): the case is not finished, nor failed.
bool is_interruption(const ExitStatus& st, bool stopping) {
  if (st.exited) return st.code == 130 || st.code == 143;
  return st.signal == SIGINT || st.signal == SIGTERM || st.signal == SIGHUP || stopping;
}

void remove_quietly(const fs::path& p) {
  std::error_code ec;
  fs::remove_all(p, ec);
}

class Sweep {
 public:
  Sweep(Campaign cp, const SweepOptions& opt) : cp_(std::move(cp)), opt_(opt) {}
  int run();

 private:
  enum class BedState { Missing, Preparing, Ready, Failed };
  struct Bed {
    fs::path file;
    std::size_t first_case = 0;
    BedState state = BedState::Missing;
  };
  struct Child {
    bool prepare = false;
    std::size_t index = 0;  // case index, or bed index
    pid_t pid = 0;
    double t0 = 0, started = 0;
    fs::path log, partial;
    std::shared_ptr<io::FileLock> lock;  // the case's, held until its directory is renamed
  };

  void open_database();
  void requeue_unsteady();
  void recover();
  void take_reusable();
  void plan();
  void launch_case(std::size_t i);
  void skip_running_elsewhere(std::size_t i);
  void launch_prepare(std::size_t b);
  void finished_case(const Child& ch, const ExitStatus& st);
  void finished_prepare(const Child& ch, const ExitStatus& st);
  void record_done(std::size_t i, const std::string& text, const json& summary, double started, double finished,
                   double wall, const char* event);
  void record_failed(std::size_t i, const std::string& error, double finished, double wall);
  void event(std::optional<std::int64_t> case_id, const std::string& ev, const std::string& detail);
  void begin_stop(int sig, const std::string& why);
  void progress(bool force);
  void announce();
  bool reap();
  void handle_signals();
  void launch_ready(std::size_t& next);
  // Whether bed b is carved from a shared bed that another preparation is
  // pouring now: started, it would only wait for that pour's lock, a job slot idle.
  bool waits_for_shared_pour(std::size_t b) const;
  int finish();
  int count(CaseStatus s) const { return static_cast<int>(std::count(status_.begin(), status_.end(), s)); }
  std::string where(std::size_t i) const { return case_label(cp_.cases[i]); }
  fs::path case_dir(std::size_t i) const { return cp_.output / cp_.cases[i].dir; }
  fs::path partial_dir(std::size_t i) const { return partial_dir_of(cp_, cp_.cases[i]); }
  std::string case_toml(std::size_t i) const { return campaign::case_toml(cp_, cp_.cases[i]); }
  bool resumable(std::size_t i) const;
  void say(const std::string& s) const {
    if (!opt_.quiet) {
      fmt::print("{}\n", s);
      std::fflush(stdout);
    }
  }

  Campaign cp_;
  SweepOptions opt_;
  int jobs_ = 1;
  std::unique_ptr<Database> db_;
  std::unique_ptr<CampaignLock> lock_;
  std::map<std::string, Row> rows_;  // by dir, from the database at start
  std::vector<std::int64_t> ids_;    // database id of each case
  std::vector<CaseStatus> status_;   // of each case
  std::vector<char> elsewhere_;      // of each case: another process runs it now (not launched here)
  std::vector<std::size_t> adopted_; // cases found finished in their directories, recorded at the start
  std::vector<Bed> beds_;
  std::vector<int> bed_of_;          // bed index of each case (-1: none to prepare)
  std::vector<std::size_t> queue_;   // pending cases, most expensive first
  std::vector<Child> running_;
  std::vector<std::optional<Reusable>> reusable_;  // of each case: a finished identical case elsewhere
  bool stopping_ = false;
  int stop_signal_ = 0;
  bool killed_ = false;
  double stop_deadline_ = 0, last_progress_ = 0, t_start_ = 0;
  int done_now_ = 0, failed_now_ = 0;
  double rate_wall_ = 0, rate_cost_ = 0;  // wall seconds and estimated grain-steps of finished cases
};

void Sweep::event(std::optional<std::int64_t> case_id, const std::string& ev, const std::string& detail) {
  add_event(*db_, case_id, ev, detail);
}

void Sweep::open_database() {
  fs::create_directories(cp_.output);
  lock_ = std::make_unique<CampaignLock>(cp_.output / "campaign.lock");
  db_ = std::make_unique<Database>(cp_.database(), true);
  const int added = insert_cases(*db_, cp_, rows_);
  // Cases that Slurm tasks finished (--slurm) and no one collected yet: recorded
  // now, before recover() would take their directories for leftovers.
  const auto merged = collect_results(cp_, *db_);
  if (merged.done || merged.failed)
    say(fmt::format("[sweep] {}: {} done and {} failed case{} collected from Slurm tasks' result files", cp_.name,
                    merged.done, merged.failed, merged.done + merged.failed == 1 ? "" : "s"));
  if (!rows_.empty() && added > 0) say(fmt::format("[sweep] {}: {} new cases added to the campaign", cp_.name, added));
  // Before recover() would clear their directories as never recorded: a
  // finished run is recorded, or the sweep refuses to run over it.
  adopted_ = adopt_finished_dirs(*db_, cp_);
  rows_ = read_rows(*db_);
  ids_.resize(cp_.cases.size());
  status_.resize(cp_.cases.size());
  elsewhere_.assign(cp_.cases.size(), 0);
  for (std::size_t i = 0; i < cp_.cases.size(); ++i) {
    const auto& r = rows_.at(cp_.cases[i].dir);
    ids_[i] = r.id;
    status_[i] = case_status(r.status);
  }
}

// --rerun-unsteady, after a change to the steady-state rule for example: the
// done cases without a steady state become pending; recover() then clears
// their directories (their summaries stay in the events table).
void Sweep::requeue_unsteady() {
  if (!opt_.rerun_unsteady) return;
  int n = 0;
  for (std::size_t i = 0; i < cp_.cases.size(); ++i) {
    if (status_[i] != CaseStatus::Done || !requeue_unsteady_case(*db_, cp_, cp_.cases[i], ids_[i])) continue;
    status_[i] = CaseStatus::Pending;
    ++n;
  }
  say(fmt::format("[sweep] {}: --rerun-unsteady: {} done case{} without a steady state will run again", cp_.name, n,
                  n == 1 ? "" : "s"));
}

// A sweep that was killed left 'running' rows and .partial directories:
// the cases run again (one whose directory is complete was adopted when the
// database was opened), their leftovers cleared unless another process runs them.
void Sweep::recover() {
  int reset = 0, retried = 0, missing = 0;
  for (std::size_t i = 0; i < cp_.cases.size(); ++i) {
    const fs::path dir = case_dir(i);
    const fs::path partial = dir.string() + ".partial", failed = dir.string() + ".failed";
    if (status_[i] == CaseStatus::Done) {
      missing += !fs::is_directory(dir);
      continue;
    }
    if (status_[i] == CaseStatus::Running) {
      db_->transaction([&] {
        db_->prepare("UPDATE cases SET status = 'pending', started = NULL WHERE id = ?").bind(1, ids_[i]).run();
        event(ids_[i], "reset", "found running at start: the previous sweep stopped mid-case");
      });
      status_[i] = CaseStatus::Pending;
      ++reset;
    } else if (status_[i] == CaseStatus::Failed && cp_.retry_failed) {
      db_->transaction([&] {
        db_->prepare("UPDATE cases SET status = 'pending' WHERE id = ?").bind(1, ids_[i]).run();
        event(ids_[i], "retry", "failed in an earlier sweep; campaign.retry_failed = true");
      });
      status_[i] = CaseStatus::Pending;
      ++retried;
    }
    // A case that a Slurm task (or a sweep on another machine) is running:
    // its directories are that process's, and this sweep leaves it alone.
    elsewhere_[i] = running_elsewhere(cp_, cp_.cases[i]);
    if (status_[i] == CaseStatus::Pending && !elsewhere_[i]) {
      if (!resumable(i)) remove_quietly(partial);
      remove_quietly(failed);
      remove_quietly(dir.string() + ".reuse");  // a copy from another campaign, cut short
      remove_quietly(dir);  // never recorded as done: not a result
    }
  }
  if (cp_.own_beds && !cp_.beds.empty() && fs::is_directory(cp_.beds)) {
    // Temporary files of a bed whose `dragdem prepare` was killed mid-write.
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(cp_.beds, ec)) {
      const std::string n = e.path().filename().string();
      if (n.rfind(".bed-", 0) == 0 && n.find(".tmp-") != std::string::npos) remove_quietly(e.path());
    }
  }
  if (missing)
    fmt::print(stderr, "[sweep] {}: warning: {} done case{} no directory any more; the database keeps {} results and "
               "the sweep does not run {} again\n",
               cp_.name, missing, missing == 1 ? " has" : "s have", missing == 1 ? "its" : "their",
               missing == 1 ? "it" : "them");
  if (reset) say(fmt::format("[sweep] {}: {} case{} left running by a stopped sweep will run again", cp_.name, reset,
                             reset == 1 ? "" : "s"));
  int resuming = 0;
  for (std::size_t i = 0; i < cp_.cases.size(); ++i) resuming += status_[i] == CaseStatus::Pending && resumable(i);
  if (resuming)
    say(fmt::format("[sweep] {}: {} interrupted case{} continue{} from {} checkpoint{}", cp_.name, resuming,
                    resuming == 1 ? "" : "s", resuming == 1 ? "s" : "", resuming == 1 ? "its" : "their",
                    resuming == 1 ? "" : "s"));
  for (std::size_t i : adopted_)
    if (!running_elsewhere(cp_, cp_.cases[i])) remove_quietly(partial_dir(i));
  if (!adopted_.empty())
    say(fmt::format("[sweep] {}: {} finished case{} that the database did not record (a sweep stopped before it "
                    "could, or the database was emptied) recorded from {} director{}",
                    cp_.name, adopted_.size(), adopted_.size() == 1 ? "" : "s", adopted_.size() == 1 ? "its" : "their",
                    adopted_.size() == 1 ? "y" : "ies"));
  if (retried) say(fmt::format("[sweep] {}: {} failed case{} will run again", cp_.name, retried, retried == 1 ? "" : "s"));
}

// Pending cases that another campaign (campaign.reuse) finished with the
// same physics are recorded done from its files, not run; the checkpoint of
// one interrupted here is worth nothing beside it.
void Sweep::take_reusable() {
  // --rerun-unsteady asks for a new run of every case without a steady state:
  // another campaign's unsteady copy of it is no answer.
  const auto unsteady = [&](std::size_t i) {
    return numbers_of(json::parse(reusable_[i]->summary, nullptr, false)).steady.value_or(1) == 0;
  };
  const auto t = campaign::take_reusable(*db_, cp_, reusable_, rows_, [&](std::size_t i) {
    return status_[i] == CaseStatus::Pending && !(opt_.rerun_unsteady && unsteady(i));
  });
  for (std::size_t i : t.taken) {
    status_[i] = CaseStatus::Done;
    remove_quietly(partial_dir(i));
  }
  if (!t.taken.empty()) say(taken_message(cp_, t));
}

void Sweep::plan() {
  std::map<std::string, std::size_t> by_file;
  bed_of_.assign(cp_.cases.size(), -1);
  for (std::size_t i = 0; i < cp_.cases.size(); ++i) {
    if (status_[i] != CaseStatus::Pending) continue;
    queue_.push_back(i);
    const auto& c = cp_.cases[i];
    if (c.bed_file.empty()) continue;
    auto [it, fresh] = by_file.emplace(c.bed_file, beds_.size());
    if (fresh) beds_.push_back(Bed{c.bed_file, i, fs::exists(c.bed_file) ? BedState::Ready : BedState::Missing});
    bed_of_[i] = static_cast<int>(it->second);
  }
  std::stable_sort(queue_.begin(), queue_.end(), [&](std::size_t a, std::size_t b) {
    const auto &ca = cp_.cases[a], &cb = cp_.cases[b];
    if (cp_.order == CaseOrder::Grids && ca.grid != cb.grid) return ca.grid < cb.grid;
    return ca.cost > cb.cost;
  });
  // The rate of earlier sweeps' cases, for the ETA.
  auto st = db_->prepare("SELECT wall_seconds, cost FROM cases WHERE status = 'done' AND wall_seconds > 0 AND cost > 0");
  while (st.step()) {
    rate_wall_ += st.real(0);
    rate_cost_ += st.real(1);
  }
}

void Sweep::launch_prepare(std::size_t b) {
  auto& bed = beds_[b];
  const auto& c = cp_.cases[bed.first_case];
  fs::create_directories(bed.file.parent_path());
  const std::string stem = bed.file.stem().string();  // bed-<key>
  const fs::path toml = bed.file.parent_path() / (stem + ".toml");
  const fs::path log = bed.file.parent_path() / (stem + ".log");
  io::write_file_atomically(toml, fmt::format("# the bed of {} (campaign {}), prepared by dragdem sweep\n{}",
                                              case_label(c), cp_.name, c.config_toml));
  remove_quietly(log);
  Child ch;
  ch.prepare = true;
  ch.index = b;
  ch.log = log;
  ch.t0 = mono_now();
  ch.started = epoch_now();
  // Not quiet: a large bed settles for an hour, and its log says how far it is (kPourProgress).
  ch.pid = spawn(opt_.program,
                 {"prepare", toml.string(), "-j", std::to_string(cp_.threads_per_case), "--set", kPourProgress}, log);
  bed.state = BedState::Preparing;
  running_.push_back(ch);
  int users = 0;
  for (std::size_t i = 0; i < bed_of_.size(); ++i) users += bed_of_[i] == static_cast<int>(b);
  say(fmt::format("[sweep] preparing bed {} ({}, mu = {}, depth {}, seed {}) for {} case{}", bed.file.filename().string(),
                  c.shape, c.mu, c.depth, c.config.run.seed, users, users == 1 ? "" : "s"));
}

bool Sweep::resumable(std::size_t i) const { return campaign::resumable(cp_.cases[i], partial_dir(i)); }

// Another process runs the case now (a Slurm task, or a sweep on another
// machine sharing the output): not started here, nothing of it touched, and
// the sweep ends saying so instead of recording it failed (issue 34, defect 5).
void Sweep::skip_running_elsewhere(std::size_t i) {
  elsewhere_[i] = 1;
  say(fmt::format("[sweep] {}: running elsewhere ({} or {} is held: a Slurm task, or a sweep on another machine); "
                  "not started here, its directories left alone",
                  where(i), case_lock_file(cp_, cp_.cases[i]).string(), (partial_dir(i) / "run.lock").string()));
}

void Sweep::launch_case(std::size_t i) {
  const fs::path partial = partial_dir(i);
  std::shared_ptr<io::FileLock> lock = claim_case(cp_, cp_.cases[i]);
  if (!lock) return skip_running_elsewhere(i);
  const bool resume = resumable(i);
  db_->transaction([&] {
    db_->prepare("UPDATE cases SET status = 'running', attempts = attempts + 1, started = ?, finished = NULL, "
                 "wall_seconds = NULL, error = NULL WHERE id = ?")
        .bind(1, epoch_now())
        .bind(2, ids_[i])
        .run();
    event(ids_[i], resume ? "resumed" : "started",
          fmt::format("pid of the sweep {}{}", ::getpid(), resume ? "; from the checkpoint of an interrupted run" : ""));
  });
  status_[i] = CaseStatus::Running;
  Child ch;
  ch.index = i;
  ch.partial = partial;
  ch.log = partial / "run.log";
  ch.t0 = mono_now();
  ch.started = epoch_now();
  ch.lock = std::move(lock);
  try {
    if (resume) {
      ch.pid = spawn(opt_.program, {"run", "--resume", partial.string(), "-q"}, ch.log);
    } else {
      remove_quietly(partial);
      fs::create_directories(partial);
      io::write_file_atomically(partial / "case.toml", case_toml(i));
      ch.pid = spawn(opt_.program,
                     {"run", (partial / "case.toml").string(), "-o", partial.string(), "-q", "-j",
                      std::to_string(cp_.threads_per_case)},
                     ch.log);
    }
  } catch (const Error& e) {
    record_failed(i, fmt::format("could not start the case: {}", e.what()), epoch_now(), 0);
    return;
  }
  running_.push_back(ch);
}

void Sweep::record_done(std::size_t i, const std::string& text, const json& summary, double started, double finished,
                        double wall, const char* ev) {
  campaign::record_done(*db_, cp_, cp_.cases[i], ids_[i], text, summary, started, finished, wall, ev,
                        fmt::format("{:.3f} s", wall));
  status_[i] = CaseStatus::Done;
  if (wall > 0 && cp_.cases[i].cost > 0) {
    rate_wall_ += wall;
    rate_cost_ += cp_.cases[i].cost;
  }
}

void Sweep::record_failed(std::size_t i, const std::string& error, double finished, double wall) {
  campaign::record_failed(*db_, ids_[i], error, finished, wall);
  status_[i] = CaseStatus::Failed;
  ++failed_now_;
  fmt::print(stderr, "[sweep] FAILED {}: {}\n", where(i), printable(error));  // the log's tail, escaped
  std::fflush(stderr);
}

void Sweep::finished_case(const Child& ch, const ExitStatus& st) {
  const std::size_t i = ch.index;
  const double wall = mono_now() - ch.t0;
  const fs::path dir = case_dir(i);
  const bool interrupted = is_interruption(st, stopping_);
  if (st.exited && st.code == 0) {
    std::string why;
    if (auto s = read_summary(ch.partial, &why)) {
      remove_quietly(dir);
      std::error_code ec;
      fs::rename(ch.partial, dir, ec);
      if (ec) {
        record_failed(i, fmt::format("cannot rename {} to {}: {}", ch.partial.string(), dir.string(), ec.message()),
                      epoch_now(), wall);
        return;
      }
      record_done(i, s->first, s->second, ch.started, epoch_now(), wall, "done");
      ++done_now_;
      const auto n = numbers_of(s->second);
      if (n.F_D)
        say(fmt::format("[sweep] done {} in {}: F_D = {:.4g} ± {:.2g}, F_L = {:.4g} ± {:.2g}, N = {:.3g}{}", where(i),
                        duration_text(wall), *n.F_D, n.F_D_err.value_or(0), n.F_L.value_or(0),
                        n.F_L_err.value_or(0), n.N.value_or(0),
                        n.steady.value_or(0) ? "" : " (steady state not reached)"));
      else
        say(fmt::format("[sweep] done {} in {} (no statistics: run too short)", where(i), duration_text(wall)));
      return;
    }
    const fs::path failed = dir.string() + ".failed";
    remove_quietly(failed);
    std::error_code ec;
    fs::rename(ch.partial, failed, ec);
    record_failed(i, fmt::format("the run exited 0 but {}; log: {}", why, (failed / "run.log").string()), epoch_now(),
                  wall);
    return;
  }
  if (run::run_dir_busy(ch.partial)) {
    // Our run was refused its directory: a run of a dragdem that takes no
    // case lock (an older Slurm task) began there after the claim. Its files are its own.
    db_->transaction([&] {
      db_->prepare("UPDATE cases SET status = 'pending', started = NULL WHERE id = ?").bind(1, ids_[i]).run();
      event(ids_[i], "elsewhere", "another process runs the case in " + ch.partial.string());
    });
    status_[i] = CaseStatus::Pending;
    return skip_running_elsewhere(i);
  }
  if (interrupted) {
    const bool keep = resumable(i);
    if (!keep) remove_quietly(ch.partial);
    db_->transaction([&] {
      db_->prepare("UPDATE cases SET status = 'pending', started = NULL WHERE id = ?").bind(1, ids_[i]).run();
      event(ids_[i], "interrupted", st.describe() + (keep ? "; its checkpoint is kept and the case resumes from it" : ""));
    });
    status_[i] = CaseStatus::Pending;
    if (!stopping_) begin_stop(st.exited ? SIGINT : st.signal, fmt::format("case {} was stopped ({})", where(i), st.describe()));
    return;
  }
  const fs::path failed = dir.string() + ".failed";
  remove_quietly(failed);
  std::error_code ec;
  fs::rename(ch.partial, failed, ec);
  const fs::path log = ec ? ch.log : failed / "run.log";
  record_failed(i, fmt::format("dragdem run: {}; log {}:\n{}", st.describe(), log.string(), tail_of(log)),
                epoch_now(), wall);
}

void Sweep::finished_prepare(const Child& ch, const ExitStatus& st) {
  auto& bed = beds_[ch.index];
  if (st.exited && st.code == 0 && fs::exists(bed.file)) {
    bed.state = BedState::Ready;
    say(fmt::format("[sweep] bed ready: {} ({})", bed.file.filename().string(), duration_text(mono_now() - ch.t0)));
    return;
  }
  if (is_interruption(st, stopping_)) {
    bed.state = BedState::Missing;
    if (!stopping_) begin_stop(st.exited ? SIGINT : st.signal, fmt::format("the preparation of {} was stopped", bed.file.string()));
    return;
  }
  bed.state = BedState::Failed;
  const std::string error =
      st.exited && st.code == 0
          ? fmt::format("dragdem prepare exited 0 but did not write {}", bed.file.string())
          : fmt::format("the bed could not be prepared (dragdem prepare: {}; log {}):\n{}", st.describe(),
                        ch.log.string(), tail_of(ch.log));
  for (std::size_t i : queue_)
    if (status_[i] == CaseStatus::Pending && bed_of_[i] == static_cast<int>(ch.index)) record_failed(i, error, epoch_now(), 0);
}

void Sweep::begin_stop(int sig, const std::string& why) {
  stopping_ = true;
  stop_signal_ = sig ? sig : SIGTERM;
  stop_deadline_ = mono_now() + 30;
  fmt::print(stderr, "[sweep] {}: stopping {} running case{} (a second Ctrl-C kills them at once)\n", why,
             running_.size(), running_.size() == 1 ? "" : "s");
  std::fflush(stderr);
  for (const auto& ch : running_) ::kill(ch.pid, stop_signal_);
}

void Sweep::progress(bool force) {
  if (opt_.quiet) return;
  const double t = mono_now();
  if (!force && t - last_progress_ < 30) return;
  last_progress_ = t;
  int done = 0, failed = 0, left = 0, running = 0;
  double left_cost = 0;
  for (std::size_t i = 0; i < status_.size(); ++i) {
    if (status_[i] == CaseStatus::Done) ++done;
    else if (status_[i] == CaseStatus::Failed) ++failed;
    else if (status_[i] == CaseStatus::Running) ++running;
    else {
      ++left;
      left_cost += cp_.cases[i].cost;
    }
  }
  std::string eta = "ETA after the first case";
  if (rate_cost_ > 0) {
    const double rate = rate_wall_ / rate_cost_;  // wall seconds per estimated grain-step
    double work = left_cost * rate;
    for (const auto& ch : running_)
      if (!ch.prepare) work += std::max(0.0, cp_.cases[ch.index].cost * rate - (t - ch.t0));
    eta = fmt::format("ETA {}", duration_text(work / jobs_));
  }
  int preparing = 0;
  std::vector<std::string> pours;  // how far each pour is: a large bed settles for an hour
  for (const auto& ch : running_)
    if (ch.prepare) {
      ++preparing;
      if (const auto pt = pour_time_of(tail_of(ch.log, 1, 400))) pours.push_back(fmt::format("{:.0f}", *pt));
    }
  const std::string beds =
      !preparing ? ""
                 : fmt::format(", {} bed{} preparing{}", preparing, preparing == 1 ? "" : "s",
                               pours.empty() ? "" : fmt::format(" (pour at t = {})", fmt::join(pours, ", ")));
  say(fmt::format("[sweep] {}: {}/{} done, {} running, {} left, {} failed{} | {} (elapsed {})", cp_.name, done,
                  status_.size(), running, left, failed, beds, eta, duration_text(t - t_start_)));
}

void Sweep::announce() {
  int missing = 0;
  for (const auto& b : beds_) missing += b.state == BedState::Missing;
  say(fmt::format("[sweep] {}: {} cases ({} done, {} failed, {} to run), {} bed{} to prepare; {} job{} x {} "
                  "thread{}; database {}",
                  cp_.name, cp_.cases.size(), count(CaseStatus::Done), count(CaseStatus::Failed), queue_.size(),
                  missing, missing == 1 ? "" : "s", jobs_, jobs_ == 1 ? "" : "s", cp_.threads_per_case,
                  cp_.threads_per_case == 1 ? "" : "s", cp_.database().string()));
}

// Collects the children that ended; true if any did.
bool Sweep::reap() {
  bool changed = false;
  for (std::size_t k = 0; k < running_.size();) {
    if (auto st = poll_child(running_[k].pid)) {
      const Child ch = running_[k];
      running_.erase(running_.begin() + static_cast<long>(k));
      if (ch.prepare) finished_prepare(ch, *st);
      else finished_case(ch, *st);
      changed = true;
    } else {
      ++k;
    }
  }
  return changed;
}

// The first signal stops the children gently; a second, or 30 s, kills them.
void Sweep::handle_signals() {
  if (g_signal && !stopping_) begin_stop(g_signal, fmt::format("interrupted ({})", ::strsignal(g_signal)));
  if (stopping_ && !killed_ && (g_signals >= 2 || mono_now() > stop_deadline_)) {
    for (const auto& ch : running_) ::kill(ch.pid, SIGKILL);
    killed_ = true;
  }
}

bool Sweep::waits_for_shared_pour(std::size_t b) const {
  const std::string& base = cp_.cases[beds_[b].first_case].base_bed_file;
  if (base.empty() || fs::exists(base)) return false;
  return std::any_of(beds_.begin(), beds_.end(), [&](const Bed& o) {
    return o.state == BedState::Preparing && cp_.cases[o.first_case].base_bed_file == base;
  });
}

// Down the queue (the most expensive case first, or grid by grid: campaign.order): the first pending case
// whose bed is ready runs. Only when no pending case has a ready bed is the
// bed of the first case waiting for one prepared, so the beds in hand are
// used up before another is poured. Beds are not kept in the repository and
// a fresh clone (or a new session) pours them again: a sweep stopped at any
// point leaves at most about `jobs` beds with cases still to run, not one
// for every expensive case it started. `next`: queue_ before this index has
// been launched or failed.
void Sweep::launch_ready(std::size_t& next) {
  while (!stopping_ && static_cast<int>(running_.size()) < jobs_) {
    const auto waiting = [&](std::size_t i) { return status_[i] == CaseStatus::Pending && !elsewhere_[i]; };
    while (next < queue_.size() && !waiting(queue_[next])) ++next;
    std::optional<std::size_t> ready, to_pour;
    int pour_grid = 0;  // the grid of the case whose bed is to_pour
    for (std::size_t q = next; q < queue_.size() && !ready; ++q) {
      const std::size_t i = queue_[q];
      if (!waiting(i)) continue;
      // In grid order a later grid's ready case does not hold back an earlier grid's bed.
      if (to_pour && cp_.order == CaseOrder::Grids && cp_.cases[i].grid > pour_grid) break;
      const int b = bed_of_[i];
      const BedState bed = b < 0 ? BedState::Ready : beds_[static_cast<std::size_t>(b)].state;
      if (bed == BedState::Ready) ready = i;
      else if (bed == BedState::Missing && !to_pour && !waits_for_shared_pour(static_cast<std::size_t>(b))) {
        to_pour = static_cast<std::size_t>(b);
        pour_grid = cp_.cases[i].grid;
      }
    }
    if (ready) launch_case(*ready);
    else if (to_pour) launch_prepare(*to_pour);
    else break;
  }
}

// The closing line and the exit code: 128 + signal when stopped, 2 when a
// case failed, kRunningElsewhere when cases were left to other processes.
int Sweep::finish() {
  const int done = count(CaseStatus::Done), failed = count(CaseStatus::Failed), left = count(CaseStatus::Pending);
  int elsewhere = 0;
  for (std::size_t i = 0; i < status_.size(); ++i) elsewhere += elsewhere_[i] && status_[i] == CaseStatus::Pending;
  const std::string others =
      !elsewhere ? ""
                 : fmt::format("; {} case{} running elsewhere (a Slurm task, or a sweep on another machine) {} not "
                               "started here",
                               elsewhere, elsewhere == 1 ? "" : "s", elsewhere == 1 ? "was" : "were");
  const double elapsed = mono_now() - t_start_;
  if (stopping_) {
    fmt::print(stderr,
               "[sweep] {}: stopped after {}: {} of {} cases done, {} left, {} failed. Run the same command again to "
               "resume: dragdem sweep {}\n",
               cp_.name, duration_text(elapsed), done, status_.size(), left, failed, cp_.file.string());
    std::fflush(stderr);
    return 128 + stop_signal_;
  }
  if (failed > 0) {
    fmt::print(stderr,
               "[sweep] {}: {} of {} cases done, {} FAILED (their errors are in the database's cases.error and in "
               "<case>.failed/run.log); run the same command again to retry them{}\n",
               cp_.name, done, status_.size(), failed, others);
    std::fflush(stderr);
    return 2;
  }
  if (elsewhere) {
    fmt::print(stderr, "[sweep] {}: {} of {} cases done{}: run the same command again (or --collect, for Slurm "
               "tasks) once they end\n",
               cp_.name, done, status_.size(), others);
    std::fflush(stderr);
    return kRunningElsewhere;
  }
  say(fmt::format("[sweep] {}: all {} cases done ({} in this sweep, {}); database {}", cp_.name, status_.size(),
                  done_now_, duration_text(elapsed), cp_.database().string()));
  return 0;
}

int Sweep::run() {
  if (opt_.program.empty()) throw Error("dragdem sweep: no program to run the cases with");
  if (::access(opt_.program.c_str(), X_OK) != 0)
    throw Error(fmt::format("dragdem sweep: cannot execute '{}'", opt_.program.string()));
  int cores = static_cast<int>(std::thread::hardware_concurrency());
  if (cores <= 0) cores = 1;
  jobs_ = opt_.jobs > 0 ? opt_.jobs : cp_.jobs > 0 ? cp_.jobs : std::max(1, cores / cp_.threads_per_case);

  rows_ = check_compatible(cp_);  // before anything is written
  reusable_ = find_reusable(cp_);
  SignalGuard guard;
  open_database();
  requeue_unsteady();
  recover();
  take_reusable();
  plan();
  t_start_ = mono_now();
  last_progress_ = t_start_;
  announce();
  std::size_t next = 0;
  for (;;) {
    const bool changed = reap();
    handle_signals();
    launch_ready(next);
    progress(changed);
    if (running_.empty()) break;
    ::usleep(50'000);
  }
  return finish();
}

}  // namespace

int run_sweep(const std::filesystem::path& campaign_file, const SweepOptions& opt) {
  Sweep s(load_campaign(campaign_file), opt);
  return s.run();
}

std::optional<double> pour_time_of(const std::string& last_log_line) {
  static const std::regex settling(R"(^\[prepare\] settling: t = ([0-9]+(\.[0-9]*)?))");
  std::smatch m;
  if (!std::regex_search(last_log_line, m, settling)) return std::nullopt;
  return std::stod(m[1].str());
}

}  // namespace dragdem::campaign

// dragdem sweep: run (or resume) a campaign. One event loop in the parent
// starts `dragdem run` for each pending case, and `dragdem prepare` for a
// bed that is not cached yet just before its first case, up to `jobs`
// children at once, and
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
#include <set>
#include <thread>

#include "campaign/campaign.hpp"
#include "campaign/database.hpp"
#include "campaign/process.hpp"
#include "core/error.hpp"
#include "fmt/format.h"
#include "io/atomic_file.hpp"
#include "nlohmann/json.hpp"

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

double epoch_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}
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

// The numbers of a run's summary that the cases table keeps.
struct SummaryNumbers {
  std::optional<double> F_D, F_D_err, F_L, F_L_err, N, N_err, torque, torque_err, depth;
  std::optional<std::int64_t> steady;
  double wall = 0;
};

SummaryNumbers numbers_of(const json& s) {
  SummaryNumbers n;
  auto est = [&](const char* key, std::optional<double>& mean, std::optional<double>& err) {
    if (!s.contains("means") || !s["means"].is_object() || !s["means"].contains(key)) return;
    const auto& e = s["means"][key];
    if (e.contains("mean") && e["mean"].is_number()) mean = e["mean"].get<double>();
    if (e.contains("stderr") && e["stderr"].is_number()) err = e["stderr"].get<double>();
  };
  est("F_D", n.F_D, n.F_D_err);
  est("F_L", n.F_L, n.F_L_err);
  est("N", n.N, n.N_err);
  est("torque", n.torque, n.torque_err);
  if (s.contains("depth") && s["depth"].is_number()) n.depth = s["depth"].get<double>();
  if (s.contains("steady_state") && s["steady_state"].is_object() && s["steady_state"].contains("reached"))
    n.steady = s["steady_state"]["reached"].get<bool>() ? 1 : 0;
  if (s.contains("wall_seconds") && s["wall_seconds"].is_number()) n.wall = s["wall_seconds"].get<double>();
  return n;
}

// A finished run directory's summary, or nothing if it is not a complete, successful run.
std::optional<std::pair<std::string, json>> read_summary(const fs::path& dir, std::string* why = nullptr) {
  const fs::path f = dir / "summary.json";
  try {
    if (!fs::exists(f)) {
      if (why) *why = fmt::format("{} is missing", f.string());
      return std::nullopt;
    }
    std::string text = io::read_file(f);
    json j = json::parse(text);
    if (j.value("status", "") != "ok") {
      if (why) *why = fmt::format("{} has status \"{}\"", f.string(), j.value("status", ""));
      return std::nullopt;
    }
    return std::make_pair(std::move(text), std::move(j));
  } catch (const std::exception& e) {
    if (why) *why = fmt::format("cannot read {}: {}", f.string(), e.what());
    return std::nullopt;
  }
}

class Lock {
 public:
  explicit Lock(const fs::path& file) {
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd_ < 0) throw Error(fmt::format("cannot open the lock file '{}': {}", file.string(), std::strerror(errno)));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw Error(fmt::format("another `dragdem sweep` is running this campaign (it holds {}); wait for it, or stop "
                              "it and run the same command again",
                              file.string()));
    }
    const std::string pid = fmt::format("{}\n", ::getpid());
    if (::ftruncate(fd_, 0) == 0) {
      [[maybe_unused]] auto w = ::write(fd_, pid.data(), pid.size());
    }
  }
  ~Lock() { ::close(fd_); }
  Lock(const Lock&) = delete;
  Lock& operator=(const Lock&) = delete;

 private:
  int fd_ = -1;
};

struct Row {
  std::int64_t id = 0;
  std::string status, spec;  // status as the database writes it (messages quote it)
};

// A case's state; the database holds it as text (its CHECK names the four).
enum class CaseStatus { Pending, Running, Done, Failed };

const char* to_string(CaseStatus s) {
  switch (s) {
    case CaseStatus::Pending: return "pending";
    case CaseStatus::Running: return "running";
    case CaseStatus::Done: return "done";
    case CaseStatus::Failed: return "failed";
  }
  return "?";
}

CaseStatus case_status(const std::string& text) {
  for (auto s : {CaseStatus::Pending, CaseStatus::Running, CaseStatus::Done, CaseStatus::Failed})
    if (text == to_string(s)) return s;
  throw Error(fmt::format("internal: case status '{}' in the database", text));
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
  };

  void check_compatible();
  void open_database();
  void recover();
  void plan();
  void launch_case(std::size_t i);
  void launch_prepare(std::size_t b);
  void finished_case(const Child& ch, const ExitStatus& st);
  void finished_prepare(const Child& ch, const ExitStatus& st);
  void record_done(std::size_t i, const std::string& text, const json& summary, double started, double finished,
                   double wall, const char* event);
  void record_failed(std::size_t i, const std::string& error, double finished, double wall);
  void update_results(std::size_t i);
  void event(std::optional<std::int64_t> case_id, const std::string& ev, const std::string& detail);
  void begin_stop(int sig, const std::string& why);
  void progress(bool force);
  void announce();
  bool reap();
  void handle_signals();
  void launch_ready(std::size_t& next);
  int finish();
  int count(CaseStatus s) const { return static_cast<int>(std::count(status_.begin(), status_.end(), s)); }
  std::string where(std::size_t i) const { return case_label(cp_.cases[i]); }
  fs::path case_dir(std::size_t i) const { return cp_.output / cp_.cases[i].dir; }
  fs::path partial_dir(std::size_t i) const { return case_dir(i).string() + ".partial"; }
  std::string case_toml(std::size_t i) const {
    return fmt::format("# case {} of campaign {} ({}), written by dragdem sweep\n{}", case_label(cp_.cases[i]),
                       cp_.name, cp_.file.string(), cp_.cases[i].config_toml);
  }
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
  std::unique_ptr<Lock> lock_;
  std::map<std::string, Row> rows_;  // by dir, from the database at start
  std::vector<std::int64_t> ids_;    // database id of each case
  std::vector<CaseStatus> status_;   // of each case
  std::vector<Bed> beds_;
  std::vector<int> bed_of_;          // bed index of each case (-1: none to prepare)
  std::vector<std::size_t> queue_;   // pending cases, most expensive first
  std::vector<Child> running_;
  bool stopping_ = false;
  int stop_signal_ = 0;
  bool killed_ = false;
  double stop_deadline_ = 0, last_progress_ = 0, t_start_ = 0;
  int done_now_ = 0, failed_now_ = 0;
  double rate_wall_ = 0, rate_cost_ = 0;  // wall seconds and estimated grain-steps of finished cases
};

// The file's cases against the database's: a resume may add cases (a new
// velocity, more replicas) but must not drop any, nor change what one runs.
void Sweep::check_compatible() {
  const fs::path file = cp_.database();
  if (!fs::exists(file)) return;
  Database db(file, false);
  if (!db.has_table("cases")) return;  // created but never filled (killed at once): start afresh
  auto st = db.prepare("SELECT id, dir, status, case_spec FROM cases");
  while (st.step()) rows_[st.text(1)] = Row{st.integer(0), st.text(2), st.text(3)};
  std::set<std::string> in_file;
  for (const auto& c : cp_.cases) {
    in_file.insert(c.dir);
    auto it = rows_.find(c.dir);
    if (it == rows_.end() || it->second.spec == c.spec) continue;
    throw Error(fmt::format(
        "{}: the campaign file no longer matches its database {}: case {} ({}) was set up differently: {}. Restore "
        "the campaign file, or give the changed campaign its own campaign.output",
        cp_.file.string(), file.string(), case_label(c), it->second.status, spec_difference(it->second.spec, c.spec)));
  }
  std::vector<std::string> gone;
  for (const auto& [dir, row] : rows_)
    if (!in_file.count(dir)) gone.push_back(fmt::format("{} ({})", dir, row.status));
  if (!gone.empty())
    throw Error(fmt::format("{}: the campaign file no longer matches its database {}: {} case{} of the database {} "
                            "not in the file, e.g. {}. Restore the campaign file (a resume may add cases, not remove "
                            "them), or give the changed campaign its own campaign.output",
                            cp_.file.string(), file.string(), gone.size(), gone.size() == 1 ? "" : "s",
                            gone.size() == 1 ? "is" : "are", gone.front()));
}

void Sweep::event(std::optional<std::int64_t> case_id, const std::string& ev, const std::string& detail) {
  auto st = db_->prepare("INSERT INTO events(case_id, time, event, detail) VALUES(?, ?, ?, ?)");
  if (case_id) st.bind(1, *case_id);
  else st.bind_null(1);
  st.bind(2, epoch_now()).bind(3, ev).bind(4, detail).run();
}

void Sweep::open_database() {
  fs::create_directories(cp_.output);
  lock_ = std::make_unique<Lock>(cp_.output / "campaign.lock");
  db_ = std::make_unique<Database>(cp_.database(), true);
  int added = 0;
  db_->transaction([&] {
    create_schema(*db_);
    auto meta = db_->prepare("INSERT OR REPLACE INTO meta(key, value) VALUES(?, ?)");
    auto put = [&](const std::string& k, const std::string& v) {
      meta.reset();
      meta.bind(1, k).bind(2, v).run();
    };
    put("campaign_toml", cp_.text);
    put("name", cp_.name);
    put("analysis", analysis_json(cp_.analysis));
    put("campaign_file", fs::absolute(cp_.file).lexically_normal().string());
    put("replicas", std::to_string(cp_.replicas));
    put("schema_version", "1");
    db_->exec(fmt::format("INSERT OR IGNORE INTO meta(key, value) VALUES('created', '{}')", iso_utc_now()));
    auto ins = db_->prepare(
        "INSERT INTO cases(series, shape, mu, velocity, depth, replica, status, dir, case_spec, bed_key, cost) "
        "VALUES(?, ?, ?, ?, ?, ?, 'pending', ?, ?, ?, ?)");
    for (const auto& c : cp_.cases) {
      if (rows_.count(c.dir)) continue;
      ins.reset();
      ins.bind(1, c.series).bind(2, c.shape).bind(3, c.mu).bind(4, c.velocity).bind(5, c.depth).bind(6, c.replica);
      ins.bind(7, c.dir).bind(8, c.spec).bind(9, c.bed_key).bind(10, c.cost).run();
      ++added;
    }
  });
  if (!rows_.empty() && added > 0) say(fmt::format("[sweep] {}: {} new cases added to the campaign", cp_.name, added));
  rows_.clear();
  auto st = db_->prepare("SELECT id, dir, status, case_spec FROM cases");
  while (st.step()) rows_[st.text(1)] = Row{st.integer(0), st.text(2), st.text(3)};
  ids_.resize(cp_.cases.size());
  status_.resize(cp_.cases.size());
  for (std::size_t i = 0; i < cp_.cases.size(); ++i) {
    const auto& r = rows_.at(cp_.cases[i].dir);
    ids_[i] = r.id;
    status_[i] = case_status(r.status);
  }
}

// A sweep that was killed left 'running' rows and .partial directories:
// a case whose directory is complete is kept, the others run again.
void Sweep::recover() {
  int reset = 0, adopted = 0, retried = 0, missing = 0;
  for (std::size_t i = 0; i < cp_.cases.size(); ++i) {
    const fs::path dir = case_dir(i);
    const fs::path partial = dir.string() + ".partial", failed = dir.string() + ".failed";
    if (status_[i] == CaseStatus::Done) {
      missing += !fs::is_directory(dir);
      continue;
    }
    if (status_[i] == CaseStatus::Running) {
      std::string text;
      if (auto s = read_summary(dir)) {
        // Killed after the rename but before the database heard of it.
        const auto n = numbers_of(s->second);
        record_done(i, s->first, s->second, epoch_now() - n.wall, epoch_now(), n.wall, "adopted");
        ++adopted;
        remove_quietly(partial);
        continue;
      }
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
    if (status_[i] == CaseStatus::Pending) {
      if (!resumable(i)) remove_quietly(partial);
      remove_quietly(failed);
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
  if (adopted) say(fmt::format("[sweep] {}: {} case{} that finished as the last sweep stopped recorded", cp_.name,
                               adopted, adopted == 1 ? "" : "s"));
  if (retried) say(fmt::format("[sweep] {}: {} failed case{} will run again", cp_.name, retried, retried == 1 ? "" : "s"));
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
  std::stable_sort(queue_.begin(), queue_.end(),
                   [&](std::size_t a, std::size_t b) { return cp_.cases[a].cost > cp_.cases[b].cost; });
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
  ch.pid = spawn(opt_.program, {"prepare", toml.string(), "-q", "-j", std::to_string(cp_.threads_per_case)}, log);
  bed.state = BedState::Preparing;
  running_.push_back(ch);
  int users = 0;
  for (std::size_t i = 0; i < bed_of_.size(); ++i) users += bed_of_[i] == static_cast<int>(b);
  say(fmt::format("[sweep] preparing bed {} ({}, mu = {}, depth {}, seed {}) for {} case{}", bed.file.filename().string(),
                  c.shape, c.mu, c.depth, c.config.run.seed, users, users == 1 ? "" : "s"));
}

// An interrupted case whose run left a checkpoint of this very case (its
// case.toml resolves to the case's configuration): it
// continues from there (dragdem run --resume, bit-identical to an
// uninterrupted run) instead of starting again.
bool Sweep::resumable(std::size_t i) const {
  const fs::path partial = partial_dir(i);
  std::error_code ec;
  if (!fs::exists(partial / "checkpoint.ckpt", ec) || !fs::exists(partial / "case.toml", ec)) return false;
  // The same case, read by this binary: a key added since fills in its
  // default, so a newer dragdem still continues an older one's run.
  try {
    const auto c = config::parse_config(io::read_file(partial / "case.toml"), (partial / "case.toml").string());
    return config::to_toml(c) == cp_.cases[i].config_toml;
  } catch (const Error&) {
    return false;
  }
}

void Sweep::launch_case(std::size_t i) {
  const fs::path partial = partial_dir(i);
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

void Sweep::update_results(std::size_t i) {
  const auto& c = cp_.cases[i];
  auto st = db_->prepare(
      "SELECT F_D, F_D_err, F_L, F_L_err, N, N_err, torque, torque_err, depth_achieved, steady FROM cases "
      "WHERE series = ? AND shape = ? AND mu = ? AND velocity = ? AND depth = ? AND status = 'done'");
  st.bind(1, c.series).bind(2, c.shape).bind(3, c.mu).bind(4, c.velocity).bind(5, c.depth);
  std::vector<double> m[4], e[4];
  double depth = 0;
  int n = 0, ndepth = 0;
  std::optional<std::int64_t> steady;
  while (st.step()) {
    ++n;
    for (int k = 0; k < 4; ++k)
      if (!st.is_null(2 * k)) {
        m[k].push_back(st.real(2 * k));
        e[k].push_back(st.is_null(2 * k + 1) ? 0.0 : st.real(2 * k + 1));
      }
    if (!st.is_null(8)) {
      depth += st.real(8);
      ++ndepth;
    }
    if (!st.is_null(9)) steady = steady ? std::min(*steady, st.integer(9)) : st.integer(9);
  }
  auto ins = db_->prepare(
      "INSERT OR REPLACE INTO results(series, shape, mu, velocity, depth, replicas, replicas_done, F_D, F_D_err, F_L, "
      "F_L_err, N, N_err, torque, torque_err, depth_achieved, steady) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
      "?, ?, ?, ?)");
  ins.bind(1, c.series).bind(2, c.shape).bind(3, c.mu).bind(4, c.velocity).bind(5, c.depth);
  ins.bind(6, cp_.replicas).bind(7, n);
  for (int k = 0; k < 4; ++k) {
    if (m[k].empty()) {
      ins.bind_null(8 + 2 * k).bind_null(9 + 2 * k);
    } else {
      const auto cb = combine_replicas(m[k], e[k]);
      ins.bind(8 + 2 * k, cb.mean).bind(9 + 2 * k, cb.err);
    }
  }
  if (ndepth) ins.bind(16, depth / ndepth);
  else ins.bind_null(16);
  if (steady) ins.bind(17, *steady);
  else ins.bind_null(17);
  ins.run();
}

void Sweep::record_done(std::size_t i, const std::string& text, const json& summary, double started, double finished,
                        double wall, const char* ev) {
  const auto n = numbers_of(summary);
  db_->transaction([&] {
    auto st = db_->prepare(
        "UPDATE cases SET status = 'done', error = NULL, started = ?, finished = ?, wall_seconds = ?, summary = ?, "
        "F_D = ?, F_D_err = ?, F_L = ?, F_L_err = ?, N = ?, N_err = ?, torque = ?, torque_err = ?, "
        "depth_achieved = ?, steady = ? WHERE id = ?");
    st.bind(1, started).bind(2, finished).bind(3, wall).bind(4, text);
    st.bind(5, n.F_D).bind(6, n.F_D_err).bind(7, n.F_L).bind(8, n.F_L_err).bind(9, n.N).bind(10, n.N_err);
    st.bind(11, n.torque).bind(12, n.torque_err).bind(13, n.depth);
    if (n.steady) st.bind(14, *n.steady);
    else st.bind_null(14);
    st.bind(15, ids_[i]).run();
    event(ids_[i], ev, fmt::format("{:.3f} s", wall));
    update_results(i);
  });
  // Fold the write-ahead log into the database file at once, so that the
  // file alone (committed, copied) holds every finished case.
  db_->exec("PRAGMA wal_checkpoint(PASSIVE)");
  status_[i] = CaseStatus::Done;
  if (wall > 0 && cp_.cases[i].cost > 0) {
    rate_wall_ += wall;
    rate_cost_ += cp_.cases[i].cost;
  }
}

void Sweep::record_failed(std::size_t i, const std::string& error, double finished, double wall) {
  db_->transaction([&] {
    db_->prepare("UPDATE cases SET status = 'failed', error = ?, finished = ?, wall_seconds = ? WHERE id = ?")
        .bind(1, error)
        .bind(2, finished)
        .bind(3, wall)
        .bind(4, ids_[i])
        .run();
    event(ids_[i], "failed", error.substr(0, 500));
  });
  status_[i] = CaseStatus::Failed;
  ++failed_now_;
  fmt::print(stderr, "[sweep] FAILED {}: {}\n", where(i), error);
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
  for (const auto& ch : running_) preparing += ch.prepare ? 1 : 0;
  say(fmt::format("[sweep] {}: {}/{} done, {} running, {} left, {} failed{} | {} (elapsed {})", cp_.name, done,
                  status_.size(), running, left, failed,
                  preparing ? fmt::format(", {} bed{} preparing", preparing, preparing == 1 ? "" : "s") : "", eta,
                  duration_text(t - t_start_)));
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

// Down the queue (the most expensive case first): the first pending case
// whose bed is ready runs; a missing bed on the way is prepared first. Beds
// come just before the cases that need them, so cases start at once and a
// sweep stopped early has poured no bed it did not use (beds are not kept
// in the repository; a fresh clone pours them again). `next`: queue_ before
// this index has been launched or failed.
void Sweep::launch_ready(std::size_t& next) {
  while (!stopping_ && static_cast<int>(running_.size()) < jobs_) {
    bool launched = false;
    while (next < queue_.size() && status_[queue_[next]] != CaseStatus::Pending) ++next;
    for (std::size_t q = next; q < queue_.size() && !launched; ++q) {
      const std::size_t i = queue_[q];
      if (status_[i] != CaseStatus::Pending) continue;
      const int b = bed_of_[i];
      const BedState bed = b < 0 ? BedState::Ready : beds_[static_cast<std::size_t>(b)].state;
      if (bed == BedState::Missing) launch_prepare(static_cast<std::size_t>(b));
      else if (bed == BedState::Ready) launch_case(i);
      launched = bed == BedState::Missing || bed == BedState::Ready;
    }
    if (!launched) break;
  }
}

// The closing line and the exit code: 128 + signal when stopped, 2 when a case failed.
int Sweep::finish() {
  const int done = count(CaseStatus::Done), failed = count(CaseStatus::Failed), left = count(CaseStatus::Pending);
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
               "<case>.failed/run.log); run the same command again to retry them\n",
               cp_.name, done, status_.size(), failed);
    std::fflush(stderr);
    return 2;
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

  check_compatible();  // before anything is written
  SignalGuard guard;
  open_database();
  recover();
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

}  // namespace dragdem::campaign

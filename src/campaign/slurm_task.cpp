#include "campaign/slurm_task.hpp"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>

#include "campaign/case_lock.hpp"
#include "campaign/process.hpp"
#include "campaign/records.hpp"
#include "core/error.hpp"
#include "fmt/format.h"
#include "io/atomic_file.hpp"
#include "nlohmann/json.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dragdem::campaign {
namespace {

constexpr TaskOutcome kOutcomes[] = {TaskOutcome::Running, TaskOutcome::Interrupted, TaskOutcome::Done,
                                     TaskOutcome::Failed};

// SIGUSR1: Slurm's warning, which only the task's shell gets (--signal=B:)
// and passes on: the run is told to stop here. SIGTERM, SIGINT, SIGHUP:
// Slurm (scancel, the time limit) and a terminal signal every process of
// the job or group, the run included; passing them on too would make the
// run's second signal, on which it exits without its checkpoint.
volatile std::sig_atomic_t g_warned = 0;
volatile std::sig_atomic_t g_stop = 0;
void task_on_signal(int s) {
  if (s == SIGUSR1) g_warned = 1;
  else g_stop = s;
}

void install_task_handlers() {
  struct sigaction sa {};
  sa.sa_handler = task_on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  for (int s : {SIGUSR1, SIGTERM, SIGINT, SIGHUP}) sigaction(s, &sa, nullptr);
}

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}

// Slurm's name of this task: "<array job>_<task>", or the job id.
std::string slurm_job_name() {
  const std::string array = env_or("SLURM_ARRAY_JOB_ID", "");
  if (!array.empty()) return array + "_" + env_or("SLURM_ARRAY_TASK_ID", "?");
  return env_or("SLURM_JOB_ID", "");
}

double mono_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void remove_quietly(const fs::path& p) {
  std::error_code ec;
  fs::remove_all(p, ec);
}

// Starts the run (or its continuation) in `partial`; its output in run.log.
pid_t start_run(const Campaign& cp, const Case& c, const fs::path& partial, int threads, const fs::path& program,
                bool resume) {
  if (resume) return spawn(program, {"run", "--resume", partial.string(), "-q"}, partial / "run.log");
  remove_quietly(partial);
  fs::create_directories(partial);
  io::write_file_atomically(partial / "case.toml", case_toml(cp, c));
  return spawn(program,
               {"run", (partial / "case.toml").string(), "-o", partial.string(), "-q", "-j", std::to_string(threads)},
               partial / "run.log");
}

// Waits for the run, passing Slurm's warning on to it once (as SIGTERM).
ExitStatus wait_run(pid_t pid) {
  bool passed = false;
  for (;;) {
    if (auto st = poll_child(pid)) return *st;
    if (g_warned && !passed) {
      ::kill(pid, SIGTERM);
      passed = true;
    }
    ::usleep(100'000);
  }
}

// The run's end as the result file records it; the directory renamed as
// the sweep renames it (<dir> when done, <dir>.failed when failed).
int conclude(const Case& c, const fs::path& dir, const fs::path& partial, const ExitStatus& st, TaskResult& r) {
  r.finished = epoch_now();
  if (st.exited && st.code == 0) {
    std::string why;
    if (read_summary(partial, &why)) {
      remove_quietly(dir);
      std::error_code ec;
      fs::rename(partial, dir, ec);
      if (!ec) {
        r.outcome = TaskOutcome::Done;
        return 0;
      }
      why = fmt::format("cannot rename {} to {}: {}", partial.string(), dir.string(), ec.message());
    }
    r.outcome = TaskOutcome::Failed;
    r.error = fmt::format("the run exited 0 but {}", why);
    return 2;
  }
  const bool stopped = st.exited ? (st.code == 130 || st.code == 143) : (g_stop != 0 || g_warned != 0);
  if (stopped) {
    r.outcome = TaskOutcome::Interrupted;
    r.checkpoint = resumable(c, partial);
    return kTaskInterrupted;
  }
  const fs::path failed = dir.string() + ".failed";
  remove_quietly(failed);
  std::error_code ec;
  fs::rename(partial, failed, ec);
  const fs::path log = (ec ? partial : failed) / "run.log";
  r.outcome = TaskOutcome::Failed;
  r.error = fmt::format("dragdem run: {}; log {}:\n{}", st.describe(), log.string(), tail_of(log));
  return st.exited && st.code != 0 ? st.code : 2;
}

// A count of the result file (attempts, restarts): an integer from 0 to a
// million, never a value converted past int's range (1e308 was -2147483648).
int count_field(const json& j, const char* key) {
  if (!j.contains(key)) return 0;
  const json& v = j[key];
  if (!v.is_number_integer() || !(v.get<double>() >= 0 && v.get<double>() <= 1e6))
    throw Error(fmt::format("{} = {}: expected an integer from 0 to 1000000", key, v.dump()));
  return static_cast<int>(v.get<std::int64_t>());
}

// A time of the result file (Unix time, or seconds of wall time): finite and >= 0.
double seconds_field(const json& j, const char* key) {
  if (!j.contains(key)) return 0;
  const json& v = j[key];
  if (!v.is_number() || !(v.get<double>() >= 0 && v.get<double>() < 1e12))
    throw Error(fmt::format("{} = {}: expected a number of seconds, finite and >= 0", key, v.dump()));
  return v.get<double>();
}

}  // namespace

const char* to_string(TaskOutcome o) {
  switch (o) {
    case TaskOutcome::Running: return "running";
    case TaskOutcome::Interrupted: return "interrupted";
    case TaskOutcome::Done: return "done";
    case TaskOutcome::Failed: return "failed";
  }
  return "?";
}

fs::path result_file(const Campaign& cp, const Case& c) { return cp.output / (c.dir + ".result.json"); }

std::optional<TaskResult> read_result(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  try {
    const json j = json::parse(io::read_file(file));
    TaskResult r;
    const std::string outcome = j.at("outcome").get<std::string>();
    bool known = false;
    for (auto o : kOutcomes)
      if (outcome == to_string(o)) r.outcome = o, known = true;
    if (!known) throw Error(fmt::format("unknown outcome '{}'", outcome));
    r.dir = j.at("dir").get<std::string>();
    r.job = j.value("job", "");
    r.restarts = count_field(j, "restarts");
    r.attempts = count_field(j, "attempts");
    r.started = seconds_field(j, "started");
    r.finished = seconds_field(j, "finished");
    r.wall = seconds_field(j, "wall_seconds");
    r.checkpoint = j.value("checkpoint", false);
    r.error = j.value("error", "");
    return r;
  } catch (const std::exception& e) {
    throw Error(fmt::format("{}: not a case result file: {}", file.string(), e.what()));
  }
}

void write_result(const fs::path& file, const TaskResult& r) {
  const json j = {{"outcome", to_string(r.outcome)}, {"dir", r.dir},         {"job", r.job},
                  {"restarts", r.restarts},          {"attempts", r.attempts}, {"started", r.started},
                  {"finished", r.finished},          {"wall_seconds", r.wall}, {"checkpoint", r.checkpoint},
                  {"error", r.error}};
  fs::create_directories(file.parent_path());
  io::write_file_atomically(file, j.dump(2) + "\n");
}

int run_slurm_task(const Campaign& cp, const std::string& dir, int threads, const fs::path& program) {
  install_task_handlers();
  const Case* found = nullptr;
  for (const auto& c : cp.cases)
    if (c.dir == dir) found = &c;
  if (!found) throw Error(fmt::format("{}: --run-case {}: the campaign has no such case directory", cp.file.string(), dir));
  const Case& c = *found;
  const fs::path out = cp.output / c.dir, partial = partial_dir_of(cp, c), file = result_file(cp, c);
  // Held to the end, the rename included: a local sweep or a duplicate task
  // running this case keeps its directories, and this task leaves them alone.
  const auto claim = claim_case(cp, c);
  if (!claim) {
    fmt::print(stderr, "dragdem: case {} is run by another process now ({} or {} is held); this task leaves it "
               "alone\n", c.dir, case_lock_file(cp, c).string(), (partial / "run.lock").string());
    return kTaskInterrupted;
  }
  auto prev = read_result(file);
  TaskResult r = prev.value_or(TaskResult{});
  r.dir = c.dir;
  r.job = slurm_job_name();
  r.restarts = std::stoi(env_or("SLURM_RESTART_COUNT", "0"));
  if (read_summary(out)) {  // done before (a duplicate task, or a requeue after the end)
    if (!prev || prev->outcome != TaskOutcome::Done) {
      r.outcome = TaskOutcome::Done;
      if (r.finished == 0) r.finished = epoch_now();
      write_result(file, r);
    }
    return 0;
  }
  const bool resume = resumable(c, partial);
  if (!resume) r.wall = 0, r.started = 0;
  if (r.started == 0) r.started = epoch_now();
  ++r.attempts;
  r.outcome = TaskOutcome::Running;
  r.finished = 0;
  r.error.clear();
  if (!c.bed_file.empty() && !fs::exists(c.bed_file)) {
    r.outcome = TaskOutcome::Failed;
    r.finished = epoch_now();
    r.error = fmt::format("its bed {} was not prepared (see the beds job's log in {})", c.bed_file,
                          (cp.output / "slurm" / "logs").string());
    write_result(file, r);
    return 1;
  }
  remove_quietly(out.string() + ".failed");
  write_result(file, r);
  if (g_stop || g_warned) {  // stopped before the run started: nothing to checkpoint
    r.outcome = TaskOutcome::Interrupted;
    r.finished = epoch_now();
    r.checkpoint = resume;
    write_result(file, r);
    return kTaskInterrupted;
  }
  const double t0 = mono_now();
  const pid_t pid = start_run(cp, c, partial, threads, program, resume);
  const ExitStatus st = wait_run(pid);
  r.wall += mono_now() - t0;
  const int code = conclude(c, out, partial, st, r);
  write_result(file, r);
  return code;
}

}  // namespace dragdem::campaign

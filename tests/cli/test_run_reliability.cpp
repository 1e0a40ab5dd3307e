// A whole `dragdem run` (the real program, as a child process) that cannot
// write its outputs or is stopped by a signal.
//
// DiskFull: a disk that fills up (a file size limit, RLIMIT_FSIZE, set in
// the child before exec with SIGXFSZ at its default, as after `ulimit -f`;
// dragdem ignores it, so write() fails with EFBIG as on a full disk) and an
// output directory that cannot be created or
// written. Each must end with a non-zero exit and a message naming the file,
// and must leave the last complete checkpoint and the outputs as they were,
// so that the run can be resumed once there is room and then ends exactly as
// a run that never failed.
//
// Signals: SIGINT or SIGTERM during the drag stops after the current step
// with a checkpoint and the command that resumes it (exit 130), and the
// resumed run ends exactly as the one that never stopped; a second signal
// exits at once, and the last periodic checkpoint still resumes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "../support/temp_dir.hpp"
#include "../support/text.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

using dragdem::testing::slurp;

void spit(const fs::path& p, const std::string& bytes) {
  ASSERT_TRUE(dragdem::testing::spit(p, bytes)) << "cannot write " << p;
}

struct Result {
  int code = -1;
  bool crashed = false;
  std::string output;
};

std::ostream& operator<<(std::ostream& os, const Result& r) {
  return os << "exit " << r.code << (r.crashed ? " (killed by a signal or timed out)" : "") << ", output:\n"
            << r.output;
}

// A child `dragdem ARGS...` in `cwd`, with an optional file size limit. Its
// stdout and stderr go to a pipe (which no file size limit applies to, so
// that its message is seen whole) that wait() reads, or to the file
// `log_file`.
class Child {
 public:
  Child(const fs::path& cwd, const std::vector<std::string>& args, std::optional<rlim_t> fsize = std::nullopt,
        const std::optional<fs::path>& log_file = std::nullopt) {
    std::vector<std::string> argv{DRAGDEM_CLI};
    argv.insert(argv.end(), args.begin(), args.end());
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      std::vector<char*> cargv;
      for (auto& a : argv) cargv.push_back(a.data());
      cargv.push_back(nullptr);
      const int in = ::open("/dev/null", O_RDONLY);
      if (log_file) {
        const int fd = ::open(log_file->c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (fd < 0 || ::dup2(fd, fds[1]) < 0) ::_exit(126);
      }
      if (in < 0 || ::dup2(fds[1], 1) < 0 || ::dup2(fds[1], 2) < 0 || ::dup2(in, 0) < 0 || ::chdir(cwd.c_str()) != 0)
        ::_exit(126);
      if (fsize) {
        // SIGXFSZ at its default (kill) as a user's shell leaves it after
        // `ulimit -f`: dragdem itself must turn the limit into a write error.
        ::signal(SIGXFSZ, SIG_DFL);
        const rlimit lim{*fsize, *fsize};
        if (::setrlimit(RLIMIT_FSIZE, &lim) != 0) ::_exit(125);
      }
      ::execv(cargv[0], cargv.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    out_ = fds[0];
    ::fcntl(out_, F_SETFL, O_NONBLOCK);
  }
  ~Child() {
    if (out_ >= 0) ::close(out_);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  // True once the child has ended (without reaping it).
  bool ended() {
    drain();
    siginfo_t info{};
    return ::waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOHANG | WNOWAIT) != 0 || info.si_pid != 0;
  }
  // Waits for the child (SIGKILL after `timeout` seconds).
  Result wait(double timeout = 300) {
    Result r;
    if (pid_ <= 0) {
      r.crashed = true;
      return r;
    }
    int st = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (;;) {
      drain();
      const pid_t w = ::waitpid(pid_, &st, WNOHANG);
      if (w == pid_) break;
      if (w < 0) {
        r.crashed = true;
        return r;
      }
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &st, 0);
        r.crashed = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    drain();
    r.output = text_;
    if (WIFSIGNALED(st)) {
      r.crashed = true;
      r.code = 128 + WTERMSIG(st);
    } else if (WIFEXITED(st)) {
      r.code = WEXITSTATUS(st);
    }
    return r;
  }

 private:
  void drain() {
    char buf[4096];
    for (;;) {
      const ssize_t n = out_ >= 0 ? ::read(out_, buf, sizeof buf) : -1;
      if (n <= 0) return;
      text_.append(buf, static_cast<std::size_t>(n));
    }
  }
  pid_t pid_ = -1;
  int out_ = -1;
  std::string text_;
};

// A narrow box of 60 grains and a small disk intruder dragged a long way,
// sampled coarsely (a small series), with a checkpoint every 500 steps.
std::string config_text() {
  return "# written by test_disk_full\n"
         "[run]\nname = \"full\"\nthreads = 1\n"
         "[bed]\nwidth = 12\ngrains = 60\nsettle_max_time = 2\nallow_unsettled = true\ncache = \"beds\"\n"
         "[intruder]\nshape = \"S3\"\nlength_x = 2\nlength_y = 2\ndepth = 2\nvelocity = 1\ntravel = 8\n"
         "[output]\nprogress_every = 0\nsample_interval = 0.01\ncheckpoint_steps = 500\ncheckpoint_every = 0\n";
}

// The names in `dir` that a failed write may leave behind.
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const auto n = e.path().filename().string();
    if (n.find(".tmp-") != std::string::npos || n.rfind(".resume-", 0) == 0) out.push_back(n);
  }
  return out;
}

// A fresh working directory with the configuration c.toml; removed after a
// test that passed, kept (and named) after one that failed.
class RunDir : public ::testing::Test {
 protected:
  void SetUp() override {
    root = dragdem::testing::make_temp_dir("diskfull");
    work = root / "work";
    fs::create_directory(work);
    spit(work / "c.toml", config_text());
  }
  void TearDown() override { dragdem::testing::finish_temp_dir(root, HasFailure()); }

  Result run(const std::vector<std::string>& args, std::optional<rlim_t> fsize = std::nullopt) {
    return Child(work, args, fsize).wait();
  }

  // Starts `run c.toml -o DIR`, SIGKILLs it as soon as its first periodic
  // checkpoint is there (renamed into place, so complete) and returns that
  // checkpoint's bytes.
  std::string killed_after_a_checkpoint(const std::string& dir) {
    Child c(work, {"run", "c.toml", "-o", dir, "-q", "-j", "1"});
    const fs::path ckpt = work / dir / "checkpoint.ckpt";
    const auto t0 = std::chrono::steady_clock::now();
    while (!fs::exists(ckpt) &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 300 && !c.ended())
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    ::kill(c.pid(), SIGKILL);
    const Result r = c.wait();
    EXPECT_TRUE(r.crashed && r.code == 128 + SIGKILL) << "the first run ended before it was killed: " << r;
    EXPECT_TRUE(fs::exists(ckpt)) << r;
    return slurp(ckpt);
  }

  // Starts `run c.toml -o run`, waits for its first periodic checkpoint (the
  // drag loop is running) and sends it `signals`, back to back.
  Result signalled(const std::vector<int>& signals) {
    Child c(work, {"run", "c.toml", "-o", "run", "-q", "-j", "1"});
    const auto t0 = std::chrono::steady_clock::now();
    while (!fs::exists(work / "run" / "checkpoint.ckpt") &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 300 && !c.ended())
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    for (int s : signals) ::kill(c.pid(), s);
    return c.wait();
  }

  fs::path root, work;
};

class DiskFull : public RunDir {};

TEST_F(DiskFull, AFileSizeLimitStopsTheRunAndKeepsTheLastCheckpointAndOutputs) {
  // The uninterrupted run, to compare with at the end.
  const Result straight = run({"run", "c.toml", "-o", "straight", "-q", "-j", "1"});
  ASSERT_EQ(straight.code, 0) << straight;
  const std::string straight_series = slurp(work / "straight" / "series.csv");
  ASSERT_FALSE(straight_series.empty());

  const std::string ckpt = killed_after_a_checkpoint("run");
  ASSERT_FALSE(ckpt.empty());
  const fs::path dir = work / "run";
  const auto before = dragdem::io::decode_checkpoint(ckpt, "the first checkpoint");
  const std::string series = slurp(dir / "series.csv");
  ASSERT_GT(series.size(), 100u);
  ASSERT_LT(series.size() + 2000, ckpt.size()) << "the test needs a series smaller than the checkpoint";

  // 1. The limit lies between the series and the checkpoint: the resumed run
  // rewrites its series, steps on, and cannot write its next checkpoint.
  {
    const rlim_t limit = (series.size() + 1000 + ckpt.size()) / 2;
    const Result r = run({"run", "--resume", "run", "-q"}, limit);
    EXPECT_FALSE(r.crashed) << r;
    EXPECT_EQ(r.code, 1) << r;
    EXPECT_THAT(r.output, HasSubstr("'run/checkpoint.ckpt'")) << r;
    EXPECT_THAT(r.output, HasSubstr("File too large")) << r;
    EXPECT_EQ(slurp(dir / "checkpoint.ckpt"), ckpt) << "the last complete checkpoint was changed";
    EXPECT_NO_THROW(dragdem::io::read_checkpoint(dir / "checkpoint.ckpt"));
    EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
    EXPECT_FALSE(fs::exists(dir / "final.ckpt"));
    EXPECT_GE(slurp(dir / "series.csv").size(), series.size()) << "the series lost rows";
  }
  // 2. The limit is below the series itself: the resume cannot even rewrite
  // the rows the checkpoint saw, and must leave them as they are.
  {
    const std::string series_now = slurp(dir / "series.csv");
    const rlim_t limit = series.size() / 2;
    const Result r = run({"run", "--resume", "run", "-q"}, limit);
    EXPECT_FALSE(r.crashed) << r;
    EXPECT_EQ(r.code, 1) << r;
    EXPECT_THAT(r.output, HasSubstr("run/series.csv: cannot rewrite")) << r;
    EXPECT_THAT(r.output, HasSubstr("File too large")) << r;
    EXPECT_EQ(slurp(dir / "series.csv"), series_now) << "a failed resume changed the series";
    EXPECT_EQ(slurp(dir / "checkpoint.ckpt"), ckpt);
    EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
  }
  // 3. A fresh run that cannot write its bed to the cache: the bed file is
  // named, and no half-written bed is left for a later run to trip on.
  {
    const Result r = run({"run", "c.toml", "-o", "fresh", "-q", "--set", "bed.cache=\"beds2\""}, 4096);
    EXPECT_FALSE(r.crashed) << r;
    EXPECT_NE(r.code, 0) << r;
    EXPECT_THAT(r.output, HasSubstr("beds2/bed-")) << r;
    EXPECT_THAT(r.output, HasSubstr("File too large")) << r;
    if (fs::exists(work / "beds2")) {
      EXPECT_EQ(temporaries(work / "beds2"), std::vector<std::string>{});
      for (const auto& e : fs::directory_iterator(work / "beds2"))
        EXPECT_NE(e.path().extension(), ".ckpt") << e.path();
    }
  }

  // With room again, the same checkpoint resumes and the run ends exactly as
  // the one that never stopped.
  const Result r = run({"run", "--resume", "run", "-q"});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_EQ(slurp(dir / "series.csv"), straight_series);
  EXPECT_FALSE(fs::exists(dir / "checkpoint.ckpt"));
  const auto fin = dragdem::io::read_checkpoint(dir / "final.ckpt");
  EXPECT_GT(fin.step, before.step);
  EXPECT_EQ(fin.step, dragdem::io::read_checkpoint(work / "straight" / "final.ckpt").step);
}

// Issue 34: after a full disk at final.ckpt, --resume said "stopped before its
// first checkpoint". Both messages now say that the drag ended and what brings
// its results back.
TEST_F(DiskFull, AFinalCheckpointThatCannotBeWrittenSaysTheDragEndedAndWhatBringsItBack) {
  const std::vector<std::string> no_checkpoints = {"--set", "output.checkpoint_steps=0"};
  std::vector<std::string> args = {"run", "c.toml", "-o", "straight", "-q"};
  args.insert(args.end(), no_checkpoints.begin(), no_checkpoints.end());
  ASSERT_EQ(run(args).code, 0);
  std::uintmax_t others = 0;
  for (const auto& e : fs::directory_iterator(work / "straight"))
    if (e.path().filename() != "final.ckpt") others = std::max(others, fs::file_size(e.path()));
  const std::uintmax_t final_size = fs::file_size(work / "straight" / "final.ckpt");
  ASSERT_LT(others + 1000, final_size) << "the test needs final.ckpt to be the largest file";
  args[3] = "out";
  const Result r = run(args, (others + final_size) / 2);
  EXPECT_EQ(r.code, 1) << r;
  EXPECT_THAT(r.output, HasSubstr("'out/final.ckpt'")) << r;
  EXPECT_THAT(r.output, HasSubstr("The drag reached its end, but its results are not all written")) << r;
  EXPECT_THAT(r.output, HasSubstr("run it again (it left no checkpoint) with dragdem run out/config.toml -o out "
                                  "--force")) << r;
  const Result resume = run({"run", "--resume", "out", "-q"});
  EXPECT_EQ(resume.code, 1) << resume;
  EXPECT_THAT(resume.output, HasSubstr("or it reached its end and could not write final.ckpt (a full disk?)"));
  EXPECT_EQ(run({"run", "c.toml", "-o", "out", "-q", "--force", "--set", "output.checkpoint_steps=0"}).code, 0);
  EXPECT_EQ(slurp(work / "out" / "series.csv"), slurp(work / "straight" / "series.csv"));
}

TEST_F(DiskFull, AnErrorMessageThatCannotBeWrittenEitherStillEndsInExitCodeOne) {
  // stderr on the full disk too: the message is lost, but the exit code must
  // still say "error" (1), not an abort.
  const fs::path log = root / "stderr.txt";
  const Result r = Child(work, {"run", "c.toml", "-o", "out", "-q"}, rlim_t{0}, log).wait();
  EXPECT_FALSE(r.crashed) << r;
  EXPECT_EQ(r.code, 1) << r;
  EXPECT_EQ(slurp(log), "");
}

TEST_F(DiskFull, AnOutputDirectoryThatCannotBeCreatedIsNamedAndNothingRuns) {
  // A path under a regular file: no directory can be made there, root or not.
  spit(work / "afile", "not a directory\n");
  const Result r = run({"run", "c.toml", "-o", "afile/out", "-q"});
  EXPECT_FALSE(r.crashed) << r;
  EXPECT_EQ(r.code, 1) << r;
  EXPECT_THAT(r.output, HasSubstr("afile/out")) << r;
  EXPECT_EQ(slurp(work / "afile"), "not a directory\n");
}

TEST_F(DiskFull, AnUnwritableRunDirectoryStopsTheResumeAndKeepsTheCheckpoint) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes into a mode 0555 directory";
  const std::string ckpt = killed_after_a_checkpoint("run");
  ASSERT_FALSE(ckpt.empty());
  const fs::path dir = work / "run";
  const std::string series = slurp(dir / "series.csv");
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                           fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  const Result r = run({"run", "--resume", "run", "-q"});
  fs::permissions(dir, fs::perms::owner_all, fs::perm_options::add);
  EXPECT_FALSE(r.crashed) << r;
  EXPECT_EQ(r.code, 1) << r;
  EXPECT_THAT(r.output, HasSubstr("run/series.csv")) << r;
  EXPECT_THAT(r.output, HasSubstr("Permission denied")) << r;
  EXPECT_EQ(slurp(dir / "checkpoint.ckpt"), ckpt);
  EXPECT_EQ(slurp(dir / "series.csv"), series);
  EXPECT_NO_THROW(dragdem::io::read_checkpoint(dir / "checkpoint.ckpt"));
  // And it resumes once it can write.
  const Result again = run({"run", "--resume", "run", "-q"});
  EXPECT_EQ(again.code, 0) << again;
}


class Signals : public RunDir {
 protected:
  void SetUp() override {
    RunDir::SetUp();
    const Result straight = run({"run", "c.toml", "-o", "straight", "-q", "-j", "1"});
    ASSERT_EQ(straight.code, 0) << straight;
    straight_series = slurp(work / "straight" / "series.csv");
  }
  std::string straight_series;
};

TEST_F(Signals, SigintOrSigtermStopsWithACheckpointAndTheResumeEndsAsTheStraightRun) {
  for (int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig == SIGINT ? "SIGINT" : "SIGTERM");
    fs::remove_all(work / "run");
    const Result r = signalled({sig});
    EXPECT_FALSE(r.crashed) << r;
    EXPECT_EQ(r.code, 130) << r;
    EXPECT_THAT(r.output, HasSubstr("stopping after this step")) << r;
    EXPECT_THAT(r.output, HasSubstr("Resume with:\n  dragdem run --resume run")) << r;
    const fs::path dir = work / "run";
    ASSERT_TRUE(fs::exists(dir / "checkpoint.ckpt")) << r;
    const auto ck = dragdem::io::read_checkpoint(dir / "checkpoint.ckpt");
    EXPECT_GT(ck.step, 0);
    EXPECT_THAT(slurp(dir / "summary.json"), HasSubstr("\"status\": \"interrupted\""));
    EXPECT_FALSE(fs::exists(dir / "final.ckpt"));
    const Result again = run({"run", "--resume", "run", "-q"});
    ASSERT_EQ(again.code, 0) << again;
    EXPECT_EQ(slurp(dir / "series.csv"), straight_series);
    EXPECT_FALSE(fs::exists(dir / "checkpoint.ckpt"));
    EXPECT_THAT(slurp(dir / "summary.json"), HasSubstr("\"status\": \"ok\""));
  }
}

TEST_F(Signals, ASecondSignalExitsAtOnceAndTheLastPeriodicCheckpointStillResumes) {
  // Two different signals, so that the kernel cannot merge them into one.
  const Result r = signalled({SIGINT, SIGTERM});
  EXPECT_EQ(r.code, 130) << r;
  EXPECT_THAT(r.output, HasSubstr("second signal, exiting without a checkpoint")) << r;
  EXPECT_THAT(r.output, Not(HasSubstr("Resume with"))) << r;
  const fs::path dir = work / "run";
  ASSERT_TRUE(fs::exists(dir / "checkpoint.ckpt")) << r;
  EXPECT_NO_THROW(dragdem::io::read_checkpoint(dir / "checkpoint.ckpt"));
  const Result again = run({"run", "--resume", "run", "-q"});
  ASSERT_EQ(again.code, 0) << again;
  EXPECT_EQ(slurp(dir / "series.csv"), straight_series);
}

}  // namespace

// A bed's pour stopped by a signal, or killed after its last periodic pour
// checkpoint, is continued by the next `dragdem prepare` of that bed
// (PourResume.* checks that the bed is the same bit for bit).
class PourSignals : public RunDir {
 protected:
  void SetUp() override {
    RunDir::SetUp();
    spit(work / "p.toml", "[run]\nname = \"pour\"\nthreads = 1\n[bed]\nwidth = 12\ngrains = 100\ncache = \"beds\"\n"
                          "[intruder]\nshape = \"S3\"\nlength_x = 2\nlength_y = 2\ndepth = 2\n"
                          "[output]\nprogress_every = 0\ncheckpoint_every = 0.001\n");
  }
  // The pour checkpoints in the bed cache.
  std::vector<fs::path> pours() const {
    std::vector<fs::path> out;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(work / "beds", ec))
      if (e.path().string().ends_with(".pour.ckpt")) out.push_back(e.path());
    return out;
  }
};

TEST_F(PourSignals, AStoppedOrKilledPourIsContinuedByTheNextPreparation) {
  for (int sig : {SIGINT, SIGKILL}) {
    SCOPED_TRACE(sig == SIGINT ? "SIGINT" : "SIGKILL");
    fs::remove_all(work / "beds");
    Child c(work, {"prepare", "p.toml", "-q"});
    const auto t0 = std::chrono::steady_clock::now();
    while (pours().empty() && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 300 &&
           !c.ended())
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    ::kill(c.pid(), sig);
    const Result r = c.wait();
    ASSERT_EQ(pours().size(), 1u) << "no pour checkpoint before the pour ended: " << r;
    if (sig == SIGINT) {
      EXPECT_EQ(r.code, 130) << r;
      EXPECT_THAT(r.output, HasSubstr("and kept as beds/bed-")) << r;
    } else {
      EXPECT_TRUE(r.crashed) << r;
    }
    EXPECT_NO_THROW(dragdem::io::read_checkpoint(pours().front()));
    const Result again = run({"prepare", "p.toml"});
    ASSERT_EQ(again.code, 0) << again;
    EXPECT_THAT(again.output, HasSubstr("[prepare] continuing the interrupted pour beds/bed-")) << again;
    EXPECT_THAT(again.output, HasSubstr("bed written to beds/bed-")) << again;
    EXPECT_TRUE(pours().empty()) << "a finished pour leaves only its bed";
  }
}

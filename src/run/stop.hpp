#pragma once
// Cooperative stopping: SIGINT / SIGTERM ask a run to finish its current
// step, write a checkpoint and flush its outputs; a second signal exits at
// once. The signal flag is process-wide because signals are.
//
// A run's own stop request is not (issue 34, defect 7): a RunStop, made on
// the thread that runs, is that run's flag, so a progress callback that
// stops one run (in Python, one of several threads) stops that run alone.
// It can also poll the host for a stop of its own (Python's Ctrl-C, seen by
// PyErr_CheckSignals), where no signal handler of ours is installed.
#include <atomic>
#include <chrono>
#include <functional>

namespace dragdem::run {

// Installs the SIGINT and SIGTERM handlers (idempotent), unless
// leave_signals_to_host() was called.
void install_stop_handlers();
// For an embedding (the Python module): never install handlers, so the
// host's own (Python's KeyboardInterrupt) stay in place.
void leave_signals_to_host();

// True when a stop signal came, or this thread's RunStop was asked to stop
// (or its poll says so).
bool stop_requested();
// Asks this thread's run to stop: its RunStop when there is one, else the
// whole process (as the signal handler does; also for tests).
void request_stop();
void clear_stop();  // the process-wide flag

class RunStop {
 public:
  // `poll`, when given, is asked at most every `poll_seconds` whether the host wants the run stopped.
  explicit RunStop(std::function<bool()> poll = {}, double poll_seconds = 0.1);
  ~RunStop();  // the thread's previous RunStop (if any) is current again
  RunStop(const RunStop&) = delete;
  RunStop& operator=(const RunStop&) = delete;

  void request() { requested_.store(true); }
  bool requested();

 private:
  std::atomic<bool> requested_{false};
  std::function<bool()> poll_;
  std::chrono::steady_clock::duration poll_every_;
  std::chrono::steady_clock::time_point next_poll_{};
  RunStop* previous_ = nullptr;
};

}  // namespace dragdem::run

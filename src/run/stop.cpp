#include "run/stop.hpp"

#include <csignal>
#include <unistd.h>

namespace dragdem::run {
namespace {
std::atomic<int> g_signals{0};
std::atomic<bool> g_host_handles_signals{false};
thread_local RunStop* t_current = nullptr;  // the run this thread is running

// static: C linkage is not needed for a handler, and would export the name.
void on_stop_signal(int) {
  if (g_signals.fetch_add(1) >= 1) {
    // The second signal: the user wants out now.
    const char msg[] = "\ndragdem: second signal, exiting without a checkpoint\n";
    (void)!write(2, msg, sizeof msg - 1);
    _exit(130);
  }
  const char msg[] = "\ndragdem: stopping after this step (checkpoint, flush); signal again to exit at once\n";
  (void)!write(2, msg, sizeof msg - 1);
}
}  // namespace

void install_stop_handlers() {
  if (g_host_handles_signals.load()) return;
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

void leave_signals_to_host() { g_host_handles_signals.store(true); }

bool stop_requested() {
  return g_signals.load(std::memory_order_relaxed) > 0 || (t_current != nullptr && t_current->requested());
}

void request_stop() {
  if (t_current != nullptr)
    t_current->request();
  else
    g_signals.store(1);
}

void clear_stop() { g_signals.store(0); }

RunStop::RunStop(std::function<bool()> poll, double poll_seconds)
    : poll_(std::move(poll)),
      poll_every_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(poll_seconds))),
      previous_(t_current) {
  t_current = this;
}

RunStop::~RunStop() { t_current = previous_; }

bool RunStop::requested() {
  if (requested_.load(std::memory_order_relaxed)) return true;
  if (!poll_) return false;
  const auto now = std::chrono::steady_clock::now();
  if (now < next_poll_) return false;
  next_poll_ = now + poll_every_;
  if (poll_()) requested_.store(true);
  return requested_.load();
}

}  // namespace dragdem::run

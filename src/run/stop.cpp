#include "run/stop.hpp"

#include <atomic>
#include <csignal>
#include <unistd.h>

namespace dragdem::run {
namespace {
std::atomic<int> g_signals{0};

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
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() { return g_signals.load(std::memory_order_relaxed) > 0; }
void request_stop() { g_signals.store(1); }
void clear_stop() { g_signals.store(0); }

}  // namespace dragdem::run

#include "run/progress.hpp"

#include "fmt/format.h"

namespace dragdem::run {

using Clock = std::chrono::steady_clock;

Progress::Progress(std::string label, std::int64_t total_steps, double dt, std::size_t grains, double every)
    : label_(std::move(label)), total_(total_steps), dt_(dt), grains_(grains), every_(every),
      start_(Clock::now()), last_(start_) {}

double Progress::elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

void Progress::update(std::int64_t done) {
  if (every_ <= 0) return;
  const auto now = Clock::now();
  if (std::chrono::duration<double>(now - last_).count() < every_) return;
  last_ = now;
  print(done, false);
}

void Progress::finish(std::int64_t done) {
  if (every_ > 0) print(done, true);
}

namespace {
std::string duration(double s) {
  if (s < 120) return fmt::format("{:.0f} s", s);
  if (s < 7200) return fmt::format("{:.1f} min", s / 60);
  return fmt::format("{:.1f} h", s / 3600);
}
}  // namespace

void Progress::print(std::int64_t done, bool final) {
  const double el = elapsed();
  const double rate = el > 0 ? static_cast<double>(done) / el : 0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : 0;
  const double ns = rate > 0 ? 1e9 / (rate * static_cast<double>(grains_)) : 0;
  if (final)
    fmt::print(stderr, "[{}] done: {} steps, t = {:.4g}, {:.0f} steps/s ({:.1f} ns per grain-step), {}\n", label_,
               done, static_cast<double>(done) * dt_, rate, ns, duration(el));
  else
    fmt::print(stderr, "[{}] {:5.1f}% | t = {:.4g} / {:.4g} | {:.0f} steps/s ({:.1f} ns per grain-step) | ETA {}\n",
               label_, total_ > 0 ? 100.0 * static_cast<double>(done) / static_cast<double>(total_) : 100.0,
               static_cast<double>(done) * dt_, static_cast<double>(total_) * dt_, rate, ns, duration(eta));
}

}  // namespace dragdem::run

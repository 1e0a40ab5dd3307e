#pragma once
// Progress lines for long loops: percent, simulated time, steps per second
// and the estimated time left, printed at most every `every` seconds.
#include <chrono>
#include <cstdint>
#include <string>

namespace dragdem::run {

class Progress {
 public:
  Progress(std::string label, std::int64_t total_steps, double dt, std::size_t grains, double every);
  // Call with the number of steps done so far; prints when due.
  void update(std::int64_t done);
  void finish(std::int64_t done);
  double elapsed() const;

 private:
  void print(std::int64_t done, bool final);
  std::string label_;
  std::int64_t total_;
  double dt_;
  std::size_t grains_;
  double every_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace dragdem::run

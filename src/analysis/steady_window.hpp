#pragma once
// The steady state of a drag run's coarse-grained series, found one way for
// every caller: the summary a run writes and the run-length check that
// decides when it may stop (run/run_length.hpp) must agree on what the
// steady state and its errors are.
//
// MSER-5 on the drag finds where the transient ends; a Geweke drift test
// (|z| <= 3) on what MSER keeps catches a slow transient it accepted, and
// where it does, the start moves on by tenths of the series (up to half)
// until the test passes (Heidelberger and Welch, Oper. Res. 31, 1983); the
// means of F_D, F_L, N and the torque over the kept part come with standard
// errors from the autocorrelation function (sequence_estimate), and, for
// comparison, from blocking (block_average); statistics.hpp has both.
#include <cstddef>
#include <optional>
#include <span>

#include "analysis/statistics.hpp"

namespace dragdem::analysis {

struct DragSeries {
  std::span<const double> drag, lift, contacts, torque;  // one point per stats bin, equal lengths
};

struct SteadyWindow {
  bool reached = false;        // MSER found a start in the first half and the drift test passed from `start`
  std::size_t start = 0;       // first point of the steady state
  std::size_t mser_start = 0;  // where MSER put it: `start` is later where the drift test moved it on
  double drift_z = 0;          // Geweke z of the points from `start` on (0 when too short to test)
  Estimate drag, lift, contacts, torque;  // sequence_estimate: the errors reported and stopped on
  Estimate drag_blocked, lift_blocked, contacts_blocked, torque_blocked;  // block_average, for comparison
};

// Fewer points than a steady state can be judged on.
inline constexpr std::size_t kMinSteadyPoints = 8;

// nullopt when the series has fewer than kMinSteadyPoints points.
std::optional<SteadyWindow> steady_window(const DragSeries& s);

}  // namespace dragdem::analysis

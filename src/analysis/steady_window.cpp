#include "analysis/steady_window.hpp"

#include <cmath>

namespace dragdem::analysis {
namespace {

constexpr double kMaxDriftZ = 3;       // Geweke's usual bound
constexpr std::size_t kMinDriftPoints = 20;  // drift_z needs 20 points
// Heidelberger and Welch's continuation: where the drift test rejects what
// MSER kept, drop a further tenth of the series at a time, up to half.
constexpr std::size_t kContinuedSteps = 5;

struct Start {
  std::size_t at = 0;
  double drift_z = 0;
  bool passes = false;
};

Start test_from(std::span<const double> drag, std::size_t at) {
  const std::span<const double> kept = drag.subspan(at);
  const double z = kept.size() >= kMinDriftPoints ? drift_z(kept) : 0.0;
  return {at, z, std::fabs(z) <= kMaxDriftZ};
}

// A slow rise of the drag (the jammed region ahead of the intruder growing
// over its first lengths of travel) is small beside the drag's noise, so MSER
// cuts too little of it and the drift test fails; the continuation finds
// where the rise has ended. MSER's start is kept when it already passes, or
// when no later start up to half the series does.
Start steady_start(std::span<const double> drag, const SteadyState& mser) {
  const Start first = test_from(drag, mser.start);
  if (!mser.reached || first.passes) return first;
  for (std::size_t k = 1; k <= kContinuedSteps; ++k) {
    const std::size_t at = k * drag.size() / 10;
    if (at <= mser.start) continue;
    const Start later = test_from(drag, at);
    if (later.passes) return later;
  }
  return first;
}

}  // namespace

std::optional<SteadyWindow> steady_window(const DragSeries& s) {
  if (s.drag.size() < kMinSteadyPoints) return std::nullopt;
  SteadyWindow w;
  const SteadyState ss = mser_truncation(s.drag);
  const Start st = steady_start(s.drag, ss);
  w.mser_start = ss.start;
  w.start = st.at;
  w.drift_z = st.drift_z;
  w.reached = ss.reached && st.passes;
  w.drag = sequence_estimate(s.drag.subspan(w.start));
  w.lift = sequence_estimate(s.lift.subspan(w.start));
  w.contacts = sequence_estimate(s.contacts.subspan(w.start));
  w.torque = sequence_estimate(s.torque.subspan(w.start));
  w.drag_blocked = steady_mean(s.drag, w.start);
  w.lift_blocked = steady_mean(s.lift, w.start);
  w.contacts_blocked = steady_mean(s.contacts, w.start);
  w.torque_blocked = steady_mean(s.torque, w.start);
  return w;
}

}  // namespace dragdem::analysis

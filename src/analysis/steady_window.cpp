#include "analysis/steady_window.hpp"

#include <cmath>

namespace dragdem::analysis {
namespace {

constexpr double kMaxDriftZ = 3;       // Geweke's usual bound
constexpr std::size_t kMinDriftPoints = 20;  // drift_z needs 20 points

}  // namespace

std::optional<SteadyWindow> steady_window(const DragSeries& s) {
  if (s.drag.size() < kMinSteadyPoints) return std::nullopt;
  SteadyWindow w;
  const SteadyState ss = mser_truncation(s.drag);
  w.start = ss.start;
  const std::span<const double> kept = s.drag.subspan(ss.start);
  w.drift_z = kept.size() >= kMinDriftPoints ? drift_z(kept) : 0.0;
  w.reached = ss.reached && std::fabs(w.drift_z) <= kMaxDriftZ;
  w.drag = sequence_estimate(s.drag.subspan(ss.start));
  w.lift = sequence_estimate(s.lift.subspan(ss.start));
  w.contacts = sequence_estimate(s.contacts.subspan(ss.start));
  w.torque = sequence_estimate(s.torque.subspan(ss.start));
  w.drag_blocked = steady_mean(s.drag, ss.start);
  w.lift_blocked = steady_mean(s.lift, ss.start);
  w.contacts_blocked = steady_mean(s.contacts, ss.start);
  w.torque_blocked = steady_mean(s.torque, ss.start);
  return w;
}

}  // namespace dragdem::analysis

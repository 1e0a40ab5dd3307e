#include "observe/bed_drift.hpp"

namespace dragdem::observe {

BedDrift measure_bed_drift(const Particles& p, double y_centre, double clear, double wall) {
  BedDrift b;
  double over_sum = 0, base_sum = 0;
  for (std::uint32_t pid = 0; pid < p.size(); ++pid) {
    const std::size_t i = p.index_of_id(pid);
    if (p.role[i] != Role::Grain) continue;
    if (p.y[i] > y_centre + clear) {
      over_sum += p.vx[i];
      ++b.over;
    } else if (p.y[i] > wall && p.y[i] < y_centre - clear) {
      base_sum += p.vx[i];
      ++b.base;
    }
  }
  if (b.over > 0) b.over_vx = over_sum / static_cast<double>(b.over);
  if (b.base > 0) b.base_vx = base_sum / static_cast<double>(b.base);
  return b;
}

}  // namespace dragdem::observe

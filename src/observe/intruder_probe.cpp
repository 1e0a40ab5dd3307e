#include "observe/intruder_probe.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dragdem::observe {

void ThetaHistogram::add(const ThetaHistogram& o) {
  for (int b = 0; b < bins(); ++b) {
    drag[b] += o.drag[b];
    lift[b] += o.lift[b];
    contacts[b] += o.contacts[b];
  }
  samples += o.samples;
}

IntruderProbe::IntruderProbe(scene::Intruder intruder, std::size_t particles, int theta_bins)
    : in_(std::move(intruder)), bins_(theta_bins), stamp_(particles, 0) {}

Vec2 IntruderProbe::centre(const engine::Engine& e) const {
  const auto& m = e.intruder_motion();
  const double delta = static_cast<double>(e.step_count() - m.step_origin) * e.params().dt;
  return {in_.centre.x + m.vx * delta, in_.centre.y + m.vy * delta};
}

void IntruderProbe::measure_exact(const engine::ExactBody& body, const Particles& ps, Sample& s,
                                  ThetaHistogram& hist) {
  // The force sums came with the anchor disk above; here the contacts, at most one per grain,
  // each at its contact point on the outline.
  for (const auto& c : body.contacts()) {
    const std::uint32_t gid = ps.id[c.slot];
    if (stamp_[gid] != sample_) {
      stamp_[gid] = sample_;
      ++s.contacts;
    }
    const double theta = std::atan2(c.point.y, c.point.x);
    int b = static_cast<int>(std::floor((theta + std::numbers::pi) / (2 * std::numbers::pi) * bins_));
    b = std::clamp(b, 0, bins_ - 1);
    // c.force acts on the grain; the body feels its negative.
    hist.drag[b] += c.force.fx;
    hist.lift[b] += -c.force.fy;
    hist.contacts[b] += 1;
  }
}

Sample IntruderProbe::measure(const engine::Engine& e, ThetaHistogram& hist) {
  const Particles& ps = e.particles();
  const auto& L = e.list();
  const double W = e.params().box_width;
  ++sample_;
  Sample s;
  s.t = e.time();
  s.x = centre(e).x;
  double fx = 0, fy = 0, tq = 0;
  for (std::size_t k = 0; k < in_.disk_ids.size(); ++k) {
    const std::uint32_t d = ps.index_of_id(in_.disk_ids[k]);
    const Vec2 off = in_.offsets[k];
    fx += ps.fx[d];
    fy += ps.fy[d];
    tq += off.x * ps.fy[d] - off.y * ps.fx[d] + ps.torque[d];

    // Each touching entry of this disk: the grain, the force on the disk.
    auto visit = [&](std::uint32_t entry, std::uint32_t grain, double sign) {
      if (!L.touch[entry]) return;
      const std::uint32_t gid = ps.id[grain];
      if (stamp_[gid] != sample_) {
        stamp_[gid] = sample_;
        ++s.contacts;
      }
      double nx = ps.x[grain] - ps.x[d], ny = ps.y[grain] - ps.y[d];
      nx -= W * std::round(nx / W);
      const double r = std::sqrt(nx * nx + ny * ny), R = ps.radius[d];
      const double px = off.x + R * nx / r, py = off.y + R * ny / r;
      const double theta = std::atan2(py, px);
      int b = static_cast<int>(std::floor((theta + std::numbers::pi) / (2 * std::numbers::pi) * bins_));
      b = std::clamp(b, 0, bins_ - 1);
      hist.drag[b] += -sign * L.force[entry].fx;
      hist.lift[b] += sign * L.force[entry].fy;
      hist.contacts[b] += 1;
    };
    for (std::uint32_t k2 = L.offset[d]; k2 < L.offset[d + 1]; ++k2) visit(k2, L.partner[k2], 1.0);
    for (std::uint32_t m = L.rev_offset[d]; m < L.rev_offset[d + 1]; ++m) {
      const std::uint32_t entry = L.rev_entry[m];
      // The owner of a reverse entry is found by its row: search offsets.
      const auto it = std::upper_bound(L.offset.begin(), L.offset.end(), entry);
      const auto owner = static_cast<std::uint32_t>(it - L.offset.begin() - 1);
      visit(entry, owner, -1.0);
    }
  }
  if (const auto* body = e.exact_body()) measure_exact(*body, ps, s, hist);
  ++hist.samples;
  s.drag = -fx;
  s.lift = fy;
  s.torque = tq;
  return s;
}

}  // namespace dragdem::observe

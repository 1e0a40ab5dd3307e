#pragma once
// A read-only observer of the intruder: on the steps it is asked, it sums
// the force and torque that grains exert on the intruder's surface disks,
// counts the distinct grains touching it and accumulates, per contact angle
// theta about the centre of mass (0 straight ahead, positive above), the
// drag and lift contributions and contact counts.
#include <cstdint>
#include <vector>

#include "engine/engine.hpp"
#include "scene/scene.hpp"

namespace dragdem::observe {

struct Sample {
  double t = 0;
  double x = 0;       // intruder centre, unwrapped (distance travelled + start)
  double drag = 0;    // F_D = -F_x: positive resists the motion
  double lift = 0;    // F_L = F_y: positive up
  double torque = 0;  // about the centre of mass, counter-clockwise positive
  int contacts = 0;   // distinct grains touching the intruder
};

// Sums over samples of the per-theta contributions, theta in (-pi, pi].
struct ThetaHistogram {
  std::vector<double> drag, lift, contacts;
  std::int64_t samples = 0;
  explicit ThetaHistogram(int bins = 0) : drag(bins), lift(bins), contacts(bins) {}
  int bins() const { return static_cast<int>(drag.size()); }
  void add(const ThetaHistogram& o);
};

class IntruderProbe {
 public:
  IntruderProbe(scene::Intruder intruder, std::size_t particles, int theta_bins);

  // Measures the current step (the engine's forces are this step's) and adds
  // its contacts to `hist`.
  Sample measure(const engine::Engine& e, ThetaHistogram& hist);
  // The centre of mass at the engine's current step (unwrapped x).
  Vec2 centre(const engine::Engine& e) const;
  const scene::Intruder& intruder() const { return in_; }

 private:
  void measure_exact(const engine::ExactBody& body, const Particles& ps, Sample& s, ThetaHistogram& hist);

  scene::Intruder in_;
  int bins_;
  std::vector<std::uint32_t> stamp_;  // per grain id: last sample that counted it
  std::uint32_t sample_ = 0;
};

}  // namespace dragdem::observe

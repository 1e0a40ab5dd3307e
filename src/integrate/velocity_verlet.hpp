#pragma once
// Velocity-Verlet as LAMMPS `fix nve/sphere` (with `disc` for I = m r^2 / 2),
// in LAMMPS's arithmetic order, plus the kinematic motion of `fix move linear`.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/particles.hpp"

namespace dragdem::integrate {

enum class Inertia { Sphere, Disc };

// I / (m r^2): 0.4 for a solid sphere (LAMMPS's default), 0.5 for a disc.
inline double inertia_factor(Inertia i) { return i == Inertia::Sphere ? 0.4 : 0.5; }
Inertia parse_inertia(const std::string& s);  // "sphere" | "disc"
std::string to_string(Inertia i);

struct VerletParams {
  double dt = 1e-4;
  Inertia inertia = Inertia::Sphere;
};

// The per-particle factors of the half kicks, dt/2 / m and dt/2 / (I* m r^2),
// computed once per storage order with LAMMPS's expressions, so the kicks
// below give LAMMPS's values without a division per particle per step.
struct KickFactors {
  std::vector<double> dtfm, dtirotate;
  void update(const Particles& ps, const VerletParams& p);
};

// The two halves of the step for particle i (mobile grains only).
inline void half_kick(Particles& ps, const KickFactors& k, std::size_t i) {
  ps.vx[i] += k.dtfm[i] * ps.fx[i];
  ps.vy[i] += k.dtfm[i] * ps.fy[i];
  ps.omega[i] += k.dtirotate[i] * ps.torque[i];
}
inline void kick_drift(Particles& ps, const KickFactors& k, std::size_t i, double dt) {
  ps.vx[i] += k.dtfm[i] * ps.fx[i];
  ps.vy[i] += k.dtfm[i] * ps.fy[i];
  ps.x[i] += dt * ps.vx[i];
  ps.y[i] += dt * ps.vy[i];
  ps.omega[i] += k.dtirotate[i] * ps.torque[i];
}
// Gravity along -y as LAMMPS fix gravity adds it, after the pair forces.
inline void add_gravity(Particles& ps, std::size_t i, double g) { ps.fy[i] += ps.mass[i] * -g; }

// The same over the slots [lo, hi), leaving non-mobile slots as they are:
// the first half kick and drift; gravity then (when `kick`) the second half
// kick. Written as selects over every slot so that they vectorise.
void kick_drift_block(Particles& ps, const KickFactors& k, std::size_t lo, std::size_t hi, double dt);
void gravity_kick_block(Particles& ps, const KickFactors& k, std::size_t lo, std::size_t hi, double g, bool kick);

// Whole-store versions (used by tests and tools; the engine fuses them).
void initial_integrate(Particles& ps, const VerletParams& p);
void final_integrate(Particles& ps, const VerletParams& p);

// Kinematic disks at step n: x = ref + V (n - origin) dt - image * W, v = V.
struct KinematicMotion {
  double vx = 0, vy = 0;
  std::int64_t step_origin = 0;
};
void move_kinematic(Particles& ps, const KinematicMotion& m, std::int64_t step, double dt,
                    double box_width);
// The same for the listed slots only (kinematic_slots(), found once per storage order).
std::vector<std::uint32_t> kinematic_slots(const Particles& ps);
void move_kinematic(Particles& ps, const KinematicMotion& m, std::int64_t step, double dt, double box_width,
                    std::span<const std::uint32_t> slots);

}  // namespace dragdem::integrate

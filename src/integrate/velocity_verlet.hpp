#pragma once
// Velocity-Verlet as LAMMPS `fix nve/sphere` (with `disc` for I = m r^2 / 2),
// in LAMMPS's arithmetic order, plus the kinematic motion of `fix move linear`.
#include <cstddef>
#include <cstdint>
#include <string>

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

// First half: v and spin half-kicked with the previous forces, x drifted.
void initial_integrate(Particles& ps, const VerletParams& p);
// Second half: v and spin half-kicked with the new forces.
void final_integrate(Particles& ps, const VerletParams& p);
// Gravity on mobile grains only, added after the pair forces (LAMMPS fix gravity).
void add_gravity(Particles& ps, double g);

// Kinematic disks at step n: x = ref + V (n - origin) dt - image * W, v = V.
struct KinematicMotion {
  double vx = 0, vy = 0;
  std::int64_t step_origin = 0;
};
void move_kinematic(Particles& ps, const KinematicMotion& m, std::int64_t step, double dt,
                    double box_width);

}  // namespace dragdem::integrate

#include "integrate/velocity_verlet.hpp"

#include "core/error.hpp"

namespace dragdem::integrate {

Inertia parse_inertia(const std::string& s) {
  if (s == "sphere") return Inertia::Sphere;
  if (s == "disc") return Inertia::Disc;
  throw Error("inertia = \"" + s + "\": expected \"sphere\" (I = 2/5 m r^2, LAMMPS's default) or \"disc\" (I = 1/2 m r^2)");
}

std::string to_string(Inertia i) { return i == Inertia::Sphere ? "sphere" : "disc"; }

void KickFactors::update(const Particles& ps, const VerletParams& p) {
  const double dtf = 0.5 * p.dt;
  const double dtfrotate = dtf / inertia_factor(p.inertia);
  dtfm.resize(ps.size());
  dtirotate.resize(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) {
    dtfm[i] = dtf / ps.mass[i];
    dtirotate[i] = dtfrotate / (ps.radius[i] * ps.radius[i] * ps.mass[i]);
  }
}

void initial_integrate(Particles& ps, const VerletParams& p) {
  KickFactors k;
  k.update(ps, p);
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (is_mobile(ps.role[i])) kick_drift(ps, k, i, p.dt);
}

void final_integrate(Particles& ps, const VerletParams& p) {
  KickFactors k;
  k.update(ps, p);
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (is_mobile(ps.role[i])) half_kick(ps, k, i);
}

void move_kinematic(Particles& ps, const KinematicMotion& m, std::int64_t step, double dt,
                    double box_width) {
  const double delta = static_cast<double>(step - m.step_origin) * dt;
  const std::size_t n = ps.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (ps.role[i] != Role::Intruder) continue;
    ps.vx[i] = m.vx;
    ps.vy[i] = m.vy;
    ps.x[i] = ps.ref_x[i] + m.vx * delta;
    ps.y[i] = ps.ref_y[i] + m.vy * delta;
    if (ps.image[i] != 0) ps.x[i] -= ps.image[i] * box_width;
  }
}

}  // namespace dragdem::integrate

#include "integrate/velocity_verlet.hpp"

#include <bit>
#include <cstdint>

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

namespace {

// a where the mask is all ones, b where it is zero: a select written in bit
// operations, which GCC vectorises where it gives up on several ?: in one loop.
inline double pick(std::uint64_t mask, double a, double b) {
  return std::bit_cast<double>((std::bit_cast<std::uint64_t>(a) & mask) | (std::bit_cast<std::uint64_t>(b) & ~mask));
}
inline std::uint64_t mobile_mask(Role r) { return 0 - static_cast<std::uint64_t>(is_mobile(r)); }

// The loops take their arrays as restrict parameters: GCC trusts those (it
// does not trust restrict locals), so it vectorises without alias checks.
void kick_drift_loop(double* __restrict x, double* __restrict y, double* __restrict vx, double* __restrict vy,
                     double* __restrict w, const double* __restrict fx, const double* __restrict fy,
                     const double* __restrict tq, const double* __restrict dtfm, const double* __restrict dtir,
                     const Role* __restrict role, std::size_t lo, std::size_t hi, double dt) {
  for (std::size_t i = lo; i < hi; ++i) {
    // kick_drift(), computed for every slot and kept for the mobile ones.
    const std::uint64_t m = mobile_mask(role[i]);
    const double x0 = x[i], y0 = y[i], vx0 = vx[i], vy0 = vy[i], w0 = w[i];
    const double vxn = vx0 + dtfm[i] * fx[i], vyn = vy0 + dtfm[i] * fy[i];
    const double xn = x0 + dt * vxn, yn = y0 + dt * vyn, wn = w0 + dtir[i] * tq[i];
    vx[i] = pick(m, vxn, vx0);
    vy[i] = pick(m, vyn, vy0);
    x[i] = pick(m, xn, x0);
    y[i] = pick(m, yn, y0);
    w[i] = pick(m, wn, w0);
  }
}

void gravity_loop(double* __restrict fy, const double* __restrict mass, const Role* __restrict role, std::size_t lo,
                  std::size_t hi, double g) {
  for (std::size_t i = lo; i < hi; ++i) fy[i] = pick(mobile_mask(role[i]), fy[i] + mass[i] * -g, fy[i]);
}

void half_kick_loop(double* __restrict vx, double* __restrict vy, double* __restrict w, const double* __restrict fx,
                    const double* __restrict fy, const double* __restrict tq, const double* __restrict dtfm,
                    const double* __restrict dtir, const Role* __restrict role, std::size_t lo, std::size_t hi) {
  for (std::size_t i = lo; i < hi; ++i) {
    const std::uint64_t m = mobile_mask(role[i]);
    const double vx0 = vx[i], vy0 = vy[i], w0 = w[i];
    vx[i] = pick(m, vx0 + dtfm[i] * fx[i], vx0);
    vy[i] = pick(m, vy0 + dtfm[i] * fy[i], vy0);
    w[i] = pick(m, w0 + dtir[i] * tq[i], w0);
  }
}

}  // namespace

void kick_drift_block(Particles& ps, const KickFactors& k, std::size_t lo, std::size_t hi, double dt) {
  kick_drift_loop(ps.x.data(), ps.y.data(), ps.vx.data(), ps.vy.data(), ps.omega.data(), ps.fx.data(),
                  ps.fy.data(), ps.torque.data(), k.dtfm.data(), k.dtirotate.data(), ps.role.data(), lo, hi, dt);
}

void gravity_kick_block(Particles& ps, const KickFactors& k, std::size_t lo, std::size_t hi, double g, bool kick) {
  // add_gravity() then half_kick().
  gravity_loop(ps.fy.data(), ps.mass.data(), ps.role.data(), lo, hi, g);
  if (kick)
    half_kick_loop(ps.vx.data(), ps.vy.data(), ps.omega.data(), ps.fx.data(), ps.fy.data(), ps.torque.data(),
                   k.dtfm.data(), k.dtirotate.data(), ps.role.data(), lo, hi);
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

void move_kinematic(Particles& ps, const KinematicMotion& m, std::int64_t step, double dt, double box_width,
                    std::span<const std::uint32_t> slots) {
  const double delta = static_cast<double>(step - m.step_origin) * dt;
  for (const std::uint32_t i : slots) {
    ps.vx[i] = m.vx;
    ps.vy[i] = m.vy;
    ps.x[i] = ps.ref_x[i] + m.vx * delta;
    ps.y[i] = ps.ref_y[i] + m.vy * delta;
    if (ps.image[i] != 0) ps.x[i] -= ps.image[i] * box_width;
  }
}

std::vector<std::uint32_t> kinematic_slots(const Particles& ps) {
  std::vector<std::uint32_t> slots;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.role[i] == Role::Intruder) slots.push_back(static_cast<std::uint32_t>(i));
  return slots;
}

void move_kinematic(Particles& ps, const KinematicMotion& m, std::int64_t step, double dt,
                    double box_width) {
  move_kinematic(ps, m, step, dt, box_width, kinematic_slots(ps));
}

}  // namespace dragdem::integrate

#pragma once
// The contact law of LAMMPS `pair_style gran/hertz/history` for 2D, written
// once, over a lane type L that holds one contact or several side by side:
//   double   the scalar law (HertzHistory, hertz_history.hpp) and the
//            portable batch loop that GCC vectorises (hertz_batch.cpp);
//   Vec<U>   U AVX2 registers of four contacts each, the list kernel
//            (entry_kernel.cpp).
// Every arithmetic operation is in LAMMPS's order (with the z terms, which
// are exact zeros, dropped), and IEEE square roots and divisions are
// correctly rounded in SIMD lanes too (and -ffp-contract=off forbids fused
// multiply-adds), so every instantiation gives LAMMPS's bits; see
// shared/lammps-contact.md for the semantics.
//
// Lanes cannot branch, so LAMMPS's branches are selects: every lane computes
// both sides and keeps one, which changes no kept value.
//
// What L provides: + - * / and unary minus, one IEEE operation per lane;
// sqrt and fabs (std's for double, found by argument-dependent lookup for a
// lane type); an explicit constructor from double (a broadcast); <, > and !=
// with C++'s NaN semantics, giving a mask M (bool for double) that has &;
// select(M, L, L) (mask ? a : b) and masked(M, L) (mask ? a : +0.0).
//
// Everything here is always_inline, and none of it carries a target
// attribute: inlined into an AVX2 function, the Vec<U> instantiation
// compiles as AVX2 code and calls the (AVX2) lane operators inline, while
// the double instantiation stays usable on any CPU.
#include <cmath>

namespace dragdem::contact {

struct ContactParams {
  double kn = 2e6;        // normal stiffness
  double kt = 2.54e6;     // tangential stiffness
  double gamma_n = 3200;  // normal damping
  double gamma_t = 3200;  // tangential damping
  double mu = 0.1;        // Coulomb friction coefficient
  bool limit_damping = false;  // LAMMPS `limit_damping`: no attractive normal force
};

[[gnu::always_inline]] inline double select(bool mask, double a, double b) { return mask ? a : b; }
[[gnu::always_inline]] inline double masked(bool mask, double a) { return mask ? a : 0.0; }

// The law's constants in lanes. Built once by a caller outside its loop:
// the loop then reads no parameter through a pointer its stores might alias.
template <class L>
struct LawConstants {
  L kn, kt, gamma_n, gamma_t, mu, dt;
  [[gnu::always_inline]] LawConstants(const ContactParams& p, double step)
      : kn(p.kn), kt(p.kt), gamma_n(p.gamma_n), gamma_t(p.gamma_t), mu(p.mu), dt(step) {}
};

// What the law needs to know about one pair (i, j), i's view. del = x_i -
// x_j (with j's periodic image), vr = v_i - v_j, w the spins about z.
template <class L>
struct LawInput {
  L delx, dely;
  L vrx, vry;
  L radi, radj;
  L wi, wj;
  L meff;
};

// The contact's geometry: |del|, its inverse and inverse square, the overlap
// and the Hertz factor sqrt(overlap R_eff).
template <class L>
struct LawGeometry {
  L r, rinv, rsqinv, overlap, polyhertz;
};

// The force on i (the force on j is its negative) and the torque term T of
// lammps-contact.md: i's torque changes by -radi*T, j's by -radj*T.
template <class L>
struct LawForce {
  L fx, fy, tor;
};

// Two disks at squared distance rsq < (radi + radj)^2.
template <class L>
[[gnu::always_inline]] inline LawGeometry<L> disk_geometry(const L& rsq, const L& radi, const L& radj) {
  using std::sqrt;
  const L r = sqrt(rsq);
  const L radsum = radi + radj;
  const L overlap = radsum - r;
  return {r, L(1.0) / r, L(1.0) / rsq, overlap, sqrt(overlap * radi * radj / radsum)};
}

// The law proper: the force of a touching contact, and its tangential
// history (s1, s2) advanced. update_history = false reproduces LAMMPS's setup
// evaluation, which neither increments nor projects the history. The
// kernels pass both flags as compile-time constants, so inlined, their tests
// fold away.
template <class L>
[[gnu::always_inline]] inline LawForce<L> hertz_law(const LawConstants<L>& c, bool update_history,
                                                    bool limit_damping, const LawInput<L>& in,
                                                    const LawGeometry<L>& g, L& s1, L& s2) {
  using std::fabs;
  using std::sqrt;
  using M = decltype(L() < L());
  const L zero(0.0);

  const L vnnr = in.vrx * in.delx + in.vry * in.dely;
  const L vt1 = in.vrx - in.delx * vnnr * g.rsqinv;
  const L vt2 = in.vry - in.dely * vnnr * g.rsqinv;
  const L wr3 = (in.radi * in.wi + in.radj * in.wj) * g.rinv;

  const L damp = in.meff * c.gamma_n * vnnr * g.rsqinv;
  L ccel = c.kn * g.overlap * g.rinv - damp;
  ccel = ccel * g.polyhertz;
  if (limit_damping) ccel = select(ccel < zero, zero, ccel);

  // Relative tangential velocity at the contact, rotation included.
  const L vtr1 = vt1 + in.dely * wr3;
  const L vtr2 = vt2 - in.delx * wr3;

  if (update_history) {
    s1 = s1 + vtr1 * c.dt;
    s2 = s2 + vtr2 * c.dt;
  }
  // LAMMPS tests shrmag = sqrt(s1^2 + s2^2) against 0 only, and a correctly
  // rounded square root is 0 exactly when its argument is, so the square
  // root (a slow instruction) is left out.
  const L shr2 = s1 * s1 + s2 * s2;
  if (update_history) {
    // Project onto the tangent plane; this does not preserve |s|.
    const L rsht = (s1 * in.delx + s2 * in.dely) * g.rsqinv;
    s1 = s1 - rsht * in.delx;
    s2 = s2 - rsht * in.dely;
  }

  const L mgt = in.meff * c.gamma_t;
  L fs1 = -g.polyhertz * (c.kt * s1 + mgt * vtr1);
  L fs2 = -g.polyhertz * (c.kt * s2 + mgt * vtr2);

  // Coulomb cap on the total tangential force (normal damping included).
  // Where it caps a contact without history, LAMMPS sets the force to 0.0:
  // masked's +0.0.
  const L fs = sqrt(fs1 * fs1 + fs2 * fs2);
  const L fn = c.mu * fabs(ccel * g.r);
  const M cap = fs > fn;
  const M rescale = cap & (shr2 != zero);
  const L ratio = fn / fs;
  s1 = select(rescale, ratio * (s1 + mgt * vtr1 / c.kt) - mgt * vtr1 / c.kt, s1);
  s2 = select(rescale, ratio * (s2 + mgt * vtr2 / c.kt) - mgt * vtr2 / c.kt, s2);
  fs1 = select(cap, masked(rescale, fs1 * ratio), fs1);
  fs2 = select(cap, masked(rescale, fs2 * ratio), fs2);

  return {in.delx * ccel + fs1, in.dely * ccel + fs2, g.rinv * (in.delx * fs2 - in.dely * fs1)};
}

}  // namespace dragdem::contact

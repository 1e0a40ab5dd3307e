#pragma once
// The contact law of LAMMPS `pair_style gran/hertz/history` for one contact
// at a time, as a small value type: the law of hertz_law.hpp over double
// lanes, for a disk pair and for a grain against a smooth surface.
#include <cmath>

#include "contact/hertz_law.hpp"

namespace dragdem::contact {

// One pair (i, j), i's view: del = x_i - x_j, vr = v_i - v_j (LawInput).
using PairInput = LawInput<double>;

// The force on i (the force on j is its negative) and the torque term T of
// lammps-contact.md: i's torque changes by -radi*T, j's by -radj*T. Padded to
// 32 bytes so the list kernel (entry_kernel.hpp) stores one per instruction.
struct alignas(32) PairForce {
  double fx = 0, fy = 0, tor = 0;
};

// Per-contact tangential history: the accumulated tangential displacement of
// i relative to j.
struct Shear {
  double x = 0, y = 0;
};

class HertzHistory {
 public:
  HertzHistory(const ContactParams& p, double dt) : p_(p), dt_(dt) {}

  const ContactParams& params() const { return p_; }
  double dt() const { return dt_; }

  // The effective mass: a non-mobile partner counts as infinitely massive
  // (LAMMPS frozen atoms), tested in LAMMPS's order.
  static double effective_mass(double mi, double mj, bool i_mobile, bool j_mobile) {
    double meff = mi * mj / (mi + mj);
    if (!i_mobile) meff = mj;
    if (!j_mobile) meff = mi;
    return meff;
  }

  // Evaluates a pair with rsq = |del|^2 < (radi+radj)^2 (the caller tests
  // contact and zeroes the history otherwise). update_history = false
  // reproduces LAMMPS's setup evaluation, which neither increments nor
  // projects the history.
  PairForce evaluate(const PairInput& in, double rsq, Shear& s, bool update_history) const {
    return apply(in, disk_geometry(rsq, in.radi, in.radj), s, update_history);
  }

  // A grain against a smooth non-mobile surface (an exact intruder outline): the same law, with
  // the grain's view of the contact given directly. n is the unit outward normal of the surface
  // at the closest point (from the surface towards the grain), overlap = grain radius - signed
  // distance of the grain's centre, and r_eff the Hertz radius: the grain radius on a flat face,
  // r R / (r + R) on a surface of curvature radius R. vr = v_grain - v_surface; the surface does
  // not spin. The returned force acts on the grain, tor as in evaluate().
  PairForce evaluate_surface(double nx, double ny, double overlap, double r_eff, double vrx, double vry,
                             double radi, double wi, double meff, Shear& s, bool update_history) const {
    // del = n at unit distance: every del / r and del / r^2 of the law becomes n, so the
    // normal force is k_n overlap n sqrt(overlap r_eff) exactly as for a disk pair.
    const PairInput in{nx, ny, vrx, vry, radi, 0.0, wi, 0.0, meff};
    const LawGeometry<double> g{1.0, 1.0, 1.0, overlap, std::sqrt(overlap * r_eff)};
    return apply(in, g, s, update_history);
  }

 private:
  PairForce apply(const PairInput& in, const LawGeometry<double>& g, Shear& s, bool update_history) const {
    const LawForce<double> f =
        hertz_law(LawConstants<double>(p_, dt_), update_history, p_.limit_damping, in, g, s.x, s.y);
    return {f.fx, f.fy, f.tor};
  }

  ContactParams p_;
  double dt_;
};

}  // namespace dragdem::contact

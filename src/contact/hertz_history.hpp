#pragma once
// The contact law of LAMMPS `pair_style gran/hertz/history`, written for 2D
// as a small value type evaluated inside the pair loop. Every arithmetic
// operation is in LAMMPS's order (with the z terms, which are exact zeros,
// dropped), so two-body trajectories agree with LAMMPS bit for bit; see
// shared/lammps-contact.md for the semantics.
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

// What the law needs to know about one pair (i, j), i's view. del = x_i -
// x_j (with j's periodic image), vr = v_i - v_j.
struct PairInput {
  double delx, dely;
  double vrx, vry;
  double radi, radj;
  double wi, wj;  // spins about z
  double meff;
};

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
    const double r = std::sqrt(rsq);
    const double radsum = in.radi + in.radj;
    const double overlap = radsum - r;
    const Geometry g{r, 1.0 / r, 1.0 / rsq, overlap, std::sqrt(overlap * in.radi * in.radj / radsum)};
    return evaluate_geometry(in, g, s, update_history);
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
    const Geometry g{1.0, 1.0, 1.0, overlap, std::sqrt(overlap * r_eff)};
    return evaluate_geometry(in, g, s, update_history);
  }

 private:
  // The contact's geometry: |del|, its inverse and inverse square, the overlap and the Hertz
  // factor sqrt(overlap R_eff).
  struct Geometry {
    double r, rinv, rsqinv, overlap, polyhertz;
  };

  // The law proper, shared by disk pairs and surfaces, in LAMMPS's order of operations.
  PairForce evaluate_geometry(const PairInput& in, const Geometry& g, Shear& s, bool update_history) const {
    const double r = g.r;
    const double rinv = g.rinv;
    const double rsqinv = g.rsqinv;

    const double vnnr = in.vrx * in.delx + in.vry * in.dely;
    const double vt1 = in.vrx - in.delx * vnnr * rsqinv;
    const double vt2 = in.vry - in.dely * vnnr * rsqinv;
    const double wr3 = (in.radi * in.wi + in.radj * in.wj) * rinv;

    const double damp = in.meff * p_.gamma_n * vnnr * rsqinv;
    double ccel = p_.kn * g.overlap * rinv - damp;
    const double polyhertz = g.polyhertz;
    ccel *= polyhertz;
    if (p_.limit_damping && ccel < 0.0) ccel = 0.0;

    // Relative tangential velocity at the contact, rotation included.
    const double vtr1 = vt1 + in.dely * wr3;
    const double vtr2 = vt2 - in.delx * wr3;

    if (update_history) {
      s.x += vtr1 * dt_;
      s.y += vtr2 * dt_;
    }
    const double shrmag = std::sqrt(s.x * s.x + s.y * s.y);
    if (update_history) {
      // Project onto the tangent plane; this does not preserve |s|.
      const double rsht = (s.x * in.delx + s.y * in.dely) * rsqinv;
      s.x -= rsht * in.delx;
      s.y -= rsht * in.dely;
    }

    const double mgt = in.meff * p_.gamma_t;
    double fs1 = -polyhertz * (p_.kt * s.x + mgt * vtr1);
    double fs2 = -polyhertz * (p_.kt * s.y + mgt * vtr2);

    // Coulomb cap on the total tangential force (normal damping included).
    const double fs = std::sqrt(fs1 * fs1 + fs2 * fs2);
    const double fn = p_.mu * std::fabs(ccel * r);
    if (fs > fn) {
      if (shrmag != 0.0) {
        s.x = (fn / fs) * (s.x + mgt * vtr1 / p_.kt) - mgt * vtr1 / p_.kt;
        s.y = (fn / fs) * (s.y + mgt * vtr2 / p_.kt) - mgt * vtr2 / p_.kt;
        fs1 *= fn / fs;
        fs2 *= fn / fs;
      } else {
        fs1 = fs2 = 0.0;
      }
    }

    PairForce out;
    out.fx = in.delx * ccel + fs1;
    out.fy = in.dely * ccel + fs2;
    out.tor = rinv * (in.delx * fs2 - in.dely * fs1);
    return out;
  }

  ContactParams p_;
  double dt_;
};

}  // namespace dragdem::contact

#include "contact/hertz_batch.hpp"

#include <cmath>

namespace dragdem::contact {
namespace {

// The scalar law of hertz_history.hpp, line for line, with its branches
// turned into selects. Kept inline so each target clone below compiles it
// for its own instruction set.
template <bool Update, bool LimitDamping>
[[gnu::always_inline]] inline void kernel(const ContactParams& p, double dt, ContactBatch& b) {
  const double kn = p.kn, kt = p.kt, gn = p.gamma_n, gt = p.gamma_t, mu = p.mu;
  const std::size_t n = b.size;
#if defined(__clang__)
#pragma clang loop vectorize(assume_safety)
#else
#pragma GCC ivdep
#endif
  for (std::size_t q = 0; q < n; ++q) {
    const double delx = b.delx[q], dely = b.dely[q], rsq = b.rsq[q];
    const double radi = b.radi[q], radj = b.radj[q], meff = b.meff[q];
    const double r = std::sqrt(rsq);
    const double rinv = 1.0 / r;
    const double rsqinv = 1.0 / rsq;
    const double radsum = radi + radj;

    const double vnnr = b.vrx[q] * delx + b.vry[q] * dely;
    const double vt1 = b.vrx[q] - delx * vnnr * rsqinv;
    const double vt2 = b.vry[q] - dely * vnnr * rsqinv;
    const double wr3 = (radi * b.wi[q] + radj * b.wj[q]) * rinv;

    const double damp = meff * gn * vnnr * rsqinv;
    double ccel = kn * (radsum - r) * rinv - damp;
    const double polyhertz = std::sqrt((radsum - r) * radi * radj / radsum);
    ccel *= polyhertz;
    if constexpr (LimitDamping) ccel = ccel < 0.0 ? 0.0 : ccel;

    const double vtr1 = vt1 + dely * wr3;
    const double vtr2 = vt2 - delx * wr3;

    double s1 = b.sx[q], s2 = b.sy[q];
    if constexpr (Update) {
      s1 += vtr1 * dt;
      s2 += vtr2 * dt;
    }
    // The scalar law tests shrmag = sqrt(s1^2 + s2^2) against 0 only, and a
    // correctly rounded square root is 0 exactly when its argument is, so the
    // square root (a slow instruction) is left out.
    const double shr2 = s1 * s1 + s2 * s2;
    if constexpr (Update) {
      const double rsht = (s1 * delx + s2 * dely) * rsqinv;
      s1 -= rsht * delx;
      s2 -= rsht * dely;
    }

    const double mgt = meff * gt;
    double fs1 = -polyhertz * (kt * s1 + mgt * vtr1);
    double fs2 = -polyhertz * (kt * s2 + mgt * vtr2);

    const double fs = std::sqrt(fs1 * fs1 + fs2 * fs2);
    const double fn = mu * std::fabs(ccel * r);
    // Lanes that do not slide compute these too and discard them.
    const bool cap = fs > fn, rescale = cap & (shr2 != 0.0);
    const double ratio = fn / fs;
    const double s1c = ratio * (s1 + mgt * vtr1 / kt) - mgt * vtr1 / kt;
    const double s2c = ratio * (s2 + mgt * vtr2 / kt) - mgt * vtr2 / kt;
    s1 = rescale ? s1c : s1;
    s2 = rescale ? s2c : s2;
    fs1 = cap ? (rescale ? fs1 * ratio : 0.0) : fs1;
    fs2 = cap ? (rescale ? fs2 * ratio : 0.0) : fs2;

    b.sx[q] = s1;
    b.sy[q] = s2;
    b.fx[q] = delx * ccel + fs1;
    b.fy[q] = dely * ccel + fs2;
    b.tor[q] = rinv * (delx * fs2 - dely * fs1);
  }
}

template <bool Update>
[[gnu::always_inline]] inline void dispatch(const HertzHistory& law, ContactBatch& b) {
  if (law.params().limit_damping) kernel<Update, true>(law.params(), law.dt(), b);
  else kernel<Update, false>(law.params(), law.dt(), b);
}

}  // namespace

// One clone per instruction set, chosen at run time; all give the same bits.
[[gnu::target_clones("avx2", "default")]] void evaluate_batch(const HertzHistory& law, ContactBatch& b,
                                                               bool update_history) {
  if (update_history) dispatch<true>(law, b);
  else dispatch<false>(law, b);
}

}  // namespace dragdem::contact

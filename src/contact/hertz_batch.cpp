#include "contact/hertz_batch.hpp"

namespace dragdem::contact {
namespace {

// The law of hertz_law.hpp over double lanes, one contact per iteration:
// its branches are selects, so GCC vectorises the loop. Kept inline so each
// target clone below compiles it for its own instruction set.
template <bool Update, bool LimitDamping>
[[gnu::always_inline]] inline void kernel(const LawConstants<double> c, ContactBatch& b) {
  const std::size_t n = b.size;
#if defined(__clang__)
#pragma clang loop vectorize(assume_safety)
#else
#pragma GCC ivdep
#endif
  for (std::size_t q = 0; q < n; ++q) {
    const PairInput in{b.delx[q], b.dely[q], b.vrx[q], b.vry[q], b.radi[q], b.radj[q], b.wi[q], b.wj[q], b.meff[q]};
    double s1 = b.sx[q], s2 = b.sy[q];
    const LawForce<double> f =
        hertz_law(c, Update, LimitDamping, in, disk_geometry(b.rsq[q], in.radi, in.radj), s1, s2);
    b.sx[q] = s1;
    b.sy[q] = s2;
    b.fx[q] = f.fx;
    b.fy[q] = f.fy;
    b.tor[q] = f.tor;
  }
}

template <bool Update>
[[gnu::always_inline]] inline void dispatch(const HertzHistory& law, ContactBatch& b) {
  const LawConstants<double> c(law.params(), law.dt());
  if (law.params().limit_damping) kernel<Update, true>(c, b);
  else kernel<Update, false>(c, b);
}

}  // namespace

// One clone per instruction set, chosen at run time; all give the same bits.
[[gnu::target_clones("avx2", "default")]] void evaluate_batch(const HertzHistory& law, ContactBatch& b,
                                                               bool update_history) {
  if (update_history) dispatch<true>(law, b);
  else dispatch<false>(law, b);
}

}  // namespace dragdem::contact

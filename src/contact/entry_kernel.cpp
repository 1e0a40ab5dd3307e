#include "contact/entry_kernel.hpp"

#include <algorithm>
#include <cstring>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace dragdem::contact {
namespace {

// One touching entry with the scalar law (the last few of a list).
bool scalar_touching(const HertzHistory& law, const EntryArrays& a, std::uint32_t k, bool update, double limit) {
  const PairState& si = a.state[a.owner[k]];
  const PairState& sj = a.state[a.partner[k]];
  const double delx = si.x - (sj.x + a.shift[k]);
  const double dely = si.y - sj.y;
  const double rsq = delx * delx + dely * dely;
  const PairInput in{delx, dely, si.vx - sj.vx, si.vy - sj.vy, si.r, sj.r, si.w, sj.w, a.meff[k]};
  a.force[k] = law.evaluate(in, rsq, a.shear[k], update);
  a.touch[k] = 1;
  const double r_min = si.r + sj.r - limit * std::min(si.r, sj.r);
  return rsq < r_min * r_min;
}

#if defined(__x86_64__)
// UBSan stays out of the intrinsic kernels: under GCC 12's
// -fsanitize=undefined, lanes 2 and 3 of some of the kernel's stores come out
// zero (test_entry_kernel fails), while the same code passes in release,
// at -O2, under ASan and under clang 14's -fsanitize=undefined. (hertz_law,
// inlined into the kernels, keeps its few UBSan reference checks; the
// sanitizer suite passes with them.)
#define DRAGDEM_AVX2 __attribute__((target("avx2"), no_sanitize("undefined")))

// Rows a..d become columns: a = (a0, b0, c0, d0), b = (a1, b1, c1, d1), ...
DRAGDEM_AVX2 inline void transpose(__m256d& a, __m256d& b, __m256d& c, __m256d& d) {
  const __m256d t0 = _mm256_unpacklo_pd(a, b), t1 = _mm256_unpackhi_pd(a, b);  // a0 b0 a2 b2 | a1 b1 a3 b3
  const __m256d t2 = _mm256_unpacklo_pd(c, d), t3 = _mm256_unpackhi_pd(c, d);
  a = _mm256_permute2f128_pd(t0, t2, 0x20);
  b = _mm256_permute2f128_pd(t1, t3, 0x20);
  c = _mm256_permute2f128_pd(t0, t2, 0x31);
  d = _mm256_permute2f128_pd(t1, t3, 0x31);
}

// U AVX2 registers acting as one vector of 4U doubles: the kernel below
// runs U blocks of four entries side by side, so the long chain of square
// roots and divisions of one block overlaps with the others'. Each operator
// is one IEEE operation per lane: the lane type of hertz_law.hpp. A mask is
// a Vec whose lanes are all ones or all zeros.
template <int U>
struct Vec {
  Vec() = default;
  DRAGDEM_AVX2 explicit Vec(double x) {
    for (int u = 0; u < U; ++u) v[u] = _mm256_set1_pd(x);
  }
  __m256d v[U];
};
#define DRAGDEM_VEC_OP(op, intr)                                              \
  template <int U>                                                            \
  DRAGDEM_AVX2 inline Vec<U> operator op(const Vec<U>& a, const Vec<U>& b) { \
    Vec<U> r;                                                                 \
    for (int u = 0; u < U; ++u) r.v[u] = intr(a.v[u], b.v[u]);                \
    return r;                                                                 \
  }
DRAGDEM_VEC_OP(+, _mm256_add_pd)
DRAGDEM_VEC_OP(-, _mm256_sub_pd)
DRAGDEM_VEC_OP(*, _mm256_mul_pd)
DRAGDEM_VEC_OP(/, _mm256_div_pd)
DRAGDEM_VEC_OP(&, _mm256_and_pd)
#undef DRAGDEM_VEC_OP
// Comparisons with C++'s NaN semantics: ordered for < and >, unordered for !=.
#define DRAGDEM_VEC_CMP(op, pred)                                             \
  template <int U>                                                            \
  DRAGDEM_AVX2 inline Vec<U> operator op(const Vec<U>& a, const Vec<U>& b) { \
    Vec<U> r;                                                                 \
    for (int u = 0; u < U; ++u) r.v[u] = _mm256_cmp_pd(a.v[u], b.v[u], pred); \
    return r;                                                                 \
  }
DRAGDEM_VEC_CMP(<, _CMP_LT_OQ)
DRAGDEM_VEC_CMP(>, _CMP_GT_OQ)
DRAGDEM_VEC_CMP(!=, _CMP_NEQ_UQ)
#undef DRAGDEM_VEC_CMP
template <int U>
DRAGDEM_AVX2 inline Vec<U> sqrt(const Vec<U>& a) {
  Vec<U> r;
  for (int u = 0; u < U; ++u) r.v[u] = _mm256_sqrt_pd(a.v[u]);
  return r;
}
template <int U>
DRAGDEM_AVX2 inline Vec<U> operator-(const Vec<U>& a) {  // exact: flips the sign bit
  Vec<U> r;
  for (int u = 0; u < U; ++u) r.v[u] = _mm256_xor_pd(a.v[u], _mm256_set1_pd(-0.0));
  return r;
}
template <int U>
DRAGDEM_AVX2 inline Vec<U> fabs(const Vec<U>& a) {
  Vec<U> r;
  for (int u = 0; u < U; ++u) r.v[u] = _mm256_andnot_pd(_mm256_set1_pd(-0.0), a.v[u]);
  return r;
}
template <int U>
DRAGDEM_AVX2 inline Vec<U> min(const Vec<U>& a, const Vec<U>& b) {
  Vec<U> r;
  for (int u = 0; u < U; ++u) r.v[u] = _mm256_min_pd(a.v[u], b.v[u]);
  return r;
}
// mask ? a : b, lane by lane.
template <int U>
DRAGDEM_AVX2 inline Vec<U> select(const Vec<U>& mask, const Vec<U>& a, const Vec<U>& b) {
  Vec<U> r;
  for (int u = 0; u < U; ++u) r.v[u] = _mm256_blendv_pd(b.v[u], a.v[u], mask.v[u]);
  return r;
}
// mask ? a : +0.0, lane by lane: one and instead of a blend.
template <int U>
DRAGDEM_AVX2 inline Vec<U> masked(const Vec<U>& mask, const Vec<U>& a) {
  return mask & a;
}

// The touching entries idx[0..4U): gathered into lanes, run through
// hertz_law, scattered back.
template <bool Update, bool LimitDamping, int U>
DRAGDEM_AVX2 inline bool avx2_step(const ContactParams& p, double dt, const EntryArrays& a,
                                   const std::uint32_t* idx, double limit) {
  using V = Vec<U>;
  LawInput<V> in;
  V s1, s2;
  for (int u = 0; u < U; ++u) {
    const std::uint32_t* kb = idx + 4 * u;
    // Lane m holds entry kb[m]. Adding (shift, -0, -0, -0) to j's
    // (x, y, vx, vy) changes only x (y + -0 is y for every y), so one
    // subtraction gives (x_i - (x_j + shift), y_i - y_j, vx_i - vx_j, vy_i - vy_j).
    __m256d d[4], q[4];
    for (int m = 0; m < 4; ++m) {
      const PairState& si = a.state[a.owner[kb[m]]];
      const PairState& sj = a.state[a.partner[kb[m]]];
      const __m256d shift = _mm256_blend_pd(_mm256_set1_pd(-0.0), _mm256_broadcast_sd(a.shift + kb[m]), 0x1);
      d[m] = _mm256_sub_pd(_mm256_load_pd(&si.x), _mm256_add_pd(_mm256_load_pd(&sj.x), shift));
      q[m] = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_load_pd(&si.w)), _mm_load_pd(&sj.w), 1);
    }
    transpose(d[0], d[1], d[2], d[3]);
    transpose(q[0], q[1], q[2], q[3]);
    in.delx.v[u] = d[0], in.dely.v[u] = d[1], in.vrx.v[u] = d[2], in.vry.v[u] = d[3];
    in.wi.v[u] = q[0], in.radi.v[u] = q[1], in.wj.v[u] = q[2], in.radj.v[u] = q[3];
    in.meff.v[u] = _mm256_set_pd(a.meff[kb[3]], a.meff[kb[2]], a.meff[kb[1]], a.meff[kb[0]]);
    const __m256d sh0 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(&a.shear[kb[0]].x)),
                                             _mm_loadu_pd(&a.shear[kb[1]].x), 1);  // x0 y0 x1 y1
    const __m256d sh1 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(&a.shear[kb[2]].x)),
                                             _mm_loadu_pd(&a.shear[kb[3]].x), 1);  // x2 y2 x3 y3
    s1.v[u] = _mm256_permute4x64_pd(_mm256_unpacklo_pd(sh0, sh1), 0xD8);
    s2.v[u] = _mm256_permute4x64_pd(_mm256_unpackhi_pd(sh0, sh1), 0xD8);
  }
  const V rsq = in.delx * in.delx + in.dely * in.dely;
  LawForce<V> f =
      hertz_law(LawConstants<V>(p, dt), Update, LimitDamping, in, disk_geometry(rsq, in.radi, in.radj), s1, s2);
  // The overlap guard without a square root: overlap > limit * min(ri, rj).
  const V r_min = (in.radi + in.radj) - V(limit) * min(in.radi, in.radj);
  const V exceeded = rsq < r_min * r_min;

  int any = 0;
  for (int u = 0; u < U; ++u) {
    const std::uint32_t* kb = idx + 4 * u;
    const __m256d lo = _mm256_unpacklo_pd(s1.v[u], s2.v[u]), hi = _mm256_unpackhi_pd(s1.v[u], s2.v[u]);
    const __m256d s01 = _mm256_permute2f128_pd(lo, hi, 0x20), s23 = _mm256_permute2f128_pd(lo, hi, 0x31);
    _mm_storeu_pd(&a.shear[kb[0]].x, _mm256_castpd256_pd128(s01));
    _mm_storeu_pd(&a.shear[kb[1]].x, _mm256_extractf128_pd(s01, 1));
    _mm_storeu_pd(&a.shear[kb[2]].x, _mm256_castpd256_pd128(s23));
    _mm_storeu_pd(&a.shear[kb[3]].x, _mm256_extractf128_pd(s23, 1));
    __m256d pad = _mm256_setzero_pd();
    transpose(f.fx.v[u], f.fy.v[u], f.tor.v[u], pad);  // now one (fx, fy, tor, 0) per entry
    _mm256_store_pd(&a.force[kb[0]].fx, f.fx.v[u]);
    _mm256_store_pd(&a.force[kb[1]].fx, f.fy.v[u]);
    _mm256_store_pd(&a.force[kb[2]].fx, f.tor.v[u]);
    _mm256_store_pd(&a.force[kb[3]].fx, pad);
    for (int m = 0; m < 4; ++m) a.touch[kb[m]] = 1;
    any |= _mm256_movemask_pd(exceeded.v[u]);
  }
  return any != 0;
}

constexpr int kUnroll = 2;  // blocks of four entries side by side

template <bool Update, bool LimitDamping>
DRAGDEM_AVX2 bool avx2_blocks(const ContactParams& p, double dt, const EntryArrays& a, const std::uint32_t* idx,
                             std::uint32_t blocks, double limit) {
  bool exceeded = false;
  std::uint32_t blk = 0;
  for (; blk + kUnroll <= blocks; blk += kUnroll)
    exceeded |= avx2_step<Update, LimitDamping, kUnroll>(p, dt, a, idx + 4 * blk, limit);
  for (; blk < blocks; ++blk) exceeded |= avx2_step<Update, LimitDamping, 1>(p, dt, a, idx + 4 * blk, limit);
  return exceeded;
}

// Four particles a time: their (x, y, vx, vy) transposed into one line each,
// (w, r) interleaved into the half lines after.
DRAGDEM_AVX2 std::size_t avx2_pack(const double* x, const double* y, const double* vx, const double* vy,
                                   const double* w, const double* r, PairState* st, std::size_t lo,
                                   std::size_t hi) {
  std::size_t i = lo;
  for (; i + 4 <= hi; i += 4) {
    __m256d a = _mm256_loadu_pd(x + i), b = _mm256_loadu_pd(y + i), c = _mm256_loadu_pd(vx + i),
            d = _mm256_loadu_pd(vy + i);
    transpose(a, b, c, d);
    _mm256_store_pd(&st[i].x, a);
    _mm256_store_pd(&st[i + 1].x, b);
    _mm256_store_pd(&st[i + 2].x, c);
    _mm256_store_pd(&st[i + 3].x, d);
    const __m256d ww = _mm256_loadu_pd(w + i), rr = _mm256_loadu_pd(r + i);
    const __m256d lo2 = _mm256_unpacklo_pd(ww, rr), hi2 = _mm256_unpackhi_pd(ww, rr);  // w0 r0 w2 r2 | w1 r1 w3 r3
    _mm_store_pd(&st[i].w, _mm256_castpd256_pd128(lo2));
    _mm_store_pd(&st[i + 1].w, _mm256_castpd256_pd128(hi2));
    _mm_store_pd(&st[i + 2].w, _mm256_extractf128_pd(lo2, 1));
    _mm_store_pd(&st[i + 3].w, _mm256_extractf128_pd(hi2, 1));
  }
  return i;
}

template <bool Update>
bool avx2_dispatch(const HertzHistory& law, const EntryArrays& a, const std::uint32_t* idx, std::uint32_t blocks,
                   double limit) {
  if (law.params().limit_damping) return avx2_blocks<Update, true>(law.params(), law.dt(), a, idx, blocks, limit);
  return avx2_blocks<Update, false>(law.params(), law.dt(), a, idx, blocks, limit);
}
#endif

}  // namespace

void pack_states(const double* x, const double* y, const double* vx, const double* vy, const double* w,
                 const double* r, PairState* st, std::size_t lo, std::size_t hi) {
  std::size_t i = lo;
#if defined(__x86_64__)
  if (entry_kernel_available()) i = avx2_pack(x, y, vx, vy, w, r, st, lo, hi);
#endif
  for (; i < hi; ++i) {
    st[i].x = x[i];
    st[i].y = y[i];
    st[i].vx = vx[i];
    st[i].vy = vy[i];
    st[i].w = w[i];
    st[i].r = r[i];
  }
}

bool entry_kernel_available() {
#if defined(__x86_64__)
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2;
#else
  return false;
#endif
}

std::uint32_t select_touching(const EntryArrays& a, std::uint32_t k0, std::uint32_t k1, std::uint32_t* idx) {
  // Two passes: the contact tests, then the compaction. In one pass each
  // index store would wait for its contact test (the store's position is
  // the running count), which costs more than the second pass.
  const PairState* __restrict st = a.state;
  const std::uint32_t* __restrict owner = a.owner;
  const std::uint32_t* __restrict partner = a.partner;
  const double* __restrict shift = a.shift;
  std::uint8_t* __restrict touch = a.touch;
  std::uint8_t flag[kMaxSelect];
  for (std::uint32_t k = k0; k < k1; ++k) {
    const PairState& si = st[owner[k]];
    const PairState& sj = st[partner[k]];
    const double delx = si.x - (sj.x + shift[k]);
    const double dely = si.y - sj.y;
    const double radsum = si.r + sj.r;
    flag[k - k0] = !(delx * delx + dely * dely >= radsum * radsum);  // a NaN counts as touching
  }
  std::uint32_t n = 0;
  for (std::uint32_t k = k0; k < k1; ++k) {
    const std::uint8_t touching = flag[k - k0];
    // One test of both flags: true only on the (rare) step a contact ends.
    if (touch[k] > touching) {
      touch[k] = 0;
      a.shear[k] = {};
      a.force[k] = {};
    }
    idx[n] = k;
    n += touching;
  }
  return n;
}

bool evaluate_touching(const HertzHistory& law, const EntryArrays& a, const std::uint32_t* idx, std::uint32_t n,
                       bool update_history, double overlap_limit) {
  bool exceeded = false;
  std::uint32_t q = 0;
#if defined(__x86_64__)
  if (entry_kernel_available()) {
    const std::uint32_t blocks = n / 4;
    exceeded = update_history ? avx2_dispatch<true>(law, a, idx, blocks, overlap_limit)
                              : avx2_dispatch<false>(law, a, idx, blocks, overlap_limit);
    q = 4 * blocks;
  }
#endif
  for (; q < n; ++q) exceeded |= scalar_touching(law, a, idx[q], update_history, overlap_limit);
  return exceeded;
}

}  // namespace dragdem::contact

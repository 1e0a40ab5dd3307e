#pragma once
// The contact law (hertz_law.hpp) over a batch of touching pairs in
// structure-of-arrays form, one contact per loop iteration, which the
// compiler turns into several contacts per SIMD instruction. The law is the
// one the scalar HertzHistory runs, with its selects instead of branches, so
// the results are bit-identical to it and to LAMMPS; tests/contact checks
// this on random contacts.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "contact/hertz_history.hpp"

namespace dragdem::contact {

// A block of touching pairs: inputs (i's view, as PairInput), the history
// (updated in place) and the outputs (as PairForce).
struct ContactBatch {
  static constexpr std::size_t kCapacity = 256;
  std::size_t size = 0;
  std::uint32_t entry[kCapacity];
  double delx[kCapacity], dely[kCapacity], rsq[kCapacity], vrx[kCapacity], vry[kCapacity];
  double radi[kCapacity], radj[kCapacity], wi[kCapacity], wj[kCapacity], meff[kCapacity];
  double sx[kCapacity], sy[kCapacity];
  double fx[kCapacity], fy[kCapacity], tor[kCapacity];

  bool full() const { return size == kCapacity; }
  // Writes a candidate pair into slot q (the next free one) without taking
  // it; the caller counts it into size when the pair touches. Staging every
  // pair and counting only the touching ones avoids a hard-to-predict branch.
  void stage(std::size_t q, std::uint32_t k, const PairInput& in, double r2, Shear s) {
    entry[q] = k;
    delx[q] = in.delx;
    dely[q] = in.dely;
    rsq[q] = r2;
    vrx[q] = in.vrx;
    vry[q] = in.vry;
    radi[q] = in.radi;
    radj[q] = in.radj;
    wi[q] = in.wi;
    wj[q] = in.wj;
    meff[q] = in.meff;
    sx[q] = s.x;
    sy[q] = s.y;
  }
  void push(std::uint32_t k, const PairInput& in, double r2, Shear s) {
    stage(size, k, in, r2, s);
    ++size;
  }
};

// Evaluates every contact of the batch (update_history as in HertzHistory).
void evaluate_batch(const HertzHistory& law, ContactBatch& b, bool update_history);

}  // namespace dragdem::contact

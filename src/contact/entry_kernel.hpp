#pragma once
// The contact law straight over neighbour-list entries, in two steps per
// chunk of entries: select_touching tests every entry's pair and lists the
// touching ones (clearing the history of pairs that came apart), then
// evaluate_touching runs the law (hertz_law.hpp) over the listed entries,
// four per AVX2 instruction (eight side by side), reading both particles
// through the entry's indices and writing each entry's history, force and
// touch flag in place. Nothing is staged into a batch and copied back.
//
// The lanes run the very law HertzHistory runs, instantiated for AVX2
// registers, so the results are bit-identical to HertzHistory::evaluate and
// to LAMMPS; tests/contact/test_entry_kernel.cpp checks this on random
// entries, and tests/engine the whole trajectory against the portable staged
// path (contact/hertz_batch.hpp).
#include <cstddef>
#include <cstdint>

#include "contact/hertz_history.hpp"

namespace dragdem::contact {

// What the law reads of a particle, packed into one cache line, so a
// partner's data arrives in two loads (and transposes into lanes cheaply)
// instead of one load per array.
struct alignas(64) PairState {
  double x = 0, y = 0, vx = 0, vy = 0, w = 0, r = 0, pad0 = 0, pad1 = 0;
};

// st[i] = particle i's (x, y, vx, vy, w, r) for i in [lo, hi); the pads are
// left as they are.
void pack_states(const double* x, const double* y, const double* vx, const double* vy, const double* w,
                 const double* r, PairState* st, std::size_t lo, std::size_t hi);

// The arrays the kernel reads (particles by slot, entries by index) and
// writes (entries).
struct EntryArrays {
  const PairState* state;
  const std::uint32_t* owner;    // i of entry k
  const std::uint32_t* partner;  // j of entry k
  const double* shift;           // added to x_j: the periodic image nearest i
  const double* meff;
  Shear* shear;
  PairForce* force;
  std::uint8_t* touch;
};

// Whether this build and this CPU run the AVX2 kernel (x86-64 with AVX2).
bool entry_kernel_available();

// The entries of [k0, k1) (at most kMaxSelect) whose pairs touch, written
// to idx (room for k1 - k0) in order; the count is returned. An entry whose pair came apart
// gets zero history and force here and its touch flag cleared.
constexpr std::uint32_t kMaxSelect = 256;
std::uint32_t select_touching(const EntryArrays& a, std::uint32_t k0, std::uint32_t k1, std::uint32_t* idx);

// Evaluates the touching entries idx[0..n) (update_history as in
// HertzHistory), writing each one's force, history and touch flag, and
// returns whether one overlaps by more than overlap_limit times its smaller
// radius. Without AVX2 (entry_kernel_available() false) it runs the scalar
// law entry by entry.
bool evaluate_touching(const HertzHistory& law, const EntryArrays& a, const std::uint32_t* idx, std::uint32_t n,
                       bool update_history, double overlap_limit);

}  // namespace dragdem::contact

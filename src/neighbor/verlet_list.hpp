#pragma once
// The Verlet neighbour list: a half list (each pair once, owner slot i < j in
// storage order) in compressed rows, built from a cell grid that is periodic
// in x. Every entry carries its contact's tangential history and touch flag
// beside it, and the per-step pair force, so the force pass writes each entry
// once and a gather pass sums forces per particle in a fixed order: results
// do not depend on the number of threads.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "contact/hertz_history.hpp"
#include "core/particles.hpp"

namespace dragdem::neighbor {

struct VerletList {
  // Entries of slot i are [offset[i], offset[i+1]).
  std::vector<std::uint32_t> offset;
  std::vector<std::uint32_t> owner;  // the slot i whose row holds entry k
  std::vector<std::uint32_t> partner;
  // The pair's effective mass (contact::HertzHistory::effective_mass), fixed
  // between builds, so the force pass need not divide per contact per step.
  std::vector<double> meff;
  // Added to x[partner] to get the periodic image nearest the owner. Fixed
  // between builds because positions are wrapped into the box only at builds.
  std::vector<double> shift;
  std::vector<contact::Shear> shear;
  std::vector<std::uint8_t> touch;
  std::vector<contact::PairForce> force;
  // Entries in which slot j is the partner: rev_entry[rev_offset[j]..rev_offset[j+1]).
  std::vector<std::uint32_t> rev_offset;
  std::vector<std::uint32_t> rev_entry;
  std::vector<std::uint32_t> rev_owner;  // the partner slot j of rev_entry[m]

  std::size_t entries() const { return partner.size(); }
  std::size_t touching() const;
};

struct GridParams {
  double box_width = 0;  // periodic length in x; the box is [0, box_width)
  double skin = 0.3;
  double max_radius = 0.5;  // largest disk radius, sets the cell size
};

// Builds the list from the current positions. Pairs of two non-mobile disks
// (wall, intruder) are left out: nothing integrates their forces.
class NeighborBuilder {
 public:
  explicit NeighborBuilder(GridParams p);
  const GridParams& params() const { return p_; }

  // Storage order that sorts the particles by cell (stable, so sorting an
  // already sorted store is the identity). Positions must already be wrapped.
  const std::vector<std::uint32_t>& cell_order(const Particles& ps);
  // Fills `list` (offsets, partners, shifts, reverse index); history is left
  // zero for the caller to carry over.
  void build(const Particles& ps, VerletList& list);
  // Appends to `out` the slots binned, at the last build(), in the cells that meet
  // [x0, x1] x [y0, y1] (x periodic, so the range may leave [0, box_width)): the broad phase of
  // a body that is not a disk, without a scan of every particle. Each slot appears once.
  void slots_in_box(double x0, double x1, double y0, double y1, std::vector<std::uint32_t>& out) const;

 private:
  void make_grid(const Particles& ps);
  // A counting sort of the slots by cell: cell_of_slot_, order_, and in
  // `start` each cell's first position in order_ (size ncells + 1).
  void bin_slots(const Particles& ps, std::vector<std::uint32_t>& start);
  // Rows lo..hi of a list whose partners are in place: partners sorted, owners and effective masses set.
  static void finish_rows(const Particles& ps, VerletList& list, std::size_t lo, std::size_t hi);
  // The contact arrays and the reverse index of a list whose rows are complete.
  void index_partners(VerletList& list, std::size_t n);
  std::size_t cell_of(double x, double y) const;

  GridParams p_;
  std::size_t ncx_ = 0, ncy_ = 0;
  double cell_w_ = 0, cell_h_ = 0, ymin_ = 0;
  std::vector<std::uint32_t> cell_start_;  // size ncells+1 (slots sorted by cell)
  std::vector<std::uint32_t> cell_of_slot_;
  std::vector<std::uint32_t> order_;
  std::vector<std::uint32_t> counts_;
  std::vector<std::uint32_t> fill_;  // bin_slots' insertion points
  struct Found {
    std::uint32_t j;
    double shift;
  };
  std::uint32_t partners_of(const Particles& ps, std::size_t i, Found* __restrict out) const;
  std::vector<std::vector<Found>> found_;  // per thread, reused by every build
};

// Moves the touching contacts' history of `old` onto `list`, built from the
// same disks after a re-sort that took slot s to slot new_slot[s]: each
// contact goes to the new entry of its pair, with its sign flipped where
// the pair's owner changed. Every contact of `old` must be in `list` (the
// pair was touching, so within the skin); throws otherwise.
void carry_contacts(const VerletList& old, const std::vector<std::uint32_t>& new_slot, VerletList& list);

// Keeps touching contacts' history by the stable id pair, for checkpoints:
// saved from one list, restored onto another built in any storage order.
class HistoryCarry {
 public:
  void save(const Particles& ps, const VerletList& list);
  void restore(const Particles& ps, VerletList& list) const;
  // How many saved contacts have no entry in `list` (restore throws if any).
  std::size_t missing(const Particles& ps, const VerletList& list) const;
  // For checkpoints: the saved contacts as (id_lo, id_hi, shear of lo relative to hi).
  struct Saved {
    std::uint64_t key;
    contact::Shear s;
  };
  const std::vector<Saved>& saved() const { return saved_; }
  void set_saved(std::vector<Saved> s);

  static std::uint64_t key(std::uint32_t a, std::uint32_t b) {
    const std::uint64_t lo = a < b ? a : b, hi = a < b ? b : a;
    return (lo << 32) | hi;
  }

 private:
  // The saved contacts that have an entry in `list`, counted, and (when
  // `write` is not null) put into *write, which is `list`.
  std::size_t match(const Particles& ps, const VerletList& list, VerletList* write) const;
  std::vector<Saved> saved_;
};

}  // namespace dragdem::neighbor

#include "neighbor/verlet_list.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <omp.h>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "fmt/format.h"

namespace dragdem::neighbor {

std::size_t VerletList::touching() const {
  return static_cast<std::size_t>(std::count(touch.begin(), touch.end(), std::uint8_t{1}));
}

NeighborBuilder::NeighborBuilder(GridParams p) : p_(p) {
  const double cutoff = 2 * p_.max_radius + p_.skin;
  // The same expression as make_grid(): fewer than 3 cells across would make
  // the periodic stencil visit a column twice.
  if (!(std::floor(p_.box_width / cutoff) >= 3))
    throw Error(fmt::format(
        "box width {} is too small: the periodic cell grid needs at least 3 cells of {} "
        "(2 * largest radius + skin)",
        p_.box_width, cutoff));
}

void NeighborBuilder::make_grid(const Particles& ps) {
  const double cutoff = 2 * p_.max_radius + p_.skin;
  ncx_ = static_cast<std::size_t>(std::floor(p_.box_width / cutoff));
  cell_w_ = p_.box_width / static_cast<double>(ncx_);
  double ymin = 0, ymax = 0;
  if (ps.size() > 0) {
    auto [lo, hi] = std::minmax_element(ps.y.begin(), ps.y.end());
    ymin = *lo;
    ymax = *hi;
  }
  ymin_ = ymin - 1e-9;
  cell_h_ = cutoff;
  ncy_ = static_cast<std::size_t>(std::floor((ymax - ymin_) / cell_h_)) + 1;
}

std::size_t NeighborBuilder::cell_of(double x, double y) const {
  auto cx = static_cast<std::size_t>(std::clamp(std::floor(x / cell_w_), 0.0, double(ncx_ - 1)));
  auto cy = static_cast<std::size_t>(std::clamp(std::floor((y - ymin_) / cell_h_), 0.0, double(ncy_ - 1)));
  return cy * ncx_ + cx;
}

void NeighborBuilder::slots_in_box(double x0, double x1, double y0, double y1,
                                   std::vector<std::uint32_t>& out) const {
  if (ncx_ == 0 || cell_start_.empty()) return;
  const auto nx = static_cast<std::ptrdiff_t>(ncx_);
  const auto c0 = static_cast<std::ptrdiff_t>(std::floor(x0 / cell_w_));
  const auto c1 = std::min(static_cast<std::ptrdiff_t>(std::floor(x1 / cell_w_)), c0 + nx - 1);  // each column once
  // Rows outside the grid hold nothing but the clamped extremes, which cell_of() put in the edge rows.
  const double top = static_cast<double>(ncy_ - 1);
  const auto r0 = static_cast<std::size_t>(std::clamp(std::floor((y0 - ymin_) / cell_h_), 0.0, top));
  const auto r1 = static_cast<std::size_t>(std::clamp(std::floor((y1 - ymin_) / cell_h_), 0.0, top));
  for (std::size_t row = r0; row <= r1; ++row)
    for (std::ptrdiff_t c = c0; c <= c1; ++c) {
      const auto col = static_cast<std::size_t>(((c % nx) + nx) % nx);
      const std::size_t cell = row * ncx_ + col;
      for (std::uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) out.push_back(order_[k]);
    }
}

void NeighborBuilder::bin_slots(const Particles& ps, std::vector<std::uint32_t>& start) {
  make_grid(ps);
  const std::size_t n = ps.size(), ncells = ncx_ * ncy_;
  cell_of_slot_.resize(n);
  start.assign(ncells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell_of_slot_[i] = static_cast<std::uint32_t>(cell_of(ps.x[i], ps.y[i]));
    ++start[cell_of_slot_[i] + 1];
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  order_.resize(n);
  fill_.assign(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) order_[fill_[cell_of_slot_[i]]++] = static_cast<std::uint32_t>(i);
}

const std::vector<std::uint32_t>& NeighborBuilder::cell_order(const Particles& ps) {
  bin_slots(ps, counts_);
  return order_;
}

// Writes slot i's partners j > i (pairs within the cutoff) to out, in
// stencil order, and returns their count. Every candidate is written and
// only the count decides whether it stays: the tests' outcomes are too
// irregular for branches. No integer division per cell visited either
// (a 64-bit idiv for each of the nine cost more than the distance tests).
std::uint32_t NeighborBuilder::partners_of(const Particles& ps, std::size_t i, Found* __restrict out) const {
  const double W = p_.box_width, half = 0.5 * W, skin = p_.skin;
  const double* __restrict x = ps.x.data();
  const double* __restrict y = ps.y.data();
  const double* __restrict rad = ps.radius.data();
  const Role* __restrict role = ps.role.data();
  const std::uint32_t* __restrict order = order_.data();
  const auto nx = static_cast<std::ptrdiff_t>(ncx_);
  const auto c = static_cast<std::ptrdiff_t>(cell_of_slot_[i]);
  const std::ptrdiff_t cy = c / nx, cx = c - cy * nx;  // one division per slot, none per cell
  const bool i_mobile = is_mobile(role[i]);
  const double xi = x[i], yi = y[i], ri = rad[i];
  std::uint32_t count = 0;
  auto visit = [&](std::uint32_t k0, std::uint32_t k1) {
    for (std::uint32_t k = k0; k < k1; ++k) {
      const std::uint32_t j = order[k];
      const double d0 = xi - x[j];
      const double shift = d0 > half ? W : (d0 < -half ? -W : 0.0);
      const double delx = xi - (x[j] + shift), dely = yi - y[j];
      const double cut = ri + rad[j] + skin;
      const bool keep = (j > i) & (i_mobile | is_mobile(role[j])) & (delx * delx + dely * dely < cut * cut);
      out[count] = {j, shift};
      count += keep;
    }
  };
  for (std::ptrdiff_t dy = -1; dy <= 1; ++dy) {
    const std::ptrdiff_t yy = cy + dy;
    if (yy < 0 || yy >= static_cast<std::ptrdiff_t>(ncy_)) continue;
    const auto row = static_cast<std::size_t>(yy * nx);
    if (cx >= 1 && cx + 1 < nx) {  // three neighbouring cells, one run of slots
      const std::size_t c0 = row + static_cast<std::size_t>(cx - 1);
      visit(cell_start_[c0], cell_start_[c0 + 3]);
      continue;
    }
    for (std::ptrdiff_t dx = -1; dx <= 1; ++dx) {
      std::ptrdiff_t xx = cx + dx;  // periodic in x
      if (xx < 0) xx += nx;
      if (xx >= nx) xx -= nx;
      const std::size_t cc = row + static_cast<std::size_t>(xx);
      visit(cell_start_[cc], cell_start_[cc + 1]);
    }
  }
  return count;
}

void NeighborBuilder::build(const Particles& ps, VerletList& list) {
  // Cell membership of each slot; slots need not be sorted for correctness.
  bin_slots(ps, cell_start_);
  const std::size_t n = ps.size(), ncells = ncx_ * ncy_;

  std::uint32_t max_cell = 0;
  for (std::size_t c = 0; c < ncells; ++c) max_cell = std::max(max_cell, cell_start_[c + 1] - cell_start_[c]);
  const std::size_t room = 9 * static_cast<std::size_t>(max_cell);  // candidates of one slot, at most

  // One pass over the stencil: each thread collects the pairs of a block of
  // rows into its own buffer, then (once the offsets are known) copies them
  // into place. Partners within a row are sorted for a canonical list.
  const int threads = use_threads(n) ? omp_get_max_threads() : 1;
  if (found_.size() < static_cast<std::size_t>(threads)) found_.resize(static_cast<std::size_t>(threads));
  list.offset.assign(n + 1, 0);
#pragma omp parallel num_threads(threads)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t lo = n * t / nt, hi = n * (t + 1) / nt;
    auto& found = found_[t];
    std::size_t used = 0;
    for (std::size_t i = lo; i < hi; ++i) {
      if (found.size() < used + room) found.resize(2 * (used + room));
      const std::uint32_t count = partners_of(ps, i, found.data() + used);
      used += count;
      list.offset[i + 1] = count;
    }
    found.resize(used);
#pragma omp barrier
#pragma omp single
    {
      std::partial_sum(list.offset.begin(), list.offset.end(), list.offset.begin());
      const std::size_t m = list.offset[n];
      list.owner.resize(m);
      list.partner.resize(m);
      list.shift.resize(m);
      list.meff.resize(m);
    }  // implied barrier
    std::uint32_t k = list.offset[lo];
    for (const Found& f : found) {
      list.partner[k] = f.j;
      list.shift[k] = f.shift;
      ++k;
    }
    finish_rows(ps, list, lo, hi);
  }
  index_partners(list, n);
}

void NeighborBuilder::finish_rows(const Particles& ps, VerletList& list, std::size_t lo, std::size_t hi) {
  for (std::size_t i = lo; i < hi; ++i) {
    // Insertion sort: rows are short.
    for (std::uint32_t a = list.offset[i] + 1; a < list.offset[i + 1]; ++a)
      for (std::uint32_t b = a; b > list.offset[i] && list.partner[b - 1] > list.partner[b]; --b) {
        std::swap(list.partner[b - 1], list.partner[b]);
        std::swap(list.shift[b - 1], list.shift[b]);
      }
    const bool i_mobile = is_mobile(ps.role[i]);
    for (std::uint32_t e = list.offset[i]; e < list.offset[i + 1]; ++e) {
      const std::uint32_t j = list.partner[e];
      list.owner[e] = static_cast<std::uint32_t>(i);
      list.meff[e] = contact::HertzHistory::effective_mass(ps.mass[i], ps.mass[j], i_mobile, is_mobile(ps.role[j]));
    }
  }
}

void NeighborBuilder::index_partners(VerletList& list, std::size_t n) {
  const std::size_t m = list.offset[n];
  list.shear.assign(m, contact::Shear{});
  list.touch.assign(m, 0);
  list.force.assign(m, contact::PairForce{});

  // Reverse index, in increasing entry order for each partner.
  list.rev_offset.assign(n + 1, 0);
  for (std::size_t k = 0; k < m; ++k) ++list.rev_offset[list.partner[k] + 1];
  std::partial_sum(list.rev_offset.begin(), list.rev_offset.end(), list.rev_offset.begin());
  list.rev_entry.resize(m);
  counts_.assign(list.rev_offset.begin(), list.rev_offset.end() - 1);
  for (std::size_t k = 0; k < m; ++k) list.rev_entry[counts_[list.partner[k]]++] = static_cast<std::uint32_t>(k);
  list.rev_owner.resize(m);
  for (std::size_t j = 0; j < n; ++j)
    for (std::uint32_t r = list.rev_offset[j]; r < list.rev_offset[j + 1]; ++r) list.rev_owner[r] = static_cast<std::uint32_t>(j);
}

void carry_contacts(const VerletList& old, const std::vector<std::uint32_t>& new_slot, VerletList& list) {
  // Old rows in parallel: distinct contacts land on distinct new entries.
  const std::size_t n = old.offset.empty() ? 0 : old.offset.size() - 1;
  std::size_t wanted = 0, found = 0;
#pragma omp parallel for schedule(static) reduction(+ : wanted, found) if (use_threads(n))
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = old.offset[i]; k < old.offset[i + 1]; ++k) {
      if (!old.touch[k]) continue;
      ++wanted;
      std::uint32_t a = new_slot[i], b = new_slot[old.partner[k]];
      contact::Shear s = old.shear[k];  // of the owner relative to the partner
      if (a > b) {  // the half list's owner is the lower slot
        std::swap(a, b);
        s = {-s.x, -s.y};
      }
      for (std::uint32_t e = list.offset[a]; e < list.offset[a + 1]; ++e)
        if (list.partner[e] == b) {
          list.shear[e] = s;
          list.touch[e] = 1;
          ++found;
          break;
        }
    }
  // A touching pair is within the skin unless a grain moved more than half
  // of it in one step: the simulation has blown up, not the code.
  if (found != wanted)
    throw SimulationError(fmt::format("{} of {} touching contacts were lost at a neighbour rebuild: a grain moved more "
                                      "than half the skin in one step, so the time step is far too large for these "
                                      "speeds (or the run blew up); use a smaller time.dt, or leave it unset",
                                      wanted - found, wanted));
}

void HistoryCarry::save(const Particles& ps, const VerletList& list) {
  saved_.clear();
  const std::size_t n = list.offset.empty() ? 0 : list.offset.size() - 1;
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      if (!list.touch[k]) continue;
      const std::uint32_t a = ps.id[i], b = ps.id[list.partner[k]];
      const contact::Shear s = list.shear[k];
      saved_.push_back({key(a, b), a < b ? s : contact::Shear{-s.x, -s.y}});
    }
  std::sort(saved_.begin(), saved_.end(), [](const Saved& l, const Saved& r) { return l.key < r.key; });
}

std::size_t HistoryCarry::match(const Particles& ps, const VerletList& list, VerletList* write) const {
  if (saved_.empty()) return 0;
  const std::size_t n = list.offset.size() - 1;
  std::size_t found = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      const std::uint32_t a = ps.id[i], b = ps.id[list.partner[k]];
      const std::uint64_t kk = key(a, b);
      auto it = std::lower_bound(saved_.begin(), saved_.end(), kk,
                                 [](const Saved& s, std::uint64_t v) { return s.key < v; });
      if (it == saved_.end() || it->key != kk) continue;
      if (write) {
        write->shear[k] = a < b ? it->s : contact::Shear{-it->s.x, -it->s.y};
        write->touch[k] = 1;
      }
      ++found;
    }
  return found;
}

void HistoryCarry::restore(const Particles& ps, VerletList& list) const {
  const std::size_t found = match(ps, list, &list);
  // A touching pair is always within the skin, so it must be in the new list.
  if (found != saved_.size())
    throw Error(fmt::format("internal error: {} of {} touching contacts were not found after a "
                            "neighbour rebuild (a grain moved more than half the skin?)",
                            saved_.size() - found, saved_.size()));
}

std::size_t HistoryCarry::missing(const Particles& ps, const VerletList& list) const {
  return saved_.size() - match(ps, list, nullptr);
}

void HistoryCarry::set_saved(std::vector<Saved> s) {
  saved_ = std::move(s);
  std::sort(saved_.begin(), saved_.end(), [](const Saved& l, const Saved& r) { return l.key < r.key; });
}

}  // namespace dragdem::neighbor

#include "engine/engine.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <omp.h>

#include "contact/hertz_batch.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "fmt/format.h"

namespace dragdem::engine {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

neighbor::GridParams grid_params(const Particles& ps, const EngineParams& p) {
  double rmax = 0;
  for (double r : ps.radius) rmax = std::max(rmax, r);
  return {p.box_width, p.skin, rmax};
}

void validate(const EngineParams& p) {
  auto positive = [](double v, const char* what) {
    if (!(v > 0) || !std::isfinite(v))
      throw Error(fmt::format("{} = {}: expected a positive finite number", what, v));
  };
  positive(p.dt, "dt");
  positive(p.box_width, "box width");
  positive(p.skin, "skin");
  positive(p.contact.kn, "kn");
  if (p.contact.kt < 0 || p.contact.gamma_n < 0 || p.contact.gamma_t < 0 || p.contact.mu < 0)
    throw Error("kt, gamma_n, gamma_t and mu must be >= 0");
}

// The exact body, centred on the store's one intruder disk (its anchor).
std::unique_ptr<ExactBody> make_body(const Particles& ps, const EngineParams& p) {
  if (!p.exact_body) return nullptr;
  std::vector<std::uint32_t> anchors;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.role[i] == Role::Intruder) anchors.push_back(ps.id[i]);
  if (anchors.size() != 1)
    throw Error(fmt::format("an exact intruder surface needs exactly one intruder disk (its anchor) in the scene, "
                            "found {}; a bed prepared with intruder.surface = \"particles\" cannot be run with "
                            "\"exact\"",
                            anchors.size()));
  return std::make_unique<ExactBody>(*p.exact_body, anchors[0], ps.size());
}

}  // namespace

Engine::Engine(Particles particles, EngineParams params)
    : ps_(std::move(particles)),
      params_((validate(params), params)),
      verlet_{params_.dt, params_.inertia},
      law_(params_.contact, params_.dt),
      builder_(grid_params(ps_, params_)),
      simd_(params_.simd && contact::entry_kernel_available()),
      state_(simd_ ? ps_.size() : 0),
      kinematic_(integrate::kinematic_slots(ps_)),
      body_(make_body(ps_, params_)) {}

void Engine::setup(bool update_history) {
  rebuild();
  compute_forces(update_history);
}

void Engine::resume(std::vector<double> x_build, std::vector<double> y_build,
                    std::vector<neighbor::HistoryCarry::Saved> contacts) {
  if (x_build.size() != ps_.size() || y_build.size() != ps_.size())
    throw Error("resume: the saved build positions do not match the number of particles");
  // Build exactly the list the interrupted run had: from the positions of
  // its last build, in its storage order (the cell sort of those positions is
  // the identity, so nothing is permuted).
  std::swap(ps_.x, x_build);
  std::swap(ps_.y, y_build);
  builder_.build(ps_, list_);
  if (body_) body_->find_candidates(ps_, builder_, params_.skin, params_.box_width);
  std::swap(ps_.x, x_build);
  std::swap(ps_.y, y_build);
  x_build_ = std::move(x_build);
  y_build_ = std::move(y_build);
  if (body_) {
    // The body's contacts are not list entries: they go to the body, the rest to the list.
    body_->restore(contacts);
    std::erase_if(contacts, [&](const neighbor::HistoryCarry::Saved& c) { return body_->owns(c); });
  }
  carry_.set_saved(std::move(contacts));
  if (carry_.missing(ps_, list_) > 0) {
    // Saved with a larger skin (a bed poured with another time.skin): some
    // touching pair was beyond this skin at the last build, so that list
    // cannot be rebuilt. Build from the current positions instead, where
    // every saved pair touches.
    built_ = false;
    rebuild();
    carry_.restore(ps_, list_);
    return;
  }
  carry_.restore(ps_, list_);
  kicks_.update(ps_, verlet_);
  built_ = true;
  split_threads_ = 0;
}

void Engine::step() {
  auto t0 = Clock::now();
  ++step_;
  integrate::move_kinematic(ps_, motion_, step_, params_.dt, params_.box_width, kinematic_);
  const bool rebuild_due = integrate_first_half();
  profile_.integrate += seconds_since(t0);

  t0 = Clock::now();
  if (rebuild_due) rebuild();
  profile_.neighbor += seconds_since(t0);

  force_pass(true, true);
  ++profile_.steps;
}

bool Engine::integrate_first_half() {
  // The first half kick and drift, fused with the neighbour-list check on
  // the moved positions (one pass over memory instead of two).
  if (!built_) return true;
  const double trigger = 0.25 * params_.skin * params_.skin, dt = params_.dt;
  const std::size_t n = ps_.size();
  bool flag = false;
  const int threads = use_threads(n) ? omp_get_max_threads() : 1;
  packed_ = simd_;
#pragma omp parallel num_threads(threads) reduction(|| : flag)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t lo = n * t / nt, hi = n * (t + 1) / nt;
    // In blocks that stay in L1 between the kick and the packing of the
    // pair pass's particle data.
    for (std::size_t b = lo; b < hi; b += 512) {
      integrate::kick_drift_block(ps_, kicks_, b, std::min(hi, b + 512), dt);
      if (simd_) pack_rows(b, std::min(hi, b + 512));
    }
    const double* __restrict x = ps_.x.data();
    const double* __restrict y = ps_.y.data();
    const double* __restrict xb = x_build_.data();
    const double* __restrict yb = y_build_.data();
    bool moved = false;
    for (std::size_t i = lo; i < hi; ++i) {
      const double dx = x[i] - xb[i], dy = y[i] - yb[i];
      // Written so that a NaN position also triggers (and is caught there).
      moved |= !(dx * dx + dy * dy <= trigger);
    }
    flag = moved;
  }
  return flag;
}

void Engine::set_intruder_velocity(double vx, double vy) {
  for (std::size_t i = 0; i < ps_.size(); ++i) {
    if (ps_.role[i] != Role::Intruder) continue;
    ps_.ref_x[i] = ps_.x[i] + ps_.image[i] * params_.box_width;
    ps_.ref_y[i] = ps_.y[i];
    ps_.vx[i] = vx;
    ps_.vy[i] = vy;
  }
  motion_ = {vx, vy, step_};
}

void Engine::wrap_and_check() {
  const double W = params_.box_width;
  for (std::size_t i = 0; i < ps_.size(); ++i) {
    if (!std::isfinite(ps_.x[i]) || !std::isfinite(ps_.y[i]) || !std::isfinite(ps_.vx[i]) ||
        !std::isfinite(ps_.vy[i]))
      throw SimulationError(fmt::format(
          "step {}: particle {} has a non-finite position or velocity (x = {}, y = {}); the "
          "time step dt = {} is probably too large for this contact stiffness, try half of it",
          step_, ps_.id[i], ps_.x[i], ps_.y[i], params_.dt));
    if (ps_.y[i] < params_.y_floor || ps_.y[i] > params_.y_ceiling)
      throw SimulationError(fmt::format(
          "step {}: particle {} left the box (y = {}, allowed [{}, {}]); a grain escaping "
          "through the wall or flying off usually means dt = {} is too large",
          step_, ps_.id[i], ps_.y[i], params_.y_floor, params_.y_ceiling, params_.dt));
    if (ps_.role[i] == Role::Intruder) {
      while (ps_.x[i] >= W) { ++ps_.image[i]; ps_.x[i] -= W; }
      while (ps_.x[i] < 0) { --ps_.image[i]; ps_.x[i] += W; }
    } else if (ps_.x[i] < 0) {
      ps_.x[i] += W;
    } else if (ps_.x[i] >= W) {
      ps_.x[i] = std::max(ps_.x[i] - W, 0.0);
    }
  }
}

void Engine::rebuild() {
  wrap_and_check();
  const auto& order = builder_.cell_order(ps_);  // slot order[q] goes to slot q
  new_slot_.resize(order.size());
  for (std::size_t q = 0; q < order.size(); ++q) new_slot_[order[q]] = static_cast<std::uint32_t>(q);
  ps_.permute(order);
  packed_ = false;
  kinematic_ = integrate::kinematic_slots(ps_);
  std::swap(list_, old_list_);
  builder_.build(ps_, list_);
  if (built_) neighbor::carry_contacts(old_list_, new_slot_, list_);
  if (body_) body_->find_candidates(ps_, builder_, params_.skin, params_.box_width);
  kicks_.update(ps_, verlet_);
  x_build_ = ps_.x;
  y_build_ = ps_.y;
  built_ = true;
  split_threads_ = 0;
  ++profile_.builds;
}

void Engine::balance(int threads) {
  // Weights from the phases' measured costs per item (docs/performance.md):
  // about 2.8 ns per entry tested, 13 ns per touching contact evaluated and
  // summed, 2 ns per reverse entry and 1 ns per particle kicked. The
  // bottom of the bed has more contacts than its top, so equal particle
  // counts leave one thread waiting at the barrier.
  const auto& L = list_;
  const std::size_t n = ps_.size();
  std::vector<double> w(n);
  auto split = [&](std::vector<std::size_t>& out) {
    const double total = std::accumulate(w.begin(), w.end(), 0.0);
    out.assign(static_cast<std::size_t>(threads) + 1, n);
    out[0] = 0;
    double sum = 0;
    std::size_t t = 1;
    for (std::size_t i = 0; i < n && t < out.size() - 1; ++i) {
      sum += w[i];
      while (t < out.size() - 1 && sum >= total * static_cast<double>(t) / threads) out[t++] = i + 1;
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    double touching = 0;
    for (std::uint32_t k = L.offset[i]; k < L.offset[i + 1]; ++k) touching += L.touch[k];
    w[i] = 2.8 * (L.offset[i + 1] - L.offset[i]) + 13.0 * touching;
  }
  split(pair_split_);
  for (std::size_t i = 0; i < n; ++i) w[i] = 2.0 * (L.rev_offset[i + 1] - L.rev_offset[i]) + 1.0;
  split(gather_split_);
  split_threads_ = threads;
}

void Engine::compute_forces(bool update_history) { force_pass(update_history, false); }

void Engine::force_pass(bool update_history, bool final_kick) {
  // Each thread owns the rows [lo, hi): it sums the forces of its own
  // entries on their owners as it evaluates them, then (after a barrier, once
  // every entry's force is known) the reverse entries on their partners.
  // Every particle's sum runs in the same order whatever the thread count.
  const std::size_t n = ps_.size();
  const int threads = use_threads(n) ? omp_get_max_threads() : 1;
  if (batches_.size() < static_cast<std::size_t>(threads)) batches_.resize(static_cast<std::size_t>(threads));
  if (split_threads_ != threads) balance(threads);
  bool exceeded = false;
  const auto t0 = Clock::now();
  // The exact body's contacts see the same positions and velocities as the pairs: evaluated
  // before the pass (which zeroes the forces and, in a step, kicks), added after it.
  const auto body_overlap = body_ ? body_->evaluate(ps_, law_, params_.box_width, update_history,
                                                    params_.max_overlap_fraction)
                                  : std::nullopt;
  auto t_pair = t0;
#pragma omp parallel num_threads(threads) reduction(|| : exceeded)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    // Fewer threads than asked (inside another parallel region): even
    // blocks. The results are the same for any split.
    const bool balanced = nt == static_cast<std::size_t>(threads);
    const std::size_t even_lo = n * t / nt, even_hi = n * (t + 1) / nt;
    const std::size_t p_lo = balanced ? pair_split_[t] : even_lo, p_hi = balanced ? pair_split_[t + 1] : even_hi;
    const std::size_t g_lo = balanced ? gather_split_[t] : even_lo, g_hi = balanced ? gather_split_[t + 1] : even_hi;
    if (simd_) {
      if (!packed_) {
        pack_rows(even_lo, even_hi);
#pragma omp barrier
      }
      exceeded = pair_rows_simd(p_lo, p_hi, update_history);
    } else {
      exceeded = pair_rows(p_lo, p_hi, batches_[t], update_history);
    }
#pragma omp barrier
#pragma omp master
    t_pair = Clock::now();
    gather_rows(g_lo, g_hi, final_kick);
  }
  packed_ = false;
  profile_.pair += std::chrono::duration<double>(t_pair - t0).count();
  profile_.gather += seconds_since(t_pair);
  overlap_exceeded_ = exceeded;
  if (overlap_exceeded_) report_overlap();
  if (body_) body_pass(body_overlap, final_kick);
}

void Engine::body_pass(std::optional<std::uint32_t> worst, bool final_kick) {
  const auto t0 = Clock::now();
  if (worst) {
    const std::uint32_t i = *worst;
    double overlap = 0;
    for (const auto& c : body_->contacts())
      if (c.slot == i) overlap = c.overlap;
    throw SimulationError(
        fmt::format("step {}: grain {} overlaps the exact intruder by {:.3g} of its radius (limit {}); the time step "
                    "dt = {} is too large for the impact speeds here: use a smaller dt (e.g. half) or a larger "
                    "[time] contact_steps",
                    step_, ps_.id[i], overlap / ps_.radius[i], params_.max_overlap_fraction, params_.dt),
        {ps_.id[i], body_->anchor_id()});
  }
  body_->add_forces(ps_);
  // The grains were kicked with their pair forces and gravity (gather_rows): the touching ones
  // get the rest of their half kick from the body's force, so the cost stays with the contacts
  // and the fused, parallel kick of every other grain is untouched.
  if (final_kick)
    for (const auto& c : body_->contacts()) {
      const std::uint32_t i = c.slot;
      ps_.vx[i] += kicks_.dtfm[i] * c.force.fx;
      ps_.vy[i] += kicks_.dtfm[i] * c.force.fy;
      ps_.omega[i] += kicks_.dtirotate[i] * (-ps_.radius[i] * c.force.tor);
    }
  profile_.pair += seconds_since(t0);
}

namespace {

// Stages the entries [k0, k1) (at most a batch) into b and counts the
// touching ones; forgets the history of pairs that came apart. A loop with
// no call in it, over restrict parameters (GCC trusts those, not restrict
// locals), so the compiler keeps everything in registers.
void stage_entries(const double* __restrict x, const double* __restrict y, const double* __restrict vx,
                   const double* __restrict vy, const double* __restrict w, const double* __restrict rad,
                   const std::uint32_t* __restrict owner, const std::uint32_t* __restrict partner,
                   const double* __restrict shift, const double* __restrict meff, std::uint8_t* __restrict touch,
                   contact::Shear* __restrict shear, contact::PairForce* __restrict force, std::uint32_t k0,
                   std::uint32_t k1, contact::ContactBatch& b) {
  std::size_t size = 0;
  for (std::uint32_t k = k0; k < k1; ++k) {
    const std::uint32_t i = owner[k], j = partner[k];
    const double delx = x[i] - (x[j] + shift[k]);
    const double dely = y[i] - y[j];
    const double rsq = delx * delx + dely * dely;
    const double ri = rad[i], rj = rad[j], radsum = ri + rj;
    const bool touching = !(rsq >= radsum * radsum);  // a NaN counts as touching and fails later
    // One test of both flags: true only on the (rare) step a contact ends.
    if (touch[k] > static_cast<std::uint8_t>(touching)) {
      // Apart: forget the history. The force of a non-touching entry is
      // kept at zero, so it is written only when the contact ends.
      touch[k] = 0;
      shear[k] = {};
      force[k] = {};
    }
    b.stage(size, k, {delx, dely, vx[i] - vx[j], vy[i] - vy[j], ri, rj, w[i], w[j], meff[k]}, rsq, shear[k]);
    size += touching;
  }
  b.size = size;
}

}  // namespace

bool Engine::pair_rows(std::size_t lo, std::size_t hi, contact::ContactBatch& b, bool update_history) {
  // Over the entries of the rows, flat (short rows make loop exits costly),
  // a batch-sized chunk at a time: stage every pair, count the touching
  // ones, run the law over them in SIMD lanes (contact/hertz_batch.hpp),
  // store the results and add each force to its owner's sum.
  auto& L = list_;
  const double limit = params_.max_overlap_fraction;
  const std::uint32_t* __restrict owner = L.owner.data();
  std::uint8_t* __restrict touch = L.touch.data();
  contact::Shear* __restrict shear = L.shear.data();
  contact::PairForce* __restrict force = L.force.data();
  const double* __restrict rad = ps_.radius.data();
  double* __restrict fx = ps_.fx.data();
  double* __restrict fy = ps_.fy.data();
  double* __restrict tq = ps_.torque.data();
  for (std::size_t i = lo; i < hi; ++i) fx[i] = fy[i] = tq[i] = 0.0;
  bool exceeded = false;
  const std::uint32_t end = L.offset[hi];
  for (std::uint32_t k0 = L.offset[lo]; k0 < end; k0 += contact::ContactBatch::kCapacity) {
    const std::uint32_t k1 = std::min<std::uint32_t>(end, k0 + contact::ContactBatch::kCapacity);
    stage_entries(ps_.x.data(), ps_.y.data(), ps_.vx.data(), ps_.vy.data(), ps_.omega.data(), rad, owner,
                  L.partner.data(), L.shift.data(), L.meff.data(), touch, shear, force, k0, k1, b);
    contact::evaluate_batch(law_, b, update_history);
    for (std::size_t q = 0; q < b.size; ++q) {
      const std::uint32_t k = b.entry[q], i = owner[k];
      force[k] = {b.fx[q], b.fy[q], b.tor[q]};
      shear[k] = {b.sx[q], b.sy[q]};
      touch[k] = 1;
      fx[i] += b.fx[q];
      fy[i] += b.fy[q];
      tq[i] -= rad[i] * b.tor[q];
      // The overlap guard without a square root: overlap > limit * min(ri, rj).
      const double r_min = b.radi[q] + b.radj[q] - limit * std::min(b.radi[q], b.radj[q]);
      exceeded |= b.rsq[q] < r_min * r_min;
    }
  }
  b.size = 0;
  return exceeded;
}

void Engine::pack_rows(std::size_t lo, std::size_t hi) {
  contact::pack_states(ps_.x.data(), ps_.y.data(), ps_.vx.data(), ps_.vy.data(), ps_.omega.data(),
                       ps_.radius.data(), state_.data(), lo, hi);
}

bool Engine::pair_rows_simd(std::size_t lo, std::size_t hi, bool update_history) {
  // A chunk of entries at a time: pick the touching ones, run the list
  // kernel over them, then add their forces to their owners while still in
  // cache (in entry order, as the staged path does).
  auto& L = list_;
  const std::uint32_t* __restrict owner = L.owner.data();
  const contact::PairForce* __restrict force = L.force.data();
  const double* __restrict rad = ps_.radius.data();
  double* __restrict fx = ps_.fx.data();
  double* __restrict fy = ps_.fy.data();
  double* __restrict tq = ps_.torque.data();
  for (std::size_t i = lo; i < hi; ++i) fx[i] = fy[i] = tq[i] = 0.0;
  const contact::EntryArrays a{state_.data(), owner,         L.partner.data(), L.shift.data(),
                               L.meff.data(),  L.shear.data(), L.force.data(),   L.touch.data()};
  bool exceeded = false;
  constexpr std::uint32_t kChunk = contact::kMaxSelect;
  std::uint32_t idx[kChunk];
  const std::uint32_t end = L.offset[hi];
  for (std::uint32_t k0 = L.offset[lo]; k0 < end; k0 += kChunk) {
    const std::uint32_t k1 = std::min(end, k0 + kChunk);
    const std::uint32_t n = contact::select_touching(a, k0, k1, idx);
    exceeded |= contact::evaluate_touching(law_, a, idx, n, update_history, params_.max_overlap_fraction);
    for (std::uint32_t q = 0; q < n; ++q) {
      const std::uint32_t k = idx[q], i = owner[k];
      fx[i] += force[k].fx;
      fy[i] += force[k].fy;
      tq[i] -= rad[i] * force[k].tor;
    }
  }
  return exceeded;
}

void Engine::gather_rows(std::size_t lo, std::size_t hi, bool final_kick) {
  // The reverse entries (those naming a slot of these rows as partner), flat
  // and in entry order; then gravity and (in a step) the second half kick.
  const auto& L = list_;
  const double g = params_.gravity;
  const std::uint32_t* __restrict rev_entry = L.rev_entry.data();
  const std::uint32_t* __restrict rev_owner = L.rev_owner.data();
  const contact::PairForce* __restrict force = L.force.data();
  const double* __restrict rad = ps_.radius.data();
  double* __restrict fx = ps_.fx.data();
  double* __restrict fy = ps_.fy.data();
  double* __restrict tq = ps_.torque.data();
  for (std::uint32_t m = L.rev_offset[lo], end = L.rev_offset[hi]; m < end; ++m) {
    const std::uint32_t j = rev_owner[m];
    const contact::PairForce& f = force[rev_entry[m]];
    fx[j] -= f.fx;
    fy[j] -= f.fy;
    tq[j] -= rad[j] * f.tor;
  }
  integrate::gravity_kick_block(ps_, kicks_, lo, hi, g, final_kick);
}

void Engine::report_overlap() const {
  for (std::size_t i = 0; i < ps_.size(); ++i)
    for (std::uint32_t k = list_.offset[i]; k < list_.offset[i + 1]; ++k) {
      const std::uint32_t j = list_.partner[k];
      const double delx = ps_.x[i] - (ps_.x[j] + list_.shift[k]), dely = ps_.y[i] - ps_.y[j];
      const double ri = ps_.radius[i], rj = ps_.radius[j];
      const double frac = (ri + rj - std::sqrt(delx * delx + dely * dely)) / std::min(ri, rj);
      if (frac > params_.max_overlap_fraction)
        throw SimulationError(fmt::format(
            "step {}: particles {} and {} overlap by {:.3g} of the smaller radius (limit {}); "
            "the time step dt = {} is too large for the impact speeds here: use a smaller dt "
            "(e.g. half) or a larger [time] contact_steps",
            step_, ps_.id[i], ps_.id[j], frac, params_.max_overlap_fraction, params_.dt),
            {ps_.id[i], ps_.id[j]});
    }
  throw SimulationError(fmt::format("step {}: overlap above the limit", step_));
}

std::vector<neighbor::HistoryCarry::Saved> Engine::contacts() const {
  neighbor::HistoryCarry c;
  c.save(ps_, list_);
  if (!body_) return c.saved();
  auto all = c.saved();
  for (const auto& b : body_->saved()) all.push_back(b);
  return all;
}

double Engine::kinetic_energy() const {
  const double I = integrate::inertia_factor(params_.inertia);
  double e = 0;
  for (std::size_t i = 0; i < ps_.size(); ++i) {
    if (!is_mobile(ps_.role[i])) continue;
    const double m = ps_.mass[i], r = ps_.radius[i];
    e += 0.5 * m * (ps_.vx[i] * ps_.vx[i] + ps_.vy[i] * ps_.vy[i]) +
         0.5 * I * m * r * r * ps_.omega[i] * ps_.omega[i];
  }
  return e;
}

}  // namespace dragdem::engine

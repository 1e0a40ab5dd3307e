#pragma once
// The time stepper: one velocity-Verlet step of every disk in the scene, as
// LAMMPS's Verlet loop does it (initial integrate, neighbour check, pair
// forces, gravity, final integrate), each phase timed into a profile.
//
// The engine knows disks and contacts only; what the disks mean (bed,
// wall, intruder) and what is measured live in the layers above.
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "body/exact_outline.hpp"
#include "contact/entry_kernel.hpp"
#include "contact/hertz_batch.hpp"
#include "contact/hertz_history.hpp"
#include "core/particles.hpp"
#include "engine/exact_body.hpp"
#include "integrate/velocity_verlet.hpp"
#include "neighbor/verlet_list.hpp"

namespace dragdem::engine {

struct EngineParams {
  contact::ContactParams contact;
  double dt = 1e-4;
  integrate::Inertia inertia = integrate::Inertia::Sphere;
  double gravity = 1.0;  // acceleration along -y
  double box_width = 0;  // periodic in x: [0, box_width)
  double skin = 0.3;
  // The AVX2 list kernel (contact/entry_kernel.hpp) where the CPU has it;
  // false forces the portable staged path. Both give the same bits.
  bool simd = true;
  // Guards: a run stops with a SimulationError when an overlap exceeds this
  // fraction of the smaller radius, or a disk leaves [y_floor, y_ceiling].
  double max_overlap_fraction = 0.1;
  double y_floor = -2.0;
  double y_ceiling = 1e4;
  // The `exact` intruder surface: grains touch this outline, centred on the one intruder disk
  // of the store (its anchor, engine/exact_body.hpp). Unset: every contact is disk-disk.
  std::optional<body::ExactOutline> exact_body;
};

// Wall-clock seconds spent in each phase of the step.
struct Profile {
  double integrate = 0, neighbor = 0, pair = 0, gather = 0;
  std::int64_t steps = 0, builds = 0;
  double total() const { return integrate + neighbor + pair + gather; }
};

class Engine {
 public:
  Engine(Particles particles, EngineParams params);

  // The first force evaluation of a fresh run. Like LAMMPS's setup, it does
  // not advance contact histories (update_history = false by default).
  void setup(bool update_history = false);
  // Continues a restored state exactly: rebuilds the neighbour list from the
  // positions of the last build, puts back the saved contact histories and
  // keeps the saved forces (no force evaluation).
  void resume(std::vector<double> x_build, std::vector<double> y_build,
              std::vector<neighbor::HistoryCarry::Saved> contacts);

  void step();

  // Starts (or stops, with 0) the kinematic motion of the intruder disks from
  // their current positions at the current step.
  void set_intruder_velocity(double vx, double vy);
  const integrate::KinematicMotion& intruder_motion() const { return motion_; }
  void set_intruder_motion(const integrate::KinematicMotion& m) { motion_ = m; }

  std::int64_t step_count() const { return step_; }
  void set_step_count(std::int64_t s) { step_ = s; }
  double time() const { return static_cast<double>(step_) * params_.dt; }
  const EngineParams& params() const { return params_; }
  const Particles& particles() const { return ps_; }
  Particles& mutable_particles() { return ps_; }
  const neighbor::VerletList& list() const { return list_; }
  const Profile& profile() const { return profile_; }
  const std::vector<double>& x_build() const { return x_build_; }
  const std::vector<double>& y_build() const { return y_build_; }
  // The touching contacts keyed by stable ids (for checkpoints).
  std::vector<neighbor::HistoryCarry::Saved> contacts() const;
  double kinetic_energy() const;  // translational + rotational, mobile grains only
  // The exact intruder, if EngineParams::exact_body was set (its contacts of the last force pass).
  const ExactBody* exact_body() const { return body_.get(); }


 private:
  bool integrate_first_half();  // true when the neighbour list must be rebuilt
  void rebuild();
  void wrap_and_check();
  void compute_forces(bool update_history);
  // Pair forces, gravity and (in a step) the second half kick, in one
  // parallel region; each thread owns a block of rows (slots [lo, hi)).
  void force_pass(bool update_history, bool final_kick);
  bool pair_rows(std::size_t lo, std::size_t hi, contact::ContactBatch& b, bool update_history);
  bool pair_rows_simd(std::size_t lo, std::size_t hi, bool update_history);
  void pack_rows(std::size_t lo, std::size_t hi);
  void gather_rows(std::size_t lo, std::size_t hi, bool final_kick);
  // Splits the rows among `threads` threads in proportion to each phase's
  // cost (entries, touching contacts, reverse entries), set after a build.
  void balance(int threads);
  [[noreturn]] void report_overlap() const;
  // The exact body's contacts (evaluated before the pair pass) added after it and gravity: the
  // overlap guard, the forces, and in a step the touching grains' half kick by the body's force.
  void body_pass(std::optional<std::uint32_t> worst, bool final_kick);

  Particles ps_;
  EngineParams params_;
  integrate::VerletParams verlet_;
  contact::HertzHistory law_;
  neighbor::NeighborBuilder builder_;
  neighbor::VerletList list_;
  neighbor::HistoryCarry carry_;  // for resume() only
  // At a rebuild: the list before it (its contacts are carried over) and
  // where the re-sort took each slot.
  neighbor::VerletList old_list_;
  std::vector<std::uint32_t> new_slot_;
  integrate::KinematicMotion motion_;
  std::vector<double> x_build_, y_build_;
  std::int64_t step_ = 0;
  integrate::KickFactors kicks_;
  bool simd_ = false;  // params_.simd and the CPU has AVX2
  // ps_'s pair-pass data packed (simd_ only; the particle count never
  // changes): by the first half kick in a step, else at the start of the
  // force pass (packed_ says which is due).
  std::vector<contact::PairState> state_;
  bool packed_ = false;
  std::vector<std::uint32_t> kinematic_;  // the intruder disks' slots, in storage order
  std::vector<contact::ContactBatch> batches_;  // one per thread, reused every step
  // Thread t's rows: [pair_split_[t], pair_split_[t+1]) in the pair phase,
  // [gather_split_[t], ...) in the gather phase; for split_threads_ threads
  // and the current list (0: due).
  std::vector<std::size_t> pair_split_, gather_split_;
  int split_threads_ = 0;
  bool overlap_exceeded_ = false;
  bool built_ = false;
  std::unique_ptr<ExactBody> body_;
  Profile profile_;
};

}  // namespace dragdem::engine

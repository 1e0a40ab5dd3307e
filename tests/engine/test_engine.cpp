// Engine-level guarantees: thread-count independence, exact continuation
// from a checkpoint, history across neighbour rebuilds, and a fixed-seed
// regression hash that guards the trajectory while the code is optimised.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>

#include "core/parallel.hpp"
#include "engine/engine.hpp"
#include "io/checkpoint.hpp"
#include "scene/scene.hpp"

namespace {

using namespace dragdem;

// FNV-1a over the full state, visited by stable id so storage order does not matter.
std::uint64_t state_hash(const engine::Engine& e) {
  std::uint64_t h = 1469598103934665603ULL;
  auto eat = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ULL;
  };
  const Particles& ps = e.particles();
  for (std::uint32_t id = 0; id < ps.size(); ++id) {
    const auto s = ps.index_of_id(id);
    for (const auto* v : {&ps.x, &ps.y, &ps.vx, &ps.vy, &ps.omega, &ps.fx, &ps.fy, &ps.torque}) eat(&(*v)[s], 8);
  }
  for (const auto& c : e.contacts()) eat(&c, sizeof c);
  return h;
}

engine::EngineParams params_for(double width) {
  engine::EngineParams p;
  p.contact.mu = 0.5;
  p.dt = 1e-4;
  p.box_width = width;
  p.y_ceiling = 1e3;
  return p;
}

// A small bed falling around a small disk intruder: many contacts form,
// slide and break within a few thousand steps.
scene::Scene small_scene(std::uint64_t seed = 7) {
  scene::BedParams bed;
  bed.width = 16;
  bed.grains = 400;
  bed.seed = seed;
  scene::Placement pl;
  pl.shape = body::with_size(body::default_shape("S3"), 4, 4);
  pl.depth = 5;
  return scene::pour(bed, pl);
}

std::unique_ptr<engine::Engine> small_engine(bool simd = true) {
  auto sc = small_scene();
  auto p = params_for(16);
  p.simd = simd;
  auto e = std::make_unique<engine::Engine>(std::move(sc.particles), p);
  e->setup();
  return e;
}

struct Threads {
  explicit Threads(int n) : saved(omp_get_max_threads()), saved_min(parallel_min_particles()) {
    omp_set_num_threads(n);
    parallel_min_particles() = 0;  // thread even this small system
  }
  ~Threads() {
    omp_set_num_threads(saved);
    parallel_min_particles() = saved_min;
  }
  int saved;
  std::size_t saved_min;
};

std::uint64_t run_hash(int threads, int steps, double intruder_v, bool simd = true) {
  Threads t(threads);
  auto e = small_engine(simd);
  for (int k = 0; k < steps / 2; ++k) e->step();
  e->set_intruder_velocity(intruder_v, 0);
  for (int k = 0; k < steps / 2; ++k) e->step();
  EXPECT_GT(e->contacts().size(), 80u) << "the test needs a bed full of contacts";
  return state_hash(*e);
}

TEST(Determinism, FinalStateIdenticalForOneTwoAndThreeThreads) {
  // 4 time units: the bed lands on the wall and around the intruder.
  const auto h1 = run_hash(1, 40000, 2.0);
  const auto h2 = run_hash(2, 40000, 2.0);
  EXPECT_EQ(h1, h2);
  // Three threads put the row splits (weighted by contacts) elsewhere.
  EXPECT_EQ(h1, run_hash(3, 40000, 2.0));
  // And the hash does see the dynamics: another velocity gives another state.
  EXPECT_NE(h1, run_hash(1, 40000, 3.0));
}

TEST(Determinism, StepsInsideAnotherParallelRegionGiveTheSameBits) {
  // Inside an active parallel region the engine's own regions get one
  // thread, not the two its row splits were made for.
  Threads t(2);
  auto straight = small_engine(), nested = small_engine();
  straight->set_intruder_velocity(2.0, 0);
  nested->set_intruder_velocity(2.0, 0);
  for (int k = 0; k < 1000; ++k) straight->step();
#pragma omp parallel num_threads(2)
#pragma omp single
  for (int k = 0; k < 1000; ++k) nested->step();
  EXPECT_EQ(state_hash(*nested), state_hash(*straight));
}

TEST(Kernels, ListKernelAndPortablePathGiveTheSameBits) {
  // The AVX2 list kernel (contact/entry_kernel.hpp) against the portable
  // staged path, on 1 and 2 threads, through contacts forming and breaking
  // and many neighbour rebuilds.
  if (!contact::entry_kernel_available()) GTEST_SKIP() << "this CPU has no AVX2";
  const auto portable = run_hash(1, 40000, 2.0, false);
  EXPECT_EQ(portable, run_hash(1, 40000, 2.0, true));
  EXPECT_EQ(portable, run_hash(2, 40000, 2.0, true));
}

TEST(Checkpoint, SaveLoadContinueEqualsRunningStraightThrough) {
  auto straight = small_engine();
  auto split = small_engine();
  straight->set_intruder_velocity(2.0, 0);
  split->set_intruder_velocity(2.0, 0);
  for (int k = 0; k < 40000; ++k) straight->step();
  for (int k = 0; k < 30000; ++k) split->step();

  io::Checkpoint ck;
  ck.step = split->step_count();
  ck.dt = split->params().dt;
  ck.box_width = split->params().box_width;
  ck.particles = split->particles();
  ck.x_build = split->x_build();
  ck.y_build = split->y_build();
  ck.motion = split->intruder_motion();
  ck.contacts = split->contacts();
  ASSERT_GT(ck.contacts.size(), 20u);
  auto back = io::decode_checkpoint(io::encode_checkpoint(ck), "memory");
  split.reset();

  engine::Engine resumed(std::move(back.particles), params_for(16));
  resumed.set_step_count(back.step);
  resumed.set_intruder_motion(back.motion);
  resumed.resume(std::move(back.x_build), std::move(back.y_build), std::move(back.contacts));
  for (int k = 0; k < 10000; ++k) resumed.step();
  EXPECT_EQ(resumed.step_count(), straight->step_count());
  EXPECT_EQ(state_hash(resumed), state_hash(*straight));
}

TEST(Checkpoint, ResumesWithASmallerSkinThanTheSavingRun) {
  // A bed saved by a run with skin 0.3 and continued with skin 0.02: the
  // list of the saving run's last build cannot be rebuilt with that skin
  // (pairs that touch now were farther apart then), so the engine builds
  // from the current positions and keeps every contact's history.
  auto e = small_engine();
  e->set_intruder_velocity(2.0, 0);
  for (int k = 0; k < 30000; ++k) e->step();
  auto contacts = e->contacts();
  ASSERT_GT(contacts.size(), 20u);
  // The saving run's last build saw one grain of a touching pair 0.1 d
  // away from where it is now (up to half of its skin, 0.15 d, is allowed).
  std::vector<double> xb = e->x_build(), yb = e->y_build();
  const auto& ps = e->particles();
  const std::size_t a = ps.index_of_id(static_cast<std::uint32_t>(contacts.front().key >> 32));
  const std::size_t b = ps.index_of_id(static_cast<std::uint32_t>(contacts.front().key & 0xffffffffu));
  const std::size_t slot = is_mobile(ps.role[a]) ? a : b, other = slot == a ? b : a;
  double ux = ps.x[slot] - ps.x[other], uy = ps.y[slot] - ps.y[other];
  ux -= 16.0 * std::round(ux / 16.0);  // the periodic image
  const double len = std::hypot(ux, uy);
  xb[slot] = ps.x[slot] + 0.1 * ux / len;  // straight away from its partner
  yb[slot] = ps.y[slot] + 0.1 * uy / len;
  auto p = params_for(16);
  p.skin = 0.02;
  engine::Engine resumed(e->particles(), p);
  resumed.set_step_count(e->step_count());
  resumed.set_intruder_motion(e->intruder_motion());
  resumed.resume(xb, yb, contacts);
  auto sorted = [](std::vector<neighbor::HistoryCarry::Saved> v) {
    std::sort(v.begin(), v.end(), [](const auto& l, const auto& r) { return l.key < r.key; });
    return v;
  };
  const auto before = sorted(contacts), after = sorted(resumed.contacts());
  ASSERT_EQ(after.size(), before.size());
  for (std::size_t c = 0; c < before.size(); ++c) {
    EXPECT_EQ(after[c].key, before[c].key);
    EXPECT_EQ(after[c].s.x, before[c].s.x);
    EXPECT_EQ(after[c].s.y, before[c].s.y);
  }
  for (int k = 0; k < 2000; ++k) resumed.step();
  EXPECT_GT(resumed.list().touching(), 20u);
}

// One grain resting on a fixed disk, slightly off the top, under gravity
// (overlap near the static one, so it does not bounce): it rolls and slides
// off in one long contact, then falls free.
engine::Engine rolling(double skin) {
  Particles ps;
  ps.add({.x = 5.0, .y = 5.0, .radius = 0.5, .role = Role::Wall}, 1.0);
  ps.add({.x = 5.02, .y = 5.0 + std::sqrt(std::pow(1.0 - 8.5e-5, 2) - 0.02 * 0.02), .radius = 0.5, .role = Role::Grain}, 1.0);
  auto p = params_for(20);
  p.skin = skin;
  p.dt = 2e-5;
  p.y_floor = -100;
  engine::Engine e(std::move(ps), p);
  e.setup();
  return e;
}

TEST(History, SurvivesRebuildsAndIsZeroedOnSeparation) {
  auto fine = rolling(0.002);  // rebuilds every few steps
  auto coarse = rolling(2.0);  // never needs to rebuild during the contact
  bool separated = false;
  std::int64_t builds_in_contact = 0, contact_steps = 0;
  for (int k = 0; k < 400000 && !separated; ++k) {
    const auto b = fine.profile().builds;
    fine.step();
    coarse.step();
    const bool touching = fine.list().touching() > 0;
    if (touching && fine.profile().builds != b) ++builds_in_contact;
    if (touching) ++contact_steps;
    if (contact_steps > 1000 && !touching) separated = true;
    // Same pair, same history: the trajectories agree bit for bit.
    ASSERT_EQ(state_hash(fine), state_hash(coarse)) << "step " << k;
  }
  ASSERT_TRUE(separated);
  EXPECT_GT(builds_in_contact, 200);
  EXPECT_LE(coarse.profile().builds, 3);
  // After separation the entry's history is exactly zero.
  for (std::size_t k = 0; k < coarse.list().entries(); ++k) {
    EXPECT_EQ(coarse.list().touch[k], 0);
    EXPECT_EQ(coarse.list().shear[k].x, 0.0);
    EXPECT_EQ(coarse.list().shear[k].y, 0.0);
  }
}

TEST(Regression, FixedSeedTrajectoryIsUnchanged) {
  // Guards the physics while the engine is optimised: a change of this hash
  // must be justified (e.g. a new summation order) and the LAMMPS fixture
  // tests must still pass. Recompute with DRAGDEM_PRINT_HASH=1.
  const std::uint64_t h = run_hash(1, 40000, 2.0);
  if (std::getenv("DRAGDEM_PRINT_HASH")) std::printf("regression hash: 0x%016llx\n", (unsigned long long)h);
  EXPECT_EQ(h, 0xf9be94ad001e148fULL);
}

}  // namespace

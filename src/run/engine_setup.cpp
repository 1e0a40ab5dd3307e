#include "run/engine_setup.hpp"

#include <omp.h>

#include <algorithm>

#include "fmt/format.h"
#include "run/bed.hpp"

namespace dragdem::run {

void say(bool quiet, const std::string& s) {
  if (!quiet) fmt::print(stderr, "{}\n", s);
}

double top_of(const Particles& ps) {
  double top = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) top = std::max(top, ps.y[i] + ps.radius[i]);
  return top;
}

// Room above the bed for grains thrown up by a fast intruder.
double ceiling_for(const Particles& ps, double v, double g) {
  return top_of(ps) + 100 + (g > 0 ? 2 * (v + 1) * (v + 1) / g : 1000);
}

io::Checkpoint checkpoint_of(const engine::Engine& e, nlohmann::json meta) {
  io::Checkpoint ck;
  ck.meta = std::move(meta);
  ck.step = e.step_count();
  ck.dt = e.params().dt;
  ck.box_width = e.params().box_width;
  ck.particles = e.particles();
  ck.x_build = e.x_build();
  ck.y_build = e.y_build();
  ck.motion = e.intruder_motion();
  ck.contacts = e.contacts();
  return ck;
}

void set_threads(int threads) {
  if (threads > 0) omp_set_num_threads(threads);
}

engine::EngineParams engine_params(const config::Config& c, double dt, double width) {
  engine::EngineParams p;
  p.contact = c.material.contact;
  p.dt = dt;
  p.inertia = c.material.inertia;
  p.gravity = c.time.gravity;
  p.box_width = width;
  p.skin = c.time.skin;
  p.max_overlap_fraction = c.time.max_overlap;
  if (c.intruder.surface == body::SurfaceKind::Exact) p.exact_body = exact_outline_of(c);
  return p;
}

std::unique_ptr<engine::Engine> engine_from(io::Checkpoint ck, const engine::EngineParams& p) {
  auto e = std::make_unique<engine::Engine>(std::move(ck.particles), p);
  e->set_step_count(ck.step);
  e->set_intruder_motion(ck.motion);
  e->resume(std::move(ck.x_build), std::move(ck.y_build), std::move(ck.contacts));
  return e;
}

}  // namespace dragdem::run

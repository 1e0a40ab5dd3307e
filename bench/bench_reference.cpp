// The reference system of the README's performance figures: a settled bed
// 100 d wide and about 65 d deep (6500 grains), an S3 disk intruder at
// h = 30, mu = 0.1, dragged at v = 2. Prepares the bed once (cached), then
// times a fixed number of drag steps at each thread count and prints ns per
// grain-step with the time split per phase.
#include <omp.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "CLI/CLI.hpp"
#include "config/config.hpp"
#include "core/parallel.hpp"
#include "fmt/format.h"
#include "io/checkpoint.hpp"
#include "config/time_step.hpp"
#include "run/bed.hpp"
#include "run/drag_run.hpp"
#include "run/engine_setup.hpp"
#include "scene/tile.hpp"

using namespace dragdem;

int main(int argc, char** argv) {
  CLI::App app{"dragdem reference-system benchmark"};
  int steps = 4000, warmup = 500, grains = 6500;
  double width = 100, depth = 30;
  std::vector<int> threads{1, 2};
  std::string cache = "build/bench-beds";
  app.add_option("--steps", steps, "timed steps per thread count");
  app.add_option("--warmup", warmup, "untimed steps before timing");
  app.add_option("--grains", grains, "grains in the bed (the reference: 6500)");
  app.add_option("--width", width, "box width (the reference: 100)");
  app.add_option("--depth", depth, "intruder depth h (the reference: 30)");
  app.add_option("--threads", threads, "thread counts to time");
  app.add_option("--cache", cache, "where the prepared bed is kept");
  double skin = 0.3, velocity = 2.0;
  app.add_option("--skin", skin, "neighbour skin (the default configuration's: 0.3)");
  app.add_option("--velocity", velocity, "intruder velocity, sqrt(d g) (the reference: 2)");
  int tiles = 1;
  app.add_option("--tiles", tiles, "side-by-side copies of the bed, each with its intruder (scene/tile.hpp)")
      ->check(CLI::Range(1, 1000));
  CLI11_PARSE(app, argc, argv);

  config::Config c;
  c.run.name = "bench";
  c.material.contact.mu = 0.1;
  c.bed.width = width;
  c.bed.grains = grains;
  c.bed.cache = cache;
  c.intruder.shape = "S3";
  c.intruder.depth = depth;
  c.intruder.velocity = velocity;
  c.time.skin = skin;
  // As examples/quick.toml and paper.toml: at v = 20 genuine Hertz overlaps
  // reach about 0.11 r (docs/campaigns.md); the guard does not fire at v = 2.
  c.time.max_overlap = 0.25;
  std::string origin;
  auto bed = run::obtain_bed(c, {}, false, origin);
  if (tiles > 1) {
    // Kept beside the bed, so compare-lammps can export the same tiled bed.
    const std::string stem = std::filesystem::path(origin.substr(0, origin.find(' '))).stem().string();
    const auto path = std::filesystem::path(cache) / fmt::format("{}-x{}.ckpt", stem, tiles);
    bed = scene::tile_x(bed, tiles);
    io::write_checkpoint(path, bed);
    origin = fmt::format("{} ({} copies of the reference bed)", path.string(), tiles);
  }
  const auto ts = config::choose_time_step(c, c.intruder.velocity + c.time.impact_margin);
  const std::size_t n_grains = bed.particles.count(Role::Grain);
  fmt::print("reference system: {} grains + {} wall + {} intruder disks, box {} d, S3 at h = {:.1f}, mu = 0.1, v = {:g}, "
             "dt = {:.4g}; bed {}\n",
             n_grains, bed.particles.count(Role::Wall), bed.particles.count(Role::Intruder), bed.box_width,
             bed.meta.value("depth", 0.0), velocity, ts.dt, origin);
  fmt::print("{:>7} {:>10} {:>12} {:>9} {:>9} {:>9} {:>9} {:>7}\n", "threads", "steps", "ns/grain-step", "pair%",
             "gather%", "neigh%", "integr%", "builds");
  for (int t : threads) {
    omp_set_num_threads(t);
    auto ep = run::engine_params(c, ts.dt, bed.box_width);
    ep.y_ceiling = 1e4;
    auto e = run::engine_from(bed, ep);
    e->set_intruder_velocity(c.intruder.velocity, 0.0);
    for (int k = 0; k < warmup; ++k) e->step();
    const auto p0 = e->profile();
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < steps; ++k) e->step();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto& p = e->profile();
    const double tot = p.total() - p0.total();
    auto pct = [&](double a, double b) { return 100 * (a - b) / tot; };
    fmt::print("{:>7} {:>10} {:>12.1f} {:>9.1f} {:>9.1f} {:>9.1f} {:>9.1f} {:>7}\n", t, steps,
               wall * 1e9 / (double(steps) * double(n_grains)), pct(p.pair, p0.pair), pct(p.gather, p0.gather),
               pct(p.neighbor, p0.neighbor), pct(p.integrate, p0.integrate), p.builds - p0.builds);
    if (t == threads.front())
      fmt::print("        list: {:.2f} entries and {:.2f} touching contacts per particle\n",
                 double(e->list().entries()) / double(e->particles().size()),
                 double(e->list().touching()) / double(e->particles().size()));
  }
  return 0;
}

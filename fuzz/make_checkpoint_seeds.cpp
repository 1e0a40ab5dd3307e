// Writes the seed corpus of fuzz_checkpoint: a few small, valid checkpoints
// (no particles; one grain; grains, a wall disk and an intruder disk with
// contact histories), so that the fuzzer starts from well-formed payloads.
// Usage: make_checkpoint_seeds DIR   (the committed seeds are in corpus/checkpoint/)
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/checkpoint.hpp"

using dragdem::ParticleInit;
using dragdem::Role;
using dragdem::io::Checkpoint;

namespace {

void save(const std::filesystem::path& dir, const std::string& name, const Checkpoint& c) {
  std::ofstream out(dir / name, std::ios::binary);
  const std::string bytes = dragdem::io::encode_checkpoint(c);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

void finish(Checkpoint& c) {
  c.x_build = c.particles.x;
  c.y_build = c.particles.y;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);

  Checkpoint empty;
  empty.meta = nlohmann::json::object();
  save(dir, "empty.ckpt", empty);

  Checkpoint one;
  one.meta = {{"kind", "bed"}, {"grains", 1}, {"seed", 1}, {"settled", true}};
  one.step = 17;
  one.dt = 1e-4;
  one.box_width = 4;
  one.particles.add(ParticleInit{.x = 1, .y = 0.5, .vx = 0.1, .vy = -0.2, .omega = 0.3, .radius = 0.5}, 1.0);
  finish(one);
  save(dir, "one_grain.ckpt", one);

  Checkpoint scene;
  scene.meta = {{"kind", "run"},
                {"bed_key", "0123456789abcdef"},
                {"grains", 2},
                {"mu", 0.1},
                {"intruder",
                 {{"centre", {2.0, 3.0}},
                  {"disk_ids", {3}},
                  {"offsets", {0.0, 0.0}},
                  {"shape", {{"id", "S3"}, {"kind", "disk"}, {"length_x", 1.0}, {"length_y", 1.0}}},
                  {"surface_diameter", 1.0}}}};
  scene.step = 1000;
  scene.dt = 2e-4;
  scene.box_width = 6;
  scene.particles.add(ParticleInit{.x = 1, .y = 0.5, .radius = 0.5}, 1.0);
  scene.particles.add(ParticleInit{.x = 1.9, .y = 0.6, .vx = 1, .radius = 0.45}, 1.0);
  scene.particles.add(ParticleInit{.x = 0.5, .y = 0, .radius = 0.5, .role = Role::Wall}, 1.0);
  scene.particles.add(ParticleInit{.x = 2, .y = 3, .vx = 2, .radius = 0.5, .role = Role::Intruder}, 1.0);
  scene.particles.image[3] = 1;
  finish(scene);
  scene.motion = {2.0, 0.0, 500};
  scene.contacts = {{dragdem::neighbor::HistoryCarry::key(0, 1), {1e-3, -2e-4}},
                    {dragdem::neighbor::HistoryCarry::key(0, 2), {0.0, 5e-5}}};
  save(dir, "scene.ckpt", scene);
  return 0;
}

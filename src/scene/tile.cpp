#include "scene/tile.hpp"

#include <cmath>

#include "core/error.hpp"
#include "fmt/format.h"

namespace dragdem::scene {
namespace {

template <class T>
void repeat(std::vector<T>& v, int copies, auto&& shifted) {
  const std::size_t n = v.size();
  v.resize(n * static_cast<std::size_t>(copies));
  for (int c = 1; c < copies; ++c)
    for (std::size_t i = 0; i < n; ++i) v[static_cast<std::size_t>(c) * n + i] = shifted(v[i], c);
}

// The copy holding the partner of a disk of copy c: the one whose image of
// the partner is nearest, as the original box's periodic stencil chose it.
int partner_copy(double x_self, double x_partner, double W, int c, int copies) {
  const double dx = x_self - x_partner;
  const int step = dx > 0.5 * W ? 1 : dx < -0.5 * W ? -1 : 0;
  return ((c + step) % copies + copies) % copies;
}

}  // namespace

io::Checkpoint tile_x(const io::Checkpoint& bed, int copies) {
  if (copies < 1) throw Error(fmt::format("tiles = {}: expected at least 1 copy of the bed", copies));
  if (bed.motion.vx != 0 || bed.motion.vy != 0)
    throw Error("tile_x: the checkpoint is in the middle of a drag; tile a bed before the intruder moves");
  if (bed.x_build.size() != bed.particles.size() || bed.y_build.size() != bed.particles.size())
    throw Error("tile_x: the checkpoint has no neighbour-build positions");
  io::Checkpoint out = bed;
  if (copies == 1) return out;
  const double W = bed.box_width;
  const auto n = static_cast<std::uint32_t>(bed.particles.size());
  auto same = [](auto v, int) { return v; };
  auto shift_x = [W](double x, int c) { return x + c * W; };
  Particles& p = out.particles;
  repeat(p.x, copies, shift_x);
  repeat(p.ref_x, copies, shift_x);
  for (auto* v : {&p.y, &p.vx, &p.vy, &p.omega, &p.fx, &p.fy, &p.torque, &p.radius, &p.mass, &p.ref_y})
    repeat(*v, copies, same);
  repeat(p.role, copies, same);
  repeat(p.image, copies, same);
  repeat(p.id, copies, [n](std::uint32_t id, int c) { return static_cast<std::uint32_t>(c) * n + id; });
  repeat(out.x_build, copies, shift_x);
  repeat(out.y_build, copies, same);
  p.reindex();
  out.box_width = W * copies;

  // Saved contacts are (lo id, hi id, shear of lo relative to hi).
  std::vector<double> x_of_id(n);
  for (std::size_t s = 0; s < n; ++s) x_of_id[bed.particles.id[s]] = bed.x_build[s];
  out.contacts.clear();
  for (const auto& k : bed.contacts) {
    const auto lo = static_cast<std::uint32_t>(k.key >> 32), hi = static_cast<std::uint32_t>(k.key & 0xffffffffu);
    for (int c = 0; c < copies; ++c) {
      const std::uint32_t a = static_cast<std::uint32_t>(c) * n + lo;
      const auto b = static_cast<std::uint32_t>(partner_copy(x_of_id[lo], x_of_id[hi], W, c, copies)) * n + hi;
      const contact::Shear s = a < b ? k.s : contact::Shear{-k.s.x, -k.s.y};
      out.contacts.push_back({neighbor::HistoryCarry::key(a, b), s});
    }
  }
  out.meta["tiles"] = copies;
  out.meta["tile_width"] = W;
  return out;
}

}  // namespace dragdem::scene

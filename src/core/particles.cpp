#include "core/particles.hpp"

#include <algorithm>
#include <limits>
#include <numbers>

#include "core/error.hpp"
#include "fmt/format.h"

namespace dragdem {

double disc_mass(double radius, double density) {
  return std::numbers::pi * radius * radius * density;
}

std::uint32_t Particles::add(const ParticleInit& p, double density) {
  const auto pid = static_cast<std::uint32_t>(size());
  x.push_back(p.x);
  y.push_back(p.y);
  vx.push_back(p.vx);
  vy.push_back(p.vy);
  omega.push_back(p.omega);
  fx.push_back(0.0);
  fy.push_back(0.0);
  torque.push_back(0.0);
  radius.push_back(p.radius);
  mass.push_back(p.mass > 0 ? p.mass : disc_mass(p.radius, density));
  role.push_back(p.role);
  id.push_back(pid);
  ref_x.push_back(p.x);
  ref_y.push_back(p.y);
  image.push_back(0);
  slot_of_id_.push_back(pid);
  return pid;
}

namespace {
template <class T, class S>
void apply_order(std::vector<T>& v, std::span<const std::uint32_t> order, std::vector<S>& scratch) {
  scratch.resize(v.size());
  for (std::size_t k = 0; k < order.size(); ++k) scratch[k] = static_cast<S>(v[order[k]]);
  for (std::size_t k = 0; k < order.size(); ++k) v[k] = static_cast<T>(scratch[k]);
}
}  // namespace

void Particles::permute(std::span<const std::uint32_t> order) {
  for (auto* v : {&x, &y, &vx, &vy, &omega, &fx, &fy, &torque, &radius, &mass, &ref_x, &ref_y})
    apply_order(*v, order, scratch_d_);
  apply_order(id, order, scratch_u_);
  apply_order(image, order, scratch_i_);
  apply_order(role, order, scratch_r_);
  for (std::size_t k = 0; k < size(); ++k) slot_of_id_[id[k]] = static_cast<std::uint32_t>(k);
}

void Particles::reindex() {
  const std::size_t n = size();
  for (auto* v : {&y, &vx, &vy, &omega, &fx, &fy, &torque, &radius, &mass, &ref_x, &ref_y})
    if (v->size() != n) throw Error("particle arrays of different lengths");
  if (id.size() != n || role.size() != n || image.size() != n) throw Error("particle arrays of different lengths");
  slot_of_id_.assign(n, std::numeric_limits<std::uint32_t>::max());
  for (std::size_t k = 0; k < n; ++k) {
    if (id[k] >= n || slot_of_id_[id[k]] != std::numeric_limits<std::uint32_t>::max())
      throw Error(fmt::format("particle ids are not a permutation of 0..{}: id {} at slot {}", n - 1, id[k], k));
    slot_of_id_[id[k]] = static_cast<std::uint32_t>(k);
  }
}

std::size_t Particles::count(Role r) const {
  return static_cast<std::size_t>(std::count(role.begin(), role.end(), r));
}

void Particles::clear_forces() {
  std::fill(fx.begin(), fx.end(), 0.0);
  std::fill(fy.begin(), fy.end(), 0.0);
  std::fill(torque.begin(), torque.end(), 0.0);
}

}  // namespace dragdem

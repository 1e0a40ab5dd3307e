#pragma once
// Every disk of a scene in one structure-of-arrays store: mobile grains, the
// immobile wall disks and the kinematic intruder's surface disks. One store
// keeps the contact loop uniform (every contact is a disk-disk contact, as in
// LAMMPS). Storage is re-sorted in cell order for locality; `id` is the stable
// identity that survives re-sorting, and index_of_id() maps it back.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace dragdem {

// What moves a disk. Wall disks never move; intruder disks follow the
// intruder's prescribed trajectory and, like LAMMPS frozen atoms, act as
// infinitely massive in contacts.
enum class Role : std::uint8_t { Grain = 0, Wall = 1, Intruder = 2 };

inline bool is_mobile(Role r) { return r == Role::Grain; }

struct ParticleInit {
  double x = 0, y = 0, vx = 0, vy = 0, omega = 0;
  double radius = 0.5;
  double mass = 0;  // 0: computed from the areal density
  Role role = Role::Grain;
};

class Particles {
 public:
  // Hot arrays, indexed by storage slot.
  std::vector<double> x, y, vx, vy, omega;
  std::vector<double> fx, fy, torque;
  std::vector<double> radius, mass;
  std::vector<Role> role;
  // Cold arrays.
  std::vector<std::uint32_t> id;  // stable identity, dense 0..size-1
  // Position of a kinematic disk when its current motion started, so that
  // x = ref + V (t - t0) exactly as LAMMPS `fix move linear` computes it.
  std::vector<double> ref_x, ref_y;
  // Periodic image count of kinematic disks: subtracted at neighbour builds.
  std::vector<std::int32_t> image;

  std::size_t size() const { return x.size(); }
  // Adds a disk and returns its id. mass = 0 means pi r^2 rho.
  std::uint32_t add(const ParticleInit& p, double density);
  // Reorders every per-particle array: slot k receives old slot order[k].
  void permute(std::span<const std::uint32_t> order);
  std::uint32_t index_of_id(std::uint32_t pid) const { return slot_of_id_[pid]; }
  // Rebuilds the id -> slot map after the arrays were filled directly (from
  // a checkpoint); throws Error unless the ids are a permutation of 0..n-1.
  void reindex();
  std::size_t count(Role r) const;
  void clear_forces();

 private:
  std::vector<std::uint32_t> slot_of_id_;
  std::vector<double> scratch_d_;
  std::vector<std::uint32_t> scratch_u_;
  std::vector<std::int32_t> scratch_i_;
  std::vector<Role> scratch_r_;
};

// LAMMPS's `set density/disc`: m = pi r^2 rho, evaluated in LAMMPS's order so
// masses agree bit for bit.
double disc_mass(double radius, double density);

}  // namespace dragdem

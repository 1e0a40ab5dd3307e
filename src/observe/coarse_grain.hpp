#pragma once
// Continuum fields around the intruder by coarse-graining (issue 35;
// Goldhirsch 2010, Weinhart, Thornton, Luding & Bokhove 2012, the method of
// MercuryDPM's MercuryCG): on a regular grid in the body's frame, every
// grain spreads its area, mass and momentum with a kernel of width w, and
// every contact its force along its branch vector, so that the packing
// fraction, the velocity, the kinetic and contact stress and the body's
// traction are fields whose integrals are the particles' totals.
//
// Sign convention: stresses are compressive positive (a bed at rest under
// gravity has sigma_yy > 0 growing with depth, d sigma_yy / dy = -rho g).
// A contact between two grains spreads f_i (x) (r_i - r_j) along the segment
// between their centres; a contact with a wall disk or the intruder spreads
// f_i (x) (r_i - c) from the contact point c to the grain only, the rest of
// the branch lying in the boundary (Weinhart et al. 2012), and the force on
// the intruder is its traction at c.
#include <cstdint>
#include <string>
#include <vector>

#include "core/particles.hpp"
#include "core/vec2.hpp"
#include "observe/contact_forces.hpp"

namespace dragdem::observe {

enum class CgKernel { Gaussian, Lucy };

// The grid, relative to the body's centre, and the kernel.
struct CgGrid {
  double x_min = -20, x_max = 20, y_min = -15, y_max = 15;  // d
  double spacing = 0.5;
  CgKernel kernel = CgKernel::Gaussian;
  // Gaussian: its standard deviation, cut at 3 width; Lucy: its support radius.
  double width = 1.0;

  int nx() const;
  int ny() const;
  std::size_t points() const { return static_cast<std::size_t>(nx()) * static_cast<std::size_t>(ny()); }
  Vec2 point(std::size_t k) const;  // grid point k = j * nx + i, relative to the centre
  double cutoff() const;            // where the kernel ends
};
// Throws Error naming `where` (a configuration key prefix) unless the grid is usable.
void validate(const CgGrid& g, const std::string& where);

// The kernel at squared distance r2, normalised so that its integral over the plane is 1.
double cg_kernel(const CgGrid& g, double r2);

// The sums one sample adds at each grid point, channel after channel.
enum CgChannel : int {
  kCgArea, kCgMass, kCgMomX, kCgMomY, kCgKinXX, kCgKinXY, kCgKinYY,  // sum m v v phi (lab frame)
  kCgConXX, kCgConXY, kCgConYX, kCgConYY,                            // sum f (x) b, spread along b
  kCgTracX, kCgTracY,                                                // force on the intruder per area
  kCgChannels
};

struct CgSums {
  std::vector<double> values;  // kCgChannels * points, channel-major
  std::int64_t samples = 0;
  explicit CgSums(std::size_t points = 0) : values(static_cast<std::size_t>(kCgChannels) * points, 0.0) {}
  double at(int channel, std::size_t point, std::size_t points) const {
    return values[static_cast<std::size_t>(channel) * points + point];
  }
};

// Adds one sample: the grains of `ps` (wall and intruder disks carry no
// mass here) and the contacts of the same step, relative to the body's
// centre `centre` in a box periodic in x of width `box_width`. Serial, in
// storage order: the same state gives the same bits on any thread count.
// The contacts a sample needs (contact_forces' `near`): those whose grain
// lies within the kernel's cutoff and a contact's longest branch (a grain's
// diameter, the largest of `ps`) of the grid; the others add nothing.
ContactWindow cg_window(const CgGrid& g, const Particles& ps, Vec2 centre, double box_width);

void cg_accumulate(const CgGrid& g, const Particles& ps, const std::vector<ContactForce>& contacts, Vec2 centre,
                   double box_width, CgSums& sums);

// The fields of the mean of some samples: per grid point.
struct CgFields {
  std::vector<double> packing, density;
  std::vector<double> vx, vy;          // mean velocity, lab frame (NaN where no mass)
  std::vector<double> vx_rel, vy_rel;  // relative to the body moving at (body_vx, 0)
  std::vector<double> temperature;     // (K_xx + K_yy) / (2 density): velocity variance per component
  std::vector<double> sxx, sxy, syx, syy;  // total stress: contact + kinetic, compressive positive
  std::vector<double> pressure, shear;     // (sxx + syy) / 2; sqrt(((sxx - syy) / 2)^2 + ((sxy + syx) / 2)^2)
  std::vector<double> tx, ty;              // the body's traction (force per area on it)
};
CgFields cg_fields(const CgSums& sums, std::size_t points, double body_vx);

// The names of CgFields' members, in the order field_values() returns them.
const std::vector<std::string>& cg_field_names();
std::vector<const std::vector<double>*> field_values(const CgFields& f);

}  // namespace dragdem::observe

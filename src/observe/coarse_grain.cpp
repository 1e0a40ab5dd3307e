#include "observe/coarse_grain.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.hpp"
#include "fmt/format.h"

namespace dragdem::observe {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A Gaussian cut at 3 sigma keeps 1 - exp(-4.5) of its mass: divided out, so it integrates to 1.
const double kGaussNorm = 1.0 / (2 * std::numbers::pi * (1 - std::exp(-4.5)));
// Gauss-Legendre on [0, 1], 4 points: a contact's branch is at most about a
// diameter against a kernel about a diameter wide.
constexpr double kNodes[4] = {0.5 - 0.5 * 0.8611363115940526, 0.5 - 0.5 * 0.3399810435848563,
                              0.5 + 0.5 * 0.3399810435848563, 0.5 + 0.5 * 0.8611363115940526};
constexpr double kWeights[4] = {0.5 * 0.3478548451374538, 0.5 * 0.6521451548625461, 0.5 * 0.6521451548625461,
                                0.5 * 0.3478548451374538};

int count(double lo, double hi, double h) { return static_cast<int>(std::floor((hi - lo) / h + 1e-9)) + 1; }

// Grid points a separable Gaussian's factors are kept for on the stack; a
// finer grid (more than this many points across 6 widths) takes the direct path.
constexpr int kMaxReach = 128;

// The grid points within the kernel's reach of p: [i0, i1] x [j0, j1].
struct Reach {
  int i0, i1, j0, j1;
};
Reach reach_of(const CgGrid& g, Vec2 p) {
  const double R = g.cutoff(), h = g.spacing;
  return {std::max(0, static_cast<int>(std::ceil((p.x - R - g.x_min) / h))),
          std::min(g.nx() - 1, static_cast<int>(std::floor((p.x + R - g.x_min) / h))),
          std::max(0, static_cast<int>(std::ceil((p.y - R - g.y_min) / h))),
          std::min(g.ny() - 1, static_cast<int>(std::floor((p.y + R - g.y_min) / h)))};
}

// Calls add(k, phi) for every grid point k within the kernel's reach of p.
// The Gaussian is a product of its x and y factors, so a point's weight
// costs a multiplication instead of an exponential: 2 x 13 of them per
// spread instead of 169 at the default grid (w = 1, spacing 0.5).
template <class Add>
void spread(const CgGrid& g, Vec2 p, double weight, Add&& add) {
  const Reach r = reach_of(g, p);
  if (r.i1 < r.i0 || r.j1 < r.j0) return;
  const double h = g.spacing, w2 = g.width * g.width, cut2 = 9 * w2;
  const auto nx = static_cast<std::size_t>(g.nx());
  const int ni = r.i1 - r.i0 + 1, nj = r.j1 - r.j0 + 1;
  const bool separable = g.kernel == CgKernel::Gaussian && ni <= kMaxReach && nj <= kMaxReach;
  std::array<double, kMaxReach> fx{}, fy{};
  if (separable) {
    const double a = weight * kGaussNorm / w2;
    for (int i = 0; i < ni; ++i) {
      const double dx = g.x_min + (r.i0 + i) * h - p.x;
      fx[static_cast<std::size_t>(i)] = std::exp(-0.5 * dx * dx / w2);
    }
    for (int j = 0; j < nj; ++j) {
      const double dy = g.y_min + (r.j0 + j) * h - p.y;
      fy[static_cast<std::size_t>(j)] = a * std::exp(-0.5 * dy * dy / w2);
    }
  }
  for (int j = r.j0; j <= r.j1; ++j) {
    const double dy = g.y_min + j * h - p.y;
    const std::size_t row = static_cast<std::size_t>(j) * nx;
    for (int i = r.i0; i <= r.i1; ++i) {
      const double dx = g.x_min + i * h - p.x, r2 = dx * dx + dy * dy;
      if (separable) {
        if (r2 < cut2) add(row + static_cast<std::size_t>(i),
                           fy[static_cast<std::size_t>(j - r.j0)] * fx[static_cast<std::size_t>(i - r.i0)]);
        continue;
      }
      const double phi = cg_kernel(g, r2);
      if (phi > 0) add(row + static_cast<std::size_t>(i), weight * phi);
    }
  }
}

struct Adder {
  CgSums& s;
  std::size_t n;
  void operator()(int channel, std::size_t k, double v) const { s.values[static_cast<std::size_t>(channel) * n + k] += v; }
};

void add_grain(const CgGrid& g, const Particles& ps, std::size_t k, Vec2 rel, const Adder& to) {
  const double m = ps.mass[k], vx = ps.vx[k], vy = ps.vy[k];
  const double area = std::numbers::pi * ps.radius[k] * ps.radius[k];
  spread(g, rel, 1.0, [&](std::size_t p, double phi) {
    to(kCgArea, p, area * phi);
    to(kCgMass, p, m * phi);
    to(kCgMomX, p, m * vx * phi);
    to(kCgMomY, p, m * vy * phi);
    to(kCgKinXX, p, m * vx * vx * phi);
    to(kCgKinXY, p, m * vx * vy * phi);
    to(kCgKinYY, p, m * vy * vy * phi);
  });
}

// f (x) (b - a), spread along the segment from a to b.
void add_branch(const CgGrid& g, Vec2 a, Vec2 b, double fx, double fy, const Adder& to) {
  const Vec2 d = b - a;
  for (int q = 0; q < 4; ++q)
    spread(g, a + kNodes[q] * d, kWeights[q], [&](std::size_t p, double phi) {
      to(kCgConXX, p, fx * d.x * phi);
      to(kCgConXY, p, fx * d.y * phi);
      to(kCgConYX, p, fy * d.x * phi);
      to(kCgConYY, p, fy * d.y * phi);
    });
}

Vec2 relative(Vec2 r, Vec2 centre, double W) {
  double dx = r.x - centre.x;
  if (W > 0) dx -= W * std::round(dx / W);
  return {dx, r.y - centre.y};
}

void add_contact(const CgGrid& g, const Particles& ps, const ContactForce& c, Vec2 centre, double W, const Adder& to) {
  const Role ri = ps.role[ps.index_of_id(c.id_i)], rj = ps.role[ps.index_of_id(c.id_j)];
  if (ri != Role::Grain && rj != Role::Grain) return;
  // Oriented so that i is a grain: the force on i, and j the grain or the boundary it touches.
  const bool flip = ri != Role::Grain;
  const Vec2 pi = flip ? Vec2{c.xj, c.yj} : Vec2{c.xi, c.yi}, pj = flip ? Vec2{c.xi, c.yi} : Vec2{c.xj, c.yj};
  const double fx = flip ? -c.fx : c.fx, fy = flip ? -c.fy : c.fy;
  const Vec2 rel_i = relative(pi, centre, W);
  const Role other = flip ? ri : rj;
  if (other == Role::Grain) {
    add_branch(g, rel_i + (pj - pi), rel_i, fx, fy, to);
    return;
  }
  const Vec2 rel_c = rel_i + (Vec2{c.px, c.py} - pi);
  add_branch(g, rel_c, rel_i, fx, fy, to);
  if (other == Role::Intruder)
    spread(g, rel_c, 1.0, [&](std::size_t p, double phi) {
      to(kCgTracX, p, -fx * phi);
      to(kCgTracY, p, -fy * phi);
    });
}

}  // namespace

int CgGrid::nx() const { return count(x_min, x_max, spacing); }
int CgGrid::ny() const { return count(y_min, y_max, spacing); }
Vec2 CgGrid::point(std::size_t k) const {
  const auto n = static_cast<std::size_t>(nx());
  return {x_min + static_cast<double>(k % n) * spacing, y_min + static_cast<double>(k / n) * spacing};
}
double CgGrid::cutoff() const { return kernel == CgKernel::Gaussian ? 3 * width : width; }

void validate(const CgGrid& g, const std::string& where) {
  const bool finite = std::isfinite(g.x_min) && std::isfinite(g.x_max) && std::isfinite(g.y_min) &&
                      std::isfinite(g.y_max) && std::isfinite(g.spacing) && std::isfinite(g.width);
  if (!finite || !(g.x_max > g.x_min) || !(g.y_max > g.y_min))
    throw Error(fmt::format("{}: the grid [{}, {}] x [{}, {}]: expected x_min < x_max and y_min < y_max, finite", where,
                            g.x_min, g.x_max, g.y_min, g.y_max));
  if (!(g.spacing > 0) || !(g.width > 0))
    throw Error(fmt::format("{}: spacing = {} and width = {}: expected positive numbers", where, g.spacing, g.width));
  const double points = ((g.x_max - g.x_min) / g.spacing + 1) * ((g.y_max - g.y_min) / g.spacing + 1);
  if (points > 4e6)
    throw Error(fmt::format("{}: {:.3g} grid points: more than 4e6; use a larger spacing or a smaller extent", where,
                            points));
}

double cg_kernel(const CgGrid& g, double r2) {
  const double w = g.width;
  if (g.kernel == CgKernel::Gaussian) {
    if (r2 >= 9 * w * w) return 0;
    return kGaussNorm / (w * w) * std::exp(-0.5 * r2 / (w * w));
  }
  const double q = std::sqrt(r2) / w;
  if (q >= 1) return 0;
  const double t = 1 - q;
  return 5 / (std::numbers::pi * w * w) * (1 + 3 * q) * t * t * t;
}

ContactWindow cg_window(const CgGrid& g, const Particles& ps, Vec2 centre, double box_width) {
  double r_max = 0;
  for (double r : ps.radius) r_max = std::max(r_max, r);
  const double m = g.cutoff() + 2 * r_max;
  return {centre, box_width, g.x_min - m, g.x_max + m, g.y_min - m, g.y_max + m};
}

void cg_accumulate(const CgGrid& g, const Particles& ps, const std::vector<ContactForce>& contacts, Vec2 centre,
                   double box_width, CgSums& sums) {
  const std::size_t n = g.points();
  if (sums.values.size() != static_cast<std::size_t>(kCgChannels) * n) sums = CgSums(n);
  const Adder to{sums, n};
  for (std::size_t k = 0; k < ps.size(); ++k)
    if (ps.role[k] == Role::Grain) add_grain(g, ps, k, relative({ps.x[k], ps.y[k]}, centre, box_width), to);
  for (const auto& c : contacts) add_contact(g, ps, c, centre, box_width, to);
  ++sums.samples;
}

CgFields cg_fields(const CgSums& sums, std::size_t n, double body_vx) {
  CgFields f;
  for (const auto* v : field_values(f)) const_cast<std::vector<double>*>(v)->assign(n, kNaN);
  if (sums.samples <= 0) return f;
  const double per = 1.0 / static_cast<double>(sums.samples);
  for (std::size_t k = 0; k < n; ++k) {
    auto mean = [&](int ch) { return sums.at(ch, k, n) * per; };
    const double rho = mean(kCgMass);
    f.packing[k] = mean(kCgArea);
    f.density[k] = rho;
    f.tx[k] = mean(kCgTracX);
    f.ty[k] = mean(kCgTracY);
    // Where no grain reaches (inside the body) velocity and temperature are undefined.
    const bool massive = rho > 1e-12;
    const double vx = massive ? mean(kCgMomX) / rho : 0, vy = massive ? mean(kCgMomY) / rho : 0;
    const double kxx = mean(kCgKinXX) - rho * vx * vx, kxy = mean(kCgKinXY) - rho * vx * vy,
                 kyy = mean(kCgKinYY) - rho * vy * vy;
    if (massive) {
      f.vx[k] = vx;
      f.vy[k] = vy;
      f.vx_rel[k] = vx - body_vx;
      f.vy_rel[k] = vy;
      f.temperature[k] = (kxx + kyy) / (2 * rho);
    }
    f.sxx[k] = mean(kCgConXX) + kxx;
    f.sxy[k] = mean(kCgConXY) + kxy;
    f.syx[k] = mean(kCgConYX) + kxy;
    f.syy[k] = mean(kCgConYY) + kyy;
    f.pressure[k] = 0.5 * (f.sxx[k] + f.syy[k]);
    f.shear[k] = std::hypot(0.5 * (f.sxx[k] - f.syy[k]), 0.5 * (f.sxy[k] + f.syx[k]));
  }
  return f;
}

const std::vector<std::string>& cg_field_names() {
  static const std::vector<std::string> names = {"packing", "density", "vx", "vy", "vx_rel", "vy_rel", "temperature",
                                                 "sxx", "sxy", "syx", "syy", "pressure", "shear", "tx", "ty"};
  return names;
}

std::vector<const std::vector<double>*> field_values(const CgFields& f) {
  return {&f.packing, &f.density, &f.vx, &f.vy, &f.vx_rel, &f.vy_rel, &f.temperature, &f.sxx, &f.sxy, &f.syx,
          &f.syy, &f.pressure, &f.shear, &f.tx, &f.ty};
}

}  // namespace dragdem::observe

#include "observe/contact_forces.hpp"

#include <cmath>

namespace dragdem::observe {

std::vector<ContactForce> contact_forces(const engine::Engine& e) {
  const Particles& ps = e.particles();
  const auto& L = e.list();
  std::vector<ContactForce> out;
  for (std::size_t k = 0; k < L.entries(); ++k) {
    if (!L.touch[k]) continue;
    const std::uint32_t i = L.owner[k], j = L.partner[k];
    ContactForce c;
    c.id_i = ps.id[i];
    c.id_j = ps.id[j];
    c.xi = ps.x[i];
    c.yi = ps.y[i];
    c.xj = ps.x[j] + L.shift[k];
    c.yj = ps.y[j];
    const double dx = c.xj - c.xi, dy = c.yj - c.yi, r = std::sqrt(dx * dx + dy * dy);
    c.nx = dx / r;
    c.ny = dy / r;
    c.overlap = ps.radius[i] + ps.radius[j] - r;
    const double reach = ps.radius[i] - 0.5 * c.overlap;
    c.px = c.xi + reach * c.nx;
    c.py = c.yi + reach * c.ny;
    c.fx = L.force[k].fx;
    c.fy = L.force[k].fy;
    c.fn = -(c.fx * c.nx + c.fy * c.ny);
    c.ft = -c.fx * c.ny + c.fy * c.nx;
    out.push_back(c);
  }
  return out;
}

}  // namespace dragdem::observe

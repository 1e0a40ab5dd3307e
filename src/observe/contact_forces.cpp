#include "observe/contact_forces.hpp"

#include <cmath>

namespace dragdem::observe {

namespace {

// An exact body's contacts: j is the body (its anchor's id and centre, the image nearest the
// grain), the contact point is on the outline and the normal from the grain into the body.
void append_exact(const engine::ExactBody& body, const Particles& ps, double W, const ContactWindow* near,
                  std::vector<ContactForce>& out) {
  const std::uint32_t a = ps.index_of_id(body.anchor_id());
  for (const auto& b : body.contacts()) {
    if (near && !near->contains(ps.x[b.slot], ps.y[b.slot])) continue;
    ContactForce c;
    c.id_i = ps.id[b.slot];
    c.id_j = body.anchor_id();
    c.xi = ps.x[b.slot];
    c.yi = ps.y[b.slot];
    double dx = ps.x[a] - c.xi;
    dx -= W * std::round(dx / W);
    c.xj = c.xi + dx;
    c.yj = ps.y[a];
    c.px = c.xj + b.point.x;
    c.py = c.yj + b.point.y;
    c.nx = -b.normal.x;
    c.ny = -b.normal.y;
    c.overlap = b.overlap;
    c.fx = b.force.fx;
    c.fy = b.force.fy;
    c.fn = -(c.fx * c.nx + c.fy * c.ny);
    c.ft = -c.fx * c.ny + c.fy * c.nx;
    out.push_back(c);
  }
}

}  // namespace

bool ContactWindow::contains(double x, double y) const {
  double dx = x - centre.x;
  if (box_width > 0) dx -= box_width * std::round(dx / box_width);
  const double dy = y - centre.y;
  return dx >= x_lo && dx <= x_hi && dy >= y_lo && dy <= y_hi;
}

std::vector<ContactForce> contact_forces(const engine::Engine& e, const ContactWindow* near) {
  const Particles& ps = e.particles();
  const auto& L = e.list();
  std::vector<ContactForce> out;
  for (std::size_t k = 0; k < L.entries(); ++k) {
    if (!L.touch[k]) continue;
    const std::uint32_t i = L.owner[k], j = L.partner[k];
    if (near && !near->contains(ps.x[i], ps.y[i])) continue;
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
  if (const auto* body = e.exact_body()) append_exact(*body, ps, e.params().box_width, near, out);
  return out;
}

}  // namespace dragdem::observe

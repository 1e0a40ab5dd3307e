// The exact outline of the `exact` surface mode: rounded convex polygons and ellipses.
#include "body/exact_outline.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "body/geometry.hpp"
#include "core/error.hpp"

namespace dragdem::body {
namespace {

constexpr double kPi = std::numbers::pi;

Vec2 unit(Vec2 v) { return (1.0 / norm(v)) * v; }
Vec2 right_normal(Vec2 v) { return {v.y, -v.x}; }  // outward for a counter-clockwise edge
double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }

// The turning angle from unit vector u to unit vector v, in (-pi, pi].
double turn(Vec2 u, Vec2 v) { return std::atan2(cross(u, v), dot(u, v)); }

void check_vertices(const std::vector<Vec2>& ccw, const std::string& key) {
  if (ccw.size() < 3)
    throw Error(fmt::format("{}: an exact polygon needs at least 3 vertices, got {}", key, ccw.size()));
  const std::size_t n = ccw.size();
  double turning = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = ccw[i], b = ccw[(i + 1) % n], c = ccw[(i + 2) % n];
    if (!std::isfinite(a.x) || !std::isfinite(a.y))
      throw Error(fmt::format("{}: polygon vertex {} = ({}, {}) is not finite", key, i, a.x, a.y));
    if (norm(b - a) <= 0.0) throw Error(fmt::format("{}: polygon vertices {} and {} coincide", key, i, (i + 1) % n));
    // Strictly convex and counter-clockwise: every corner turns left.
    if (!(cross(b - a, c - b) > 0.0))
      throw Error(fmt::format("{}: the polygon is not convex and counter-clockwise at vertex {} = ({}, {}); "
                              "an exact body must be a convex outline so that a grain touches it at most once",
                              key, (i + 1) % n, b.x, b.y));
    turning += turn(unit(b - a), unit(c - b));
  }
  // All left turns but winding twice (a pentagram) is not a simple polygon.
  if (std::abs(turning - 2.0 * kPi) > 1e-6)
    throw Error(fmt::format("{}: the polygon winds {:.3g} times around its inside; an exact body must be a "
                            "simple convex outline", key, turning / (2.0 * kPi)));
}

// Eberly's closest point on the ellipse x^2/e0^2 + y^2/e1^2 = 1 (e0 >= e1 > 0) to (y0, y1) in
// the closed first quadrant: x_i = e_i^2 y_i / (t + e_i^2) for the root t of
// sum (e_i y_i / (t + e_i^2))^2 = 1, found by bisection, which converges for every point (Newton
// can diverge near the evolute). Returns the closest point, also in the first quadrant.
Vec2 first_quadrant_closest(double e0, double e1, double y0, double y1) {
  if (y1 > 0.0) {
    if (y0 > 0.0) {
      const double z0 = y0 / e0, z1 = y1 / e1;
      const double g = z0 * z0 + z1 * z1 - 1.0;
      if (g == 0.0) return {y0, y1};
      const double r0 = (e0 / e1) * (e0 / e1);
      const double s = geom::root_for_closest_point(r0, z0, z1, g);
      return {r0 * y0 / (s + r0), y1 / (s + 1.0)};
    }
    return {0.0, e1};  // on the short axis: the end of the short axis
  }
  // On the long axis: inside the evolute's cusp the closest point is off the axis.
  const double numer0 = e0 * y0, denom0 = e0 * e0 - e1 * e1;
  if (numer0 < denom0) {
    const double xde0 = numer0 / denom0;
    return {e0 * xde0, e1 * std::sqrt(std::max(0.0, 1.0 - xde0 * xde0))};
  }
  return {e0, 0.0};
}

}  // namespace

ExactOutline ExactOutline::of(const ShapeSpec& s, double corner_radius, const std::string& key) {
  validate(s);
  if (!geom::is_polygon(s.kind)) return ellipse(0.5 * s.length_x, 0.5 * s.length_y);
  const double limit = geom::inradius(s);
  if (std::isfinite(corner_radius) && corner_radius >= limit)
    throw Error(fmt::format("{} = {} is too large for {} ({} {} x {}): the rounded corners would swallow an "
                            "edge; use a value below the inradius {:.6g}",
                            key, corner_radius, s.id, kind_name(s.kind), s.length_x, s.length_y, limit));
  return polygon(geom::corners(s), corner_radius, key);
}

ExactOutline ExactOutline::polygon(const std::vector<Vec2>& ccw, double corner_radius, const std::string& key) {
  if (!std::isfinite(corner_radius) || corner_radius <= 0.0)
    throw Error(fmt::format("{} = {}: expected a positive finite corner radius; a sharp corner has no radius of "
                            "curvature, so a Hertz contact on it is not defined",
                            key, corner_radius));
  check_vertices(ccw, key);
  ExactOutline o;
  o.rc_ = corner_radius;
  o.inner_ = geom::offset_inward(ccw, corner_radius);
  const std::size_t n = ccw.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 nominal = ccw[(i + 1) % n] - ccw[i];
    const Vec2 moved = o.inner_[(i + 1) % n] - o.inner_[i];
    // The offset edge vanishes or flips once the radius reaches the polygon's inradius.
    if (!(dot(nominal, moved) > 0.0))
      throw Error(fmt::format("{} = {} is too large for this polygon: edge {} vanishes when the corners are "
                              "rounded; use a smaller corner radius",
                              key, corner_radius, i));
    o.edge_normal_.push_back(right_normal(unit(moved)));
    o.edge_length_.push_back(norm(moved));
  }
  double s = 0.0;
  o.bounds_ = {o.inner_[0].x, o.inner_[0].x, o.inner_[0].y, o.inner_[0].y};
  for (std::size_t i = 0; i < n; ++i) {
    o.corner_angle_.push_back(turn(o.edge_normal_[(i + n - 1) % n], o.edge_normal_[i]));
    s += corner_radius * o.corner_angle_[i];
    o.edge_start_.push_back(s);
    s += o.edge_length_[i];
    o.bounds_ = {std::min(o.bounds_.xmin, o.inner_[i].x), std::max(o.bounds_.xmax, o.inner_[i].x),
                 std::min(o.bounds_.ymin, o.inner_[i].y), std::max(o.bounds_.ymax, o.inner_[i].y)};
  }
  o.perimeter_ = s;
  o.bounds_ = {o.bounds_.xmin - corner_radius, o.bounds_.xmax + corner_radius, o.bounds_.ymin - corner_radius,
               o.bounds_.ymax + corner_radius};
  return o;
}

ExactOutline ExactOutline::ellipse(double a, double b, const std::string& key) {
  if (!std::isfinite(a) || !std::isfinite(b) || a <= 0.0 || b <= 0.0)
    throw Error(fmt::format("{}: an exact ellipse needs positive finite semi-axes, got {} and {}", key, a, b));
  ExactOutline o;
  o.a_ = a;
  o.b_ = b;
  o.perimeter_ = geom::ellipse_perimeter({a, b});
  o.bounds_ = {-a, a, -b, b};
  return o;
}

OutlinePoint ExactOutline::closest(Vec2 p) const {
  return is_polygon() ? closest_on_polygon(p) : closest_on_ellipse(p);
}

OutlinePoint ExactOutline::closest_on_polygon(Vec2 p) const {
  const std::size_t n = inner_.size();
  // The deepest edge line: inside the inner polygon the closest outline point is on it.
  std::size_t deepest = 0;
  double line = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const double d = dot(edge_normal_[i], p - inner_[i]);
    if (d > line) { line = d; deepest = i; }
  }
  // Outside the inner polygon: the nearest point q of its boundary, found over the edge segments.
  std::size_t best = 0;
  double best_u = 0.0, best_d2 = std::numeric_limits<double>::infinity();
  if (line > 0.0) {
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 a = inner_[i], ab = inner_[(i + 1) % n] - a;
      const double u = std::clamp(dot(p - a, ab) / dot(ab, ab), 0.0, 1.0);
      const Vec2 q = a + u * ab;
      const double d2 = dot(p - q, p - q);
      if (d2 < best_d2) { best_d2 = d2; best = i; best_u = u; }
    }
  }
  OutlinePoint out;
  // A point on (or within rounding of) the inner boundary has no direction to q: use the edge.
  if (line <= 0.0 || best_d2 <= 1e-28 * (1.0 + dot(p, p))) {
    const Vec2 nrm = edge_normal_[deepest];
    out.point = p + (rc_ - line) * nrm;
    out.normal = nrm;
    out.distance = line - rc_;
    out.feature = Feature::Edge;
    out.index = static_cast<int>(deepest);
    const double along = std::clamp(dot(p - inner_[deepest], unit(inner_[(deepest + 1) % n] - inner_[deepest])),
                                    0.0, edge_length_[deepest]);
    out.arc = edge_start_[deepest] + along;
    return out;
  }
  const Vec2 a = inner_[best], q = a + best_u * (inner_[(best + 1) % n] - a);
  const double dist = std::sqrt(best_d2);
  const Vec2 nrm = (1.0 / dist) * (p - q);
  out.point = q + rc_ * nrm;
  out.normal = nrm;
  out.distance = dist - rc_;
  if (best_u > 0.0 && best_u < 1.0) {
    out.feature = Feature::Edge;
    out.index = static_cast<int>(best);
    out.arc = edge_start_[best] + best_u * edge_length_[best];
    return out;
  }
  const std::size_t corner = best_u <= 0.0 ? best : (best + 1) % n;
  const double phi = std::clamp(turn(edge_normal_[(corner + n - 1) % n], nrm), 0.0, corner_angle_[corner]);
  out.feature = Feature::Corner;
  out.index = static_cast<int>(corner);
  out.curvature_radius = rc_;
  out.arc = edge_start_[corner] - rc_ * corner_angle_[corner] + rc_ * phi;
  return out;
}

OutlinePoint ExactOutline::closest_on_ellipse(Vec2 p) const {
  OutlinePoint out;
  out.feature = Feature::Curve;
  const double ax = std::abs(p.x), ay = std::abs(p.y);
  Vec2 q;
  if (a_ == b_) {
    const double r = std::hypot(ax, ay);
    q = r > 0.0 ? Vec2{a_ * ax / r, a_ * ay / r} : Vec2{a_, 0.0};  // the centre: any point; the front
  } else if (a_ > b_) {
    q = first_quadrant_closest(a_, b_, ax, ay);
  } else {
    const Vec2 swapped = first_quadrant_closest(b_, a_, ay, ax);
    q = {swapped.y, swapped.x};
  }
  q = {std::copysign(q.x, p.x), std::copysign(q.y, p.y)};
  // The outward normal along the gradient of x^2/a^2 + y^2/b^2, defined at every outline point.
  const Vec2 grad{q.x / (a_ * a_), q.y / (b_ * b_)};
  out.point = q;
  out.normal = unit(grad);
  const bool in = (p.x / a_) * (p.x / a_) + (p.y / b_) * (p.y / b_) < 1.0;
  out.distance = (in ? -1.0 : 1.0) * norm(p - q);
  // Radius of curvature of an ellipse at (x, y): a^2 b^2 (x^2/a^4 + y^2/b^4)^(3/2).
  const double g2 = dot(grad, grad);
  out.curvature_radius = a_ * a_ * b_ * b_ * g2 * std::sqrt(g2);
  out.arc = std::atan2(q.y / b_, q.x / a_);  // the ellipse's parameter angle stands in for arc
  return out;
}

double ExactOutline::mean_curvature(const OutlinePoint& at, double half_width) const {
  if (!is_polygon()) return 1.0 / at.curvature_radius;
  if (!(half_width > 0.0)) return at.feature == Feature::Corner ? 1.0 / rc_ : 0.0;
  // Length of [at.arc - h, at.arc + h] lying on corner arcs, over the periodic outline.
  const double lo = at.arc - half_width, hi = at.arc + half_width;
  double on_arcs = 0.0;
  for (std::size_t i = 0; i < inner_.size(); ++i) {
    const double c1 = edge_start_[i], c0 = c1 - rc_ * corner_angle_[i];
    for (const double shift : {-perimeter_, 0.0, perimeter_})
      on_arcs += std::max(0.0, std::min(hi, c1 + shift) - std::max(lo, c0 + shift));
  }
  return on_arcs / (2.0 * half_width * rc_);
}

std::vector<Vec2> ExactOutline::sample(int per_unit) const {
  if (per_unit < 1) throw Error(fmt::format("ExactOutline::sample: per_unit must be at least 1, got {}", per_unit));
  std::vector<Vec2> pts;
  if (!is_polygon()) {
    const int n = std::max(64, static_cast<int>(std::ceil(perimeter_ * per_unit)));
    for (int k = 0; k < n; ++k) pts.push_back(geom::point_at({a_, b_}, 2.0 * kPi * k / n));
    return pts;
  }
  const std::size_t n = inner_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 from = edge_normal_[(i + n - 1) % n];
    const int arc_steps = std::max(2, static_cast<int>(std::ceil(rc_ * corner_angle_[i] * per_unit)));
    const double start = std::atan2(from.y, from.x);
    for (int k = 0; k < arc_steps; ++k) {
      const double t = start + corner_angle_[i] * k / arc_steps;
      pts.push_back(inner_[i] + rc_ * Vec2{std::cos(t), std::sin(t)});
    }
    const Vec2 a = inner_[i] + rc_ * edge_normal_[i], b = inner_[(i + 1) % n] + rc_ * edge_normal_[i];
    const int steps = std::max(1, static_cast<int>(std::ceil(edge_length_[i] * per_unit)));
    for (int k = 0; k < steps; ++k) pts.push_back(a + (static_cast<double>(k) / steps) * (b - a));
  }
  return pts;
}

}  // namespace dragdem::body

#include "body/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace dragdem::body::geom {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

Vec2 left_normal(Vec2 v) { return {-v.y, v.x}; }
Vec2 unit(Vec2 v) { return (1.0 / norm(v)) * v; }

double point_segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double u = std::clamp(dot(p - a, ab) / dot(ab, ab), 0.0, 1.0);
  return norm(p - (a + u * ab));
}

// Five-point Gauss-Legendre rule on [t0, t1]: exact for polynomials of degree 9, so a few
// hundred panels integrate the smooth speed functions below to rounding error.
template <class F>
double gauss5(const F& f, double t0, double t1) {
  static constexpr double x[] = {0.0, 0.5384693101056831, 0.9061798459386640};
  static constexpr double w[] = {0.5688888888888889, 0.4786286704993665, 0.2369268850561891};
  const double mid = 0.5 * (t0 + t1);
  const double half = 0.5 * (t1 - t0);
  double sum = w[0] * f(mid);
  for (int i = 1; i < 3; ++i) sum += w[i] * (f(mid - half * x[i]) + f(mid + half * x[i]));
  return half * sum;
}

template <class F>
double integrate(const F& f, double t0, double t1, int panels) {
  const double h = (t1 - t0) / panels;
  double sum = 0.0;
  for (int i = 0; i < panels; ++i) sum += gauss5(f, t0 + i * h, t0 + (i + 1) * h);
  return sum;
}


// Unsigned distance from (y0, y1), both >= 0, to the ellipse with semi-axes e0 >= e1 > 0.
double first_quadrant_distance(double e0, double e1, double y0, double y1) {
  if (y1 > 0.0) {
    if (y0 > 0.0) {
      const double z0 = y0 / e0;
      const double z1 = y1 / e1;
      const double g = z0 * z0 + z1 * z1 - 1.0;
      if (g == 0.0) return 0.0;
      const double r0 = (e0 / e1) * (e0 / e1);
      const double s = root_for_closest_point(r0, z0, z1, g);
      const double x0 = r0 * y0 / (s + r0);
      const double x1 = y1 / (s + 1.0);
      return std::hypot(x0 - y0, x1 - y1);
    }
    return std::abs(y1 - e1);  // on the short axis: the nearest point is its end
  }
  // On the long axis: inside the evolute's cusp the nearest point is off the axis.
  const double numer0 = e0 * y0;
  const double denom0 = e0 * e0 - e1 * e1;
  if (numer0 < denom0) {
    const double xde0 = numer0 / denom0;
    const double x0 = e0 * xde0;
    const double x1 = e1 * std::sqrt(1.0 - xde0 * xde0);
    return std::hypot(x0 - y0, x1);
  }
  return std::abs(y0 - e0);
}

}  // namespace

// Eberly, "Distance from a point to an ellipse" (2013): for a point (y0, y1) in the first
// quadrant outside the axes, the closest point is x_i = r_i y_i / (s + r_i) for the unique root
// s of sum (r_i y_i / e_i / (s + r_i))^2 = 1, which bisection finds robustly (no Newton
// divergence near the ellipse's evolute).
double root_for_closest_point(double r0, double z0, double z1, double g) {
  const double n0 = r0 * z0;
  double s0 = z1 - 1.0;
  double s1 = (g < 0.0) ? 0.0 : std::hypot(n0, z1) - 1.0;
  double s = 0.0;
  for (int i = 0; i < 2000; ++i) {
    s = 0.5 * (s0 + s1);
    if (s == s0 || s == s1) break;
    const double ratio0 = n0 / (s + r0);
    const double ratio1 = z1 / (s + 1.0);
    const double gs = ratio0 * ratio0 + ratio1 * ratio1 - 1.0;
    if (gs > 0.0) {
      s0 = s;
    } else if (gs < 0.0) {
      s1 = s;
    } else {
      break;
    }
  }
  return s;
}

std::vector<Vec2> offset_inward(const std::vector<Vec2>& ccw, double r) {
  const std::size_t n = ccw.size();
  std::vector<Vec2> normals(n);
  std::vector<double> offsets(n);  // moved edge i: dot(normals[i], p) == offsets[i]
  for (std::size_t i = 0; i < n; ++i) {
    normals[i] = left_normal(unit(ccw[(i + 1) % n] - ccw[i]));
    offsets[i] = dot(normals[i], ccw[i]) + r;
  }
  std::vector<Vec2> corners(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + n - 1) % n;  // the edge ending at corner i
    const Vec2 p = normals[j];
    const Vec2 q = normals[i];
    const double det = p.x * q.y - p.y * q.x;
    corners[i] = {(offsets[j] * q.y - p.y * offsets[i]) / det,
                  (p.x * offsets[i] - offsets[j] * q.x) / det};
  }
  return corners;
}

double polygon_signed_distance(const std::vector<Vec2>& ccw, Vec2 p) {
  // Inside a convex polygon the distance to the boundary is the distance to the nearest edge
  // line; outside it is the distance to the nearest edge segment.
  const std::size_t n = ccw.size();
  double deepest = -std::numeric_limits<double>::infinity();  // max signed distance to a line
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 outward = -1.0 * left_normal(unit(ccw[(i + 1) % n] - ccw[i]));
    deepest = std::max(deepest, dot(outward, p - ccw[i]));
  }
  if (deepest <= 0.0) return deepest;
  double nearest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    nearest = std::min(nearest, point_segment_distance(p, ccw[i], ccw[(i + 1) % n]));
  }
  return nearest;
}

double polygon_area(const std::vector<Vec2>& ccw) {
  double twice = 0.0;
  for (std::size_t i = 0; i < ccw.size(); ++i) {
    const Vec2 a = ccw[i];
    const Vec2 b = ccw[(i + 1) % ccw.size()];
    twice += a.x * b.y - b.x * a.y;
  }
  return 0.5 * twice;
}

Vec2 point_at(Ellipse e, double t) { return {e.a * std::cos(t), e.b * std::sin(t)}; }

Vec2 inward_normal_at(Ellipse e, double t) {
  // The outward normal is along the gradient of x^2/a^2 + y^2/b^2, i.e. (b cos t, a sin t).
  const Vec2 outward{e.b * std::cos(t), e.a * std::sin(t)};
  return (-1.0 / norm(outward)) * outward;
}

double speed_at(Ellipse e, double t) { return std::hypot(e.a * std::sin(t), e.b * std::cos(t)); }

double min_curvature_radius(Ellipse e) {
  return std::min(e.a, e.b) * std::min(e.a, e.b) / std::max(e.a, e.b);
}

double ellipse_perimeter(Ellipse e) {
  return integrate([e](double t) { return speed_at(e, t); }, 0.0, kTwoPi, 256);
}

double ellipse_signed_distance(Ellipse e, Vec2 p) {
  if (e.a == e.b) return norm(p) - e.a;
  const bool x_long = e.a >= e.b;
  const double e0 = x_long ? e.a : e.b;
  const double e1 = x_long ? e.b : e.a;
  const double y0 = std::abs(x_long ? p.x : p.y);
  const double y1 = std::abs(x_long ? p.y : p.x);
  const double d = first_quadrant_distance(e0, e1, y0, y1);
  const bool in = (y0 / e0) * (y0 / e0) + (y1 / e1) * (y1 / e1) < 1.0;
  return in ? -d : d;
}

// ---- ParallelCurve ----

namespace {
constexpr int kArcPanels = 1024;
}

ParallelCurve::ParallelCurve(Ellipse e, double r)
    : e_(e), r_(r), h_(kTwoPi / kArcPanels), cumulative_(kArcPanels + 1, 0.0) {
  const auto w = [this](double t) { return speed(t); };
  for (int i = 0; i < kArcPanels; ++i) {
    cumulative_[i + 1] = cumulative_[i] + gauss5(w, i * h_, (i + 1) * h_);
  }
}

Vec2 ParallelCurve::point(double t) const {
  return point_at(e_, t) + r_ * inward_normal_at(e_, t);
}

double ParallelCurve::speed(double t) const {
  // The ellipse's curvature is a b / v^3 with v = speed_at(t), so v (1 - r k) = v - r a b / v^2.
  const double v = speed_at(e_, t);
  return v - r_ * e_.a * e_.b / (v * v);
}

double ParallelCurve::arc_from_node(int panel, double t) const {
  return gauss5([this](double u) { return speed(u); }, panel * h_, t);
}

double ParallelCurve::param_at_arc(double s) const {
  if (s <= 0.0) return 0.0;
  if (s >= length()) return kTwoPi;
  const auto above = std::upper_bound(cumulative_.begin(), cumulative_.end(), s);
  const int panel = static_cast<int>(above - cumulative_.begin()) - 1;
  const double t0 = panel * h_;
  const double t1 = t0 + h_;
  const double s0 = cumulative_[panel];
  // Linear guess, then Newton on arc(t) - s; one panel is small, so this converges in a few steps.
  double t = t0 + h_ * (s - s0) / (cumulative_[panel + 1] - s0);
  for (int iter = 0; iter < 50; ++iter) {
    const double step = (s0 + arc_from_node(panel, t) - s) / speed(t);
    t = std::clamp(t - step, t0, t1);
    if (std::abs(step) < 1e-15) break;
  }
  return t;
}

}  // namespace dragdem::body::geom

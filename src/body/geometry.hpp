#pragma once
// Plane-geometry helpers behind shapes.cpp and surface_disks.cpp: convex polygons, ellipses and
// their inward parallel curves. Internal to the body layer; the public API is shapes.hpp.
#include <vector>

#include "body/shapes.hpp"
#include "core/vec2.hpp"

namespace dragdem::body::geom {

// ---- the nominal outline of a (validated) ShapeSpec ----

bool is_polygon(ShapeKind kind);  // square, rectangle, triangle

// Corners of a polygonal shape, counter-clockwise, the foremost (+x) first, the lower one
// first if two are level.
std::vector<Vec2> corners(const ShapeSpec& s);

// Radius of the largest disk inside a polygonal shape; ds/2 must stay below it.
double inradius(const ShapeSpec& s);

// ---- convex polygons (vertices counter-clockwise) ----

// Inward parallel polygon at distance r: each edge moved inward by r, corners where neighbouring
// moved edges meet. Valid while r is below the polygon's inradius.
std::vector<Vec2> offset_inward(const std::vector<Vec2>& ccw, double r);

// Signed distance to the polygon's boundary (negative inside).
double polygon_signed_distance(const std::vector<Vec2>& ccw, Vec2 p);

// Area by the shoelace formula (positive for counter-clockwise vertices).
double polygon_area(const std::vector<Vec2>& ccw);

// ---- ellipses, axis-aligned and centred at the origin ----

struct Ellipse {
  double a;  // semi-axis along x
  double b;  // semi-axis along y
};

Ellipse ellipse_of(const ShapeSpec& s);  // a disk or an ellipse

Vec2 point_at(Ellipse e, double t);           // (a cos t, b sin t)
Vec2 inward_normal_at(Ellipse e, double t);   // unit normal pointing into the ellipse
double speed_at(Ellipse e, double t);         // |d point_at / dt|
double min_curvature_radius(Ellipse e);       // min(a,b)^2 / max(a,b), at the ends of the long axis
double ellipse_perimeter(Ellipse e);
double ellipse_signed_distance(Ellipse e, Vec2 p);

// The inward parallel curve of an ellipse at distance r: p(t) = point_at(t) + r * inward_normal_at(t).
// Not an ellipse; smooth and convex while r < min_curvature_radius. Its arc length is tabulated
// once so points evenly spaced by arc length can be found by Newton steps.
class ParallelCurve {
 public:
  ParallelCurve(Ellipse e, double r);
  double length() const { return cumulative_.back(); }
  Vec2 point(double t) const;
  double speed(double t) const;            // |dp/dt| = speed_at(t) * (1 - r * curvature(t))
  double param_at_arc(double s) const;     // t in [0, 2 pi] with arc length s from t = 0

 private:
  double arc_from_node(int panel, double t) const;  // arc length from the panel's start to t

  Ellipse e_;
  double r_;
  double h_;                        // panel width in t
  std::vector<double> cumulative_;  // arc length at t = i * h_
};

// The root s of Eberly's ellipse closest-point equation for a first-quadrant point off the axes:
// r0 = (e0/e1)^2, z = (y0/e0, y1/e1), g = z0^2 + z1^2 - 1; found by bisection, which converges for
// every point. The closest point is (r0 y0 / (s + r0), y1 / (s + 1)).
double root_for_closest_point(double r0, double z0, double z1, double g);

}  // namespace dragdem::body::geom

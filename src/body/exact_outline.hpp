#pragma once
// The `exact` surface mode (DESIGN section 6): the intruder is its smooth analytic outline, not
// a set of disks. Polygons (square, rectangle, triangles) become convex polygons with rounded
// corners; the disk and the ellipses stay exact. For any point the outline answers the closest
// point, the outward normal there, the signed distance and the local radius of curvature, which
// is all a grain-outline Hertz contact needs.
//
// Rounded polygons are the Minkowski sum of the nominal polygon offset inward by the corner
// radius rc and a disk of radius rc: every edge stays on its nominal edge line, so squares and
// rectangles keep their nominal extents exactly, and only the corners are cut (a triangle's
// apex by rc (1 / sin(half angle) - 1)).
//
// Frame: relative to the shape's area centroid, as everything in shapes.hpp.
#include <limits>
#include <string>
#include <vector>

#include "body/shapes.hpp"
#include "core/vec2.hpp"

namespace dragdem::body {

// What part of the outline a closest point lies on.
enum class Feature { Edge, Corner, Curve };

struct OutlinePoint {
  Vec2 point;              // the closest point on the outline
  Vec2 normal;             // unit outward normal there
  double distance = 0.0;   // signed distance of the query point: < 0 inside, > 0 outside
  double curvature_radius = std::numeric_limits<double>::infinity();  // infinite on a flat edge
  Feature feature = Feature::Edge;
  int index = 0;           // the edge or corner (corner i joins edge i-1 and edge i); 0 on curves
  // Polygons: arc length of the closest point from the start of corner 0's arc, counter-
  // clockwise. Ellipses: the parameter angle t of the point (a cos t, b sin t).
  double arc = 0.0;
};

// The default corner radius of exact polygons, in grain diameters.
inline constexpr double kDefaultCornerRadius = 0.05;

class ExactOutline {
 public:
  // The exact outline of a shape. `corner_radius` rounds polygons (ignored for the disk and the
  // ellipses); `key` names the configuration key in errors. Throws dragdem::Error for an invalid
  // shape, or a corner radius that is not positive and finite or not below the polygon's inradius.
  static ExactOutline of(const ShapeSpec& s, double corner_radius = kDefaultCornerRadius,
                         const std::string& key = "intruder.corner_radius");
  // A convex polygon with rounded corners from its nominal vertices (counter-clockwise, at least
  // three). Throws dragdem::Error naming `key` if the vertices are not finite, not
  // counter-clockwise, not strictly convex, or the corner radius is invalid as above.
  static ExactOutline polygon(const std::vector<Vec2>& ccw, double corner_radius,
                              const std::string& key = "intruder.corner_radius");
  // An axis-aligned ellipse with semi-axes a (x) and b (y); a == b is a disk.
  static ExactOutline ellipse(double a, double b, const std::string& key = "intruder.size");

  bool is_polygon() const { return !inner_.empty(); }
  double corner_radius() const { return rc_; }
  double perimeter() const { return perimeter_; }
  Box2 bounds() const { return bounds_; }

  // The closest point on the outline to p, with its normal, signed distance and curvature.
  // Defined for every finite p, including the centre and points on the axes or the outline.
  OutlinePoint closest(Vec2 p) const;
  double signed_distance(Vec2 p) const { return closest(p).distance; }

  // The curvature (1 / radius) averaged over the arc [arc - half_width, arc + half_width]: on
  // a rounded polygon it ramps from 0 (flat edge) to 1 / rc (corner) as the interval slides onto
  // the corner, so a contact whose patch straddles the junction sees a blend, not a jump. On an
  // ellipse it is the local curvature at `arc`'s point (smooth already; half_width unused).
  double mean_curvature(const OutlinePoint& at, double half_width) const;

  // Points on the outline, counter-clockwise, at least `per_unit` per unit length (the last
  // does not repeat the first), for drawing and for brute-force checks.
  std::vector<Vec2> sample(int per_unit) const;

 private:
  OutlinePoint closest_on_polygon(Vec2 p) const;
  OutlinePoint closest_on_ellipse(Vec2 p) const;

  // Polygons: the inward-offset vertices, their edges' outward unit normals and lengths, the
  // corner arcs' turning angles, and where each edge starts along the outline.
  std::vector<Vec2> inner_;
  std::vector<Vec2> edge_normal_;
  std::vector<double> edge_length_, corner_angle_, edge_start_;
  double rc_ = 0.0;
  double a_ = 0.0, b_ = 0.0;  // ellipses
  double perimeter_ = 0.0;
  Box2 bounds_{0, 0, 0, 0};
};

}  // namespace dragdem::body

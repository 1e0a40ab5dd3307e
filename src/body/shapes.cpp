#include "body/shapes.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "body/geometry.hpp"
#include "core/error.hpp"

namespace dragdem::body {
namespace {

constexpr double kPi = std::numbers::pi;
const double kSqrt3 = std::sqrt(3.0);

// The paper's shapes (DESIGN section 6). S5's size is not printed: 0.37 = l_cs/S in its Table 2
// implies an x-extent near 6.7. The triangles have side 10, so height 5 sqrt(3).
ShapeSpec paper_shape(int number) {
  const double triangle_height = 5.0 * kSqrt3;
  switch (number) {
    case 1: return {"S1", ShapeKind::Square, 10.0, 10.0, false};
    case 2: return {"S2", ShapeKind::Rectangle, 20.0, 10.0, false};
    case 3: return {"S3", ShapeKind::Disk, 10.0, 10.0, false};
    case 4: return {"S4", ShapeKind::Ellipse, 20.0, 10.0, false};
    case 5: return {"S5", ShapeKind::Ellipse, 6.7, 10.0, false};
    case 6: return {"S6", ShapeKind::Triangle, triangle_height, 10.0, false};
    default: return {"S7", ShapeKind::Triangle, triangle_height, 10.0, true};
  }
}

std::string upper(std::string text) {
  for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return text;
}

std::string describe(const ShapeSpec& s) {
  return fmt::format("{} ({} {} x {})", s.id.empty() ? "shape" : s.id, kind_name(s.kind),
                     s.length_x, s.length_y);
}

bool nearly_equal(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(a, b); }

// Points from a to b (a included, b not), at least `per_unit` per unit length.
void append_edge(std::vector<Vec2>& points, Vec2 a, Vec2 b, int per_unit) {
  const double length = norm(b - a);
  const int segments = std::max(1, static_cast<int>(std::ceil(length * per_unit)));
  for (int j = 0; j < segments; ++j) points.push_back(a + (static_cast<double>(j) / segments) * (b - a));
}

}  // namespace

namespace geom {

bool is_polygon(ShapeKind kind) {
  return kind == ShapeKind::Square || kind == ShapeKind::Rectangle || kind == ShapeKind::Triangle;
}

std::vector<Vec2> corners(const ShapeSpec& s) {
  const double hx = 0.5 * s.length_x;
  const double hy = 0.5 * s.length_y;
  if (s.kind != ShapeKind::Triangle) return {{hx, -hy}, {hx, hy}, {-hx, hy}, {-hx, -hy}};
  // The centroid sits at 1/3 of the height h from the flat face, 2/3 from the apex.
  const double h = s.length_x;
  if (s.vertex_forward) return {{2.0 * h / 3.0, 0.0}, {-h / 3.0, hy}, {-h / 3.0, -hy}};
  return {{h / 3.0, -hy}, {h / 3.0, hy}, {-2.0 * h / 3.0, 0.0}};
}

double inradius(const ShapeSpec& s) {
  if (s.kind == ShapeKind::Triangle) return 2.0 * area(s) / perimeter(s);
  return 0.5 * std::min(s.length_x, s.length_y);
}

Ellipse ellipse_of(const ShapeSpec& s) { return {0.5 * s.length_x, 0.5 * s.length_y}; }

}  // namespace geom

std::string kind_name(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::Square: return "square";
    case ShapeKind::Rectangle: return "rectangle";
    case ShapeKind::Disk: return "disk";
    case ShapeKind::Ellipse: return "ellipse";
    case ShapeKind::Triangle: return "triangle";
  }
  return "unknown";
}

std::string surface_name(SurfaceKind s) { return s == SurfaceKind::Exact ? "exact" : "particles"; }

SurfaceKind surface_from_name(const std::string& name, const std::string& where) {
  if (name == "particles") return SurfaceKind::Particles;
  if (name == "exact") return SurfaceKind::Exact;
  throw Error(fmt::format("{}: surface = '{}', expected \"particles\" or \"exact\"", where, name));
}

ShapeSpec default_shape(const std::string& id) {
  static const std::array<std::string, 7> ids = {"S1", "S2", "S3", "S4", "S5", "S6", "S7"};
  const auto found = std::find(ids.begin(), ids.end(), upper(id));
  if (found == ids.end()) {
    throw Error(fmt::format("unknown intruder shape '{}': expected one of S1, S2, S3, S4, S5, S6, "
                            "S7 (case-insensitive)", id));
  }
  return paper_shape(static_cast<int>(found - ids.begin()) + 1);
}

ShapeSpec custom_shape(ShapeKind kind, double length_x, double length_y, bool vertex_forward) {
  ShapeSpec s{"custom", kind, length_x, length_y, vertex_forward};
  validate(s);
  return s;
}

ShapeSpec with_size(ShapeSpec s, double length_x, double length_y) {
  s.length_x = length_x;
  s.length_y = length_y;
  validate(s);
  return s;
}

void validate(const ShapeSpec& s) {
  if (kind_name(s.kind) == "unknown") {
    throw Error(fmt::format("shape {}: unknown kind {}; expected square, rectangle, disk, "
                            "ellipse or triangle", s.id, static_cast<int>(s.kind)));
  }
  for (const double extent : {s.length_x, s.length_y}) {
    if (!std::isfinite(extent) || extent <= 0.0) {
      throw Error(fmt::format("shape {}: extents must be positive and finite, got {} x {}",
                              describe(s), s.length_x, s.length_y));
    }
  }
  const bool needs_equal = s.kind == ShapeKind::Square || s.kind == ShapeKind::Disk;
  if (needs_equal && !nearly_equal(s.length_x, s.length_y)) {
    throw Error(fmt::format("shape {}: a {} needs equal x and y extents; use {} for {} x {}",
                            describe(s), kind_name(s.kind),
                            s.kind == ShapeKind::Square ? "a rectangle" : "an ellipse", s.length_x,
                            s.length_y));
  }
}

double perimeter(const ShapeSpec& s) {
  validate(s);
  switch (s.kind) {
    case ShapeKind::Square:
    case ShapeKind::Rectangle: return 2.0 * (s.length_x + s.length_y);
    case ShapeKind::Disk: return kPi * s.length_x;
    case ShapeKind::Ellipse: return geom::ellipse_perimeter(geom::ellipse_of(s));
    case ShapeKind::Triangle: return s.length_y + 2.0 * std::hypot(s.length_x, 0.5 * s.length_y);
  }
  return 0.0;
}

double cross_section(const ShapeSpec& s) {
  validate(s);
  return s.length_y;
}

double area(const ShapeSpec& s) {
  validate(s);
  switch (s.kind) {
    case ShapeKind::Square:
    case ShapeKind::Rectangle: return s.length_x * s.length_y;
    case ShapeKind::Disk:
    case ShapeKind::Ellipse: return 0.25 * kPi * s.length_x * s.length_y;
    case ShapeKind::Triangle: return 0.5 * s.length_x * s.length_y;
  }
  return 0.0;
}

std::vector<Vec2> outline(const ShapeSpec& s, int points_per_unit_length) {
  validate(s);
  if (points_per_unit_length < 1) {
    throw Error(fmt::format("outline of {}: points_per_unit_length must be at least 1, got {}",
                            describe(s), points_per_unit_length));
  }
  std::vector<Vec2> points;
  if (geom::is_polygon(s.kind)) {
    const std::vector<Vec2> c = geom::corners(s);
    for (std::size_t i = 0; i < c.size(); ++i) {
      append_edge(points, c[i], c[(i + 1) % c.size()], points_per_unit_length);
    }
  } else {
    const geom::Ellipse e = geom::ellipse_of(s);
    // A multiple of 4 points puts one on each extreme (front, top, rear, bottom), so the drawn
    // outline keeps the nominal extents.
    const int wanted = std::max(32, static_cast<int>(std::ceil(perimeter(s) * points_per_unit_length)));
    const int n = 4 * ((wanted + 3) / 4);
    for (int k = 0; k < n; ++k) points.push_back(geom::point_at(e, 2.0 * kPi * k / n));
  }
  points.push_back(points.front());
  return points;
}

double signed_distance(const ShapeSpec& s, Vec2 p) {
  validate(s);
  if (geom::is_polygon(s.kind)) return geom::polygon_signed_distance(geom::corners(s), p);
  return geom::ellipse_signed_distance(geom::ellipse_of(s), p);
}

bool inside(const ShapeSpec& s, Vec2 p, double margin) {
  if (!std::isfinite(margin)) {
    throw Error(fmt::format("inside({}): margin must be finite, got {}", describe(s), margin));
  }
  return signed_distance(s, p) <= margin;
}

}  // namespace dragdem::body

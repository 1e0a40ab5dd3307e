// Tests of the intruder shapes (DESIGN section 6): nominal geometry, the inside test and the
// surface disks of the `particles` mode. Reference values are computed here independently of
// the library (analytic formulas, fine numerical integration, brute-force closest points).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "body/shapes.hpp"
#include "core/error.hpp"

namespace {

using dragdem::Error;
using dragdem::Vec2;
using namespace dragdem::body;

constexpr double kPi = std::numbers::pi;
const double kSqrt3 = std::sqrt(3.0);
const std::vector<std::string> kIds = {"S1", "S2", "S3", "S4", "S5", "S6", "S7"};

bool is_curve(const ShapeSpec& s) {
  return s.kind == ShapeKind::Disk || s.kind == ShapeKind::Ellipse;
}

// ---- independent reference geometry ----

Vec2 ellipse_point(double a, double b, double t) { return {a * std::cos(t), b * std::sin(t)}; }

// Point on the inward parallel curve at distance r, from the ellipse's inward normal.
Vec2 parallel_point(double a, double b, double r, double t) {
  const Vec2 n{-b * std::cos(t), -a * std::sin(t)};
  return ellipse_point(a, b, t) + (r / dragdem::norm(n)) * n;
}

// Perimeter of an ellipse by the midpoint rule with many points (spectrally accurate for a
// smooth periodic integrand).
double reference_ellipse_perimeter(double a, double b) {
  const int n = 200000;
  const double h = 2.0 * kPi / n;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t = (i + 0.5) * h;
    sum += std::hypot(a * std::sin(t), b * std::cos(t));
  }
  return sum * h;
}

// Length of the parallel curve between parameters t0 < t1, as a fine polyline.
double parallel_arc(double a, double b, double r, double t0, double t1) {
  const int n = 4000;
  double length = 0.0;
  Vec2 prev = parallel_point(a, b, r, t0);
  for (int i = 1; i <= n; ++i) {
    const Vec2 next = parallel_point(a, b, r, t0 + (t1 - t0) * i / n);
    length += dragdem::norm(next - prev);
    prev = next;
  }
  return length;
}

// Closest point on the ellipse by dense sampling then golden-section refinement.
struct Closest {
  double distance;
  double t;
};
Closest closest_on_ellipse(double a, double b, Vec2 p) {
  const auto dist2 = [&](double t) {
    const Vec2 d = ellipse_point(a, b, t) - p;
    return dragdem::dot(d, d);
  };
  const int samples = 4000;
  const double h = 2.0 * kPi / samples;
  int best = 0;
  for (int i = 1; i < samples; ++i) {
    if (dist2(i * h) < dist2(best * h)) best = i;
  }
  double lo = (best - 1) * h;
  double hi = (best + 1) * h;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int iter = 0; iter < 200; ++iter) {
    const double m1 = hi - g * (hi - lo);
    const double m2 = lo + g * (hi - lo);
    if (dist2(m1) < dist2(m2)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  double t = std::fmod(0.5 * (lo + hi) + 2.0 * kPi, 2.0 * kPi);
  return {std::sqrt(dist2(t)), t};
}

double segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double u = std::clamp(dragdem::dot(p - a, ab) / dragdem::dot(ab, ab), 0.0, 1.0);
  return dragdem::norm(p - (a + u * ab));
}

// Distance to a closed polyline (the outline of a polygonal shape contains its exact corners).
double polyline_distance(const std::vector<Vec2>& closed, Vec2 p) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < closed.size(); ++i) {
    d = std::min(d, segment_distance(p, closed[i], closed[i + 1]));
  }
  return d;
}

// Distance from p to the nominal outline, computed without the library's signed_distance.
double reference_distance(const ShapeSpec& s, Vec2 p) {
  if (is_curve(s)) return closest_on_ellipse(0.5 * s.length_x, 0.5 * s.length_y, p).distance;
  return polyline_distance(outline(s), p);
}

struct Polygon {
  double area;
  Vec2 centroid;
};
Polygon shoelace(const std::vector<Vec2>& closed) {
  double twice_area = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  for (std::size_t i = 0; i + 1 < closed.size(); ++i) {
    const Vec2 p = closed[i];
    const Vec2 q = closed[i + 1];
    const double cross = p.x * q.y - q.x * p.y;
    twice_area += cross;
    cx += (p.x + q.x) * cross;
    cy += (p.y + q.y) * cross;
  }
  const double area = 0.5 * twice_area;
  return {area, {cx / (6.0 * area), cy / (6.0 * area)}};
}

// The surface-disk count the rule of DESIGN section 6 gives, from this file's own geometry.
int expected_disk_count(const ShapeSpec& s, double ds) {
  const auto segments = [ds](double edge) { return static_cast<int>(std::ceil(edge / ds - 1e-9)); };
  switch (s.kind) {
    case ShapeKind::Square:
    case ShapeKind::Rectangle:
      // The inward-offset rectangle is (Lx - ds) by (Ly - ds).
      return 2 * segments(s.length_x - ds) + 2 * segments(s.length_y - ds);
    case ShapeKind::Triangle: {
      // Only the equilateral case is counted here: the offset triangle has side
      // side - 2 sqrt(3) (ds/2), since the inradius shrinks by ds/2 and side = 2 sqrt(3) inradius.
      EXPECT_NEAR(s.length_x, s.length_y * kSqrt3 / 2.0, 1e-12);
      return 3 * segments(s.length_y - kSqrt3 * ds);
    }
    case ShapeKind::Disk:
    case ShapeKind::Ellipse: {
      // Inward parallel curve of a convex outline at distance r: length S - 2 pi r (Steiner).
      const double length = reference_ellipse_perimeter(0.5 * s.length_x, 0.5 * s.length_y) - kPi * ds;
      return static_cast<int>(std::lround(length / ds));
    }
  }
  return -1;
}

std::vector<ShapeSpec> all_default_shapes() {
  std::vector<ShapeSpec> shapes;
  for (const auto& id : kIds) shapes.push_back(default_shape(id));
  return shapes;
}

// The defaults plus custom shapes that exercise non-default proportions.
std::vector<ShapeSpec> shapes_under_test() {
  std::vector<ShapeSpec> shapes = all_default_shapes();
  shapes.push_back(custom_shape(ShapeKind::Rectangle, 15.0, 10.0));            // Table 2's S2
  shapes.push_back(custom_shape(ShapeKind::Triangle, 12.0, 10.0, true));       // tall isosceles
  shapes.push_back(custom_shape(ShapeKind::Triangle, 4.0, 10.0, false));       // flat isosceles
  shapes.push_back(custom_shape(ShapeKind::Ellipse, 30.0, 10.0));
  shapes.push_back(with_size(default_shape("S3"), 14.0, 14.0));
  return shapes;
}

template <class F>
std::string error_message(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "<no dragdem::Error thrown>";
}

// ---- nominal geometry ----

TEST(Shapes, DefaultsHaveThePaperSizes) {
  const ShapeSpec s4 = default_shape("S4");
  EXPECT_EQ(s4.kind, ShapeKind::Ellipse);
  EXPECT_DOUBLE_EQ(s4.length_x, 20.0);
  const ShapeSpec s5 = default_shape("s5");  // case-insensitive
  EXPECT_EQ(s5.id, "S5");
  EXPECT_DOUBLE_EQ(s5.length_x, 6.7);
  EXPECT_EQ(default_shape("S2").kind, ShapeKind::Rectangle);
  EXPECT_FALSE(default_shape("S6").vertex_forward);
  EXPECT_TRUE(default_shape("S7").vertex_forward);
  EXPECT_NEAR(default_shape("S7").length_x, 5.0 * kSqrt3, 1e-14);
}

TEST(Shapes, PerimeterMatchesAnalyticValues) {
  EXPECT_NEAR(perimeter(default_shape("S1")), 40.0, 1e-12);
  EXPECT_NEAR(perimeter(default_shape("S2")), 60.0, 1e-12);
  EXPECT_NEAR(perimeter(default_shape("S3")), 10.0 * kPi, 1e-12);
  EXPECT_NEAR(perimeter(default_shape("S4")), reference_ellipse_perimeter(10.0, 5.0), 1e-10);
  EXPECT_NEAR(perimeter(default_shape("S4")), 48.44, 0.005);
  EXPECT_NEAR(perimeter(default_shape("S5")), reference_ellipse_perimeter(3.35, 5.0), 1e-10);
  EXPECT_NEAR(perimeter(default_shape("S5")), 26.5, 0.05);
  EXPECT_NEAR(perimeter(default_shape("S6")), 30.0, 1e-12);
  EXPECT_NEAR(perimeter(default_shape("S7")), 30.0, 1e-12);
  // An isosceles triangle of height 12 and base 10 has legs sqrt(12^2 + 5^2) = 13.
  EXPECT_NEAR(perimeter(custom_shape(ShapeKind::Triangle, 12.0, 10.0)), 36.0, 1e-12);
}

TEST(Shapes, CrossSectionIsTenForAllSeven) {
  for (const auto& s : all_default_shapes()) {
    SCOPED_TRACE(s.id);
    EXPECT_DOUBLE_EQ(cross_section(s), 10.0);
  }
}

TEST(Shapes, AreaMatchesAnalyticValues) {
  EXPECT_NEAR(area(default_shape("S1")), 100.0, 1e-12);
  EXPECT_NEAR(area(default_shape("S2")), 200.0, 1e-12);
  EXPECT_NEAR(area(default_shape("S3")), 25.0 * kPi, 1e-12);
  EXPECT_NEAR(area(default_shape("S4")), 50.0 * kPi, 1e-12);
  EXPECT_NEAR(area(default_shape("S5")), kPi * 3.35 * 5.0, 1e-12);
  EXPECT_NEAR(area(default_shape("S6")), 25.0 * kSqrt3, 1e-12);  // sqrt(3)/4 * side^2
  EXPECT_NEAR(area(default_shape("S7")), 25.0 * kSqrt3, 1e-12);
}

TEST(Shapes, OutlineIsClosedCounterClockwiseAndCentredOnTheCentroid) {
  for (const auto& s : shapes_under_test()) {
    SCOPED_TRACE(s.id + " " + kind_name(s.kind));
    const std::vector<Vec2> line = outline(s);
    ASSERT_GE(line.size(), 4u);
    EXPECT_EQ(line.front().x, line.back().x);
    EXPECT_EQ(line.front().y, line.back().y);
    const Polygon poly = shoelace(line);
    EXPECT_GT(poly.area, 0.0);  // counter-clockwise
    EXPECT_NEAR(poly.centroid.x, 0.0, 1e-9);
    EXPECT_NEAR(poly.centroid.y, 0.0, 1e-9);
    // Polygons are exact; the inscribed polygon of a curve loses area ~ (2 pi / n)^2 / 6.
    EXPECT_NEAR(poly.area, area(s), (is_curve(s) ? 1e-3 : 1e-12) * area(s));
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    for (const Vec2 p : line) {
      EXPECT_NEAR(signed_distance(s, p), 0.0, 1e-12);  // every point on the nominal outline
      xmin = std::min(xmin, p.x);
      xmax = std::max(xmax, p.x);
      ymin = std::min(ymin, p.y);
      ymax = std::max(ymax, p.y);
    }
    EXPECT_NEAR(xmax - xmin, s.length_x, 1e-12);
    EXPECT_NEAR(ymax - ymin, s.length_y, 1e-12);
  }
}

TEST(Shapes, OutlineDensityFollowsTheRequest) {
  const ShapeSpec s1 = default_shape("S1");
  EXPECT_EQ(outline(s1, 8).size(), 4u * 80u + 1u);  // 80 points per edge of 10, plus closure
  EXPECT_EQ(outline(s1, 1).size(), 4u * 10u + 1u);
}

TEST(Shapes, TrianglesSitOnTheirCentroidWithTheRightFaceForward) {
  const double h = 5.0 * kSqrt3;
  for (const auto& id : {"S6", "S7"}) {
    SCOPED_TRACE(id);
    const ShapeSpec s = default_shape(id);
    const std::vector<Vec2> line = outline(s);
    double xmin = 1e300, xmax = -1e300;
    for (const Vec2 p : line) {
      xmin = std::min(xmin, p.x);
      xmax = std::max(xmax, p.x);
    }
    // The flat face is at 1/3 of the height from the centroid, the apex at 2/3.
    EXPECT_NEAR(xmax, s.vertex_forward ? 2.0 * h / 3.0 : h / 3.0, 1e-12);
    EXPECT_NEAR(xmin, s.vertex_forward ? -h / 3.0 : -2.0 * h / 3.0, 1e-12);
  }
  // The flat face forward: the whole front edge x = h/3, |y| <= 5 belongs to S6's outline.
  EXPECT_NEAR(signed_distance(default_shape("S6"), {h / 3.0, 4.9}), 0.0, 1e-12);
  EXPECT_GT(signed_distance(default_shape("S7"), {h / 3.0, 4.9}), 1.0);
}

TEST(Shapes, S6AndS7AreMirrorImages) {
  const ShapeSpec s6 = default_shape("S6");
  const ShapeSpec s7 = default_shape("S7");
  for (const Vec2 p : outline(s6)) EXPECT_NEAR(signed_distance(s7, {-p.x, p.y}), 0.0, 1e-12);
  const SurfaceDisks d6 = build_surface_disks(s6);
  const SurfaceDisks d7 = build_surface_disks(s7);
  ASSERT_EQ(d6.centres.size(), d7.centres.size());
  for (const Vec2 c : d6.centres) {
    double nearest = 1e300;
    for (const Vec2 q : d7.centres) nearest = std::min(nearest, std::hypot(q.x + c.x, q.y - c.y));
    EXPECT_LT(nearest, 1e-12);
  }
}

// ---- inside ----

TEST(Shapes, InsideSeparatesPointsJustInsideAndJustOutside) {
  for (const auto& s : shapes_under_test()) {
    SCOPED_TRACE(s.id + " " + kind_name(s.kind));
    EXPECT_TRUE(inside(s, {0.0, 0.0}));
    // Every shape is convex and contains its centroid, so scaling a boundary point about the
    // centroid moves it in or out.
    for (const Vec2 q : outline(s, 2)) {
      EXPECT_TRUE(inside(s, (1.0 - 1e-6) * q));
      EXPECT_FALSE(inside(s, (1.0 + 1e-6) * q));
    }
  }
}

TEST(Shapes, InsideWithAMarginUsesTheGrownOutline) {
  const ShapeSpec s1 = default_shape("S1");
  // Beyond the corner (5, 5) by (0.3, 0.3): distance 0.3 sqrt(2) = 0.424 from the square. The
  // grown square has rounded corners, so a box-shaped margin would wrongly accept this at 0.4.
  EXPECT_TRUE(inside(s1, {5.3, 5.3}, 0.43));
  EXPECT_FALSE(inside(s1, {5.3, 5.3}, 0.42));
  EXPECT_TRUE(inside(s1, {5.3, 0.0}, 0.31));
  EXPECT_FALSE(inside(s1, {5.3, 0.0}, 0.29));
  // A negative margin shrinks the outline.
  EXPECT_TRUE(inside(s1, {4.4, 0.0}, -0.5));
  EXPECT_FALSE(inside(s1, {4.6, 0.0}, -0.5));
  const ShapeSpec s4 = default_shape("S4");
  EXPECT_TRUE(inside(s4, {10.3, 0.0}, 0.31));
  EXPECT_FALSE(inside(s4, {10.3, 0.0}, 0.29));
  EXPECT_TRUE(inside(s4, {0.0, 5.5}, 0.51));
  EXPECT_FALSE(inside(s4, {0.0, 5.5}, 0.49));
  // S7's apex at (2h/3, 0): a point 0.2 ahead of it is 0.2 away.
  const double apex = 10.0 / kSqrt3;
  EXPECT_TRUE(inside(default_shape("S7"), {apex + 0.2, 0.0}, 0.21));
  EXPECT_FALSE(inside(default_shape("S7"), {apex + 0.2, 0.0}, 0.19));
  EXPECT_FALSE(inside(default_shape("S6"), {apex + 0.2, 0.0}, 0.21));
}

TEST(Shapes, SignedDistanceMatchesBruteForceClosestPoints) {
  // Deterministic points on a grid around each curved shape, including the region inside the
  // ellipse's evolute where the closest point is not unique-looking to naive methods.
  for (const auto& s : shapes_under_test()) {
    SCOPED_TRACE(s.id + " " + kind_name(s.kind));
    const double a = 0.5 * s.length_x + 2.0;
    const double b = 0.5 * s.length_y + 2.0;
    for (int i = 0; i <= 16; ++i) {
      for (int j = 0; j <= 16; ++j) {
        const Vec2 p{-a + 2.0 * a * i / 16.0 + 0.013, -b + 2.0 * b * j / 16.0 + 0.007};
        const double d = signed_distance(s, p);
        EXPECT_NEAR(std::abs(d), reference_distance(s, p), 1e-9);
      }
    }
  }
}

// ---- surface disks ----

TEST(SurfaceDisks, CountsFollowTheRuleAtUnitDiameter) {
  // By hand, ds = 1:
  //   S1: offset square 9 x 9, 9 segments per edge: 4 corners + 4 * 8 interior = 36.
  //   S2: offset rectangle 19 x 9: 19 + 9 + 19 + 9 segments = 56 disks.
  //   S3: circle of radius 4.5, length 9 pi = 28.27: 28.
  //   S4: S = 48.442, offset length S - pi = 45.30: 45.
  //   S5: S = 26.489, offset length 23.35: 23.
  //   S6, S7: offset side 10 - sqrt(3) = 8.268, ceil = 9 segments per edge: 27.
  const std::vector<int> expected = {36, 56, 28, 45, 23, 27, 27};
  for (std::size_t i = 0; i < kIds.size(); ++i) {
    SCOPED_TRACE(kIds[i]);
    const ShapeSpec s = default_shape(kIds[i]);
    const SurfaceDisks disks = build_surface_disks(s, 1.0);
    EXPECT_EQ(disks.centres.size(), static_cast<std::size_t>(expected[i]));
    EXPECT_EQ(expected_disk_count(s, 1.0), expected[i]);
    EXPECT_DOUBLE_EQ(disks.diameter, 1.0);
  }
}

TEST(SurfaceDisks, CountsFollowTheRuleAtOtherDiameters) {
  for (const double ds : {0.5, 0.7, 1.3, 2.0}) {
    for (const auto& s : all_default_shapes()) {
      SCOPED_TRACE(s.id + " ds=" + std::to_string(ds));
      EXPECT_EQ(build_surface_disks(s, ds).centres.size(),
                static_cast<std::size_t>(expected_disk_count(s, ds)));
    }
  }
}

TEST(SurfaceDisks, PolygonEnvelopesAtUnitDiameter) {
  const auto expect_box = [](const std::string& id, Box2 want) {
    SCOPED_TRACE(id);
    const Box2 got = envelope(build_surface_disks(default_shape(id), 1.0));
    EXPECT_NEAR(got.xmin, want.xmin, 1e-12);
    EXPECT_NEAR(got.xmax, want.xmax, 1e-12);
    EXPECT_NEAR(got.ymin, want.ymin, 1e-12);
    EXPECT_NEAR(got.ymax, want.ymax, 1e-12);
  };
  expect_box("S1", {-5.0, 5.0, -5.0, 5.0});
  expect_box("S2", {-10.0, 10.0, -5.0, 5.0});
  // Triangles, r = ds/2 = 0.5: the offset triangle has side 10 - sqrt(3) = 8.268, so the corner
  // disks reach y = +-(8.268/2 + 0.5): y-extent 9.268. The flat face is touched exactly; the
  // offset apex is r / sin(30 deg) = 2r behind the nominal one, so the envelope stops r short of
  // it: x-extent h - r = 8.660 - 0.5 = 8.160.
  const double h = 5.0 * kSqrt3;
  const double half_y = 0.5 * (10.0 - kSqrt3) + 0.5;
  EXPECT_NEAR(2.0 * half_y, 9.2679491924311, 1e-12);
  expect_box("S6", {-2.0 * h / 3.0 + 0.5, h / 3.0, -half_y, half_y});
  expect_box("S7", {-h / 3.0, 2.0 * h / 3.0 - 0.5, -half_y, half_y});
}

TEST(SurfaceDisks, CurveEnvelopesAtUnitDiameter) {
  // The disks touch the nominal outline only where a disk centre sits at an extreme point of the
  // parallel curve. By symmetry the extremes are at arc 0 (front), L/4 (top), L/2 (rear) and
  // 3L/4 (bottom); disk k sits at arc k L / N, the first at the front. Where the nearest disk is
  // an arc distance delta from an extreme, the envelope falls short there by at most
  // kappa_max delta^2 / 2 (the curve bends away at most that fast), with kappa_max the largest
  // curvature of the parallel curve, 1 / (rho_min - r); and it never overshoots.
  const double ds = 1.0;
  const double r = 0.5 * ds;
  for (const auto& id : {"S3", "S4", "S5"}) {
    SCOPED_TRACE(id);
    const ShapeSpec s = default_shape(id);
    const double a = 0.5 * s.length_x;
    const double b = 0.5 * s.length_y;
    const double length = reference_ellipse_perimeter(a, b) - kPi * ds;
    const SurfaceDisks disks = build_surface_disks(s, ds);
    const double n = static_cast<double>(disks.centres.size());
    const double kappa_max = 1.0 / (std::min(a, b) * std::min(a, b) / std::max(a, b) - r);
    const auto shortfall_bound = [&](double extreme_fraction) {
      const double k = extreme_fraction * n;  // the extreme in units of the spacing
      const double delta = std::abs(k - std::round(k)) * length / n;
      return delta < 1e-12 ? 1e-9 : 0.5 * kappa_max * delta * delta;
    };
    const Box2 box = envelope(disks);
    const double front = a - box.xmax, top = b - box.ymax, rear = a + box.xmin, bottom = b + box.ymin;
    for (const double gap : {front, top, rear, bottom}) EXPECT_GE(gap, -1e-9);
    EXPECT_LE(front, shortfall_bound(0.0));
    EXPECT_LE(top, shortfall_bound(0.25));
    EXPECT_LE(rear, shortfall_bound(0.5));
    EXPECT_LE(bottom, shortfall_bound(0.75));
    EXPECT_NEAR(top, bottom, 1e-12);  // mirror symmetry about the x axis
  }
  // S3's 28 disks (a multiple of 4) sit on all four extremes: exactly 10 x 10.
  const Box2 s3 = envelope(build_surface_disks(default_shape("S3"), ds));
  EXPECT_NEAR(s3.xmax - s3.xmin, 10.0, 1e-9);
  EXPECT_NEAR(s3.ymax - s3.ymin, 10.0, 1e-9);
}

TEST(SurfaceDisks, CentresLieHalfADiameterInsideTheOutline) {
  for (const double ds : {1.0, 0.7, 1.3}) {
    for (const auto& s : shapes_under_test()) {
      SCOPED_TRACE(s.id + " " + kind_name(s.kind) + " ds=" + std::to_string(ds));
      const SurfaceDisks disks = build_surface_disks(s, ds);
      for (const Vec2 c : disks.centres) {
        EXPECT_NEAR(reference_distance(s, c), 0.5 * ds, 1e-9);
        EXPECT_TRUE(inside(s, c));
        EXPECT_LT(signed_distance(s, c), 0.0);
        if (s.kind == ShapeKind::Disk) {
          EXPECT_NEAR(dragdem::norm(c), 0.5 * (s.length_x - ds), 1e-9);
        }
      }
    }
  }
}

TEST(SurfaceDisks, NeighboursLeaveNoGapAndDoNotPileUp) {
  for (const double ds : {1.0, 0.7, 1.3}) {
    for (const auto& s : shapes_under_test()) {
      SCOPED_TRACE(s.id + " " + kind_name(s.kind) + " ds=" + std::to_string(ds));
      const std::vector<Vec2>& c = build_surface_disks(s, ds).centres;
      const std::size_t n = c.size();
      // Polygons use ceil(L/ds) segments: spacing <= ds. Curves use round(L/ds) disks, so the
      // spacing L/N may exceed ds by the factor (N + 1/2)/N at most (S3: 1.0098 ds, a gap of
      // 0.01 grain diameters, which no grain can enter); chords are shorter than arcs.
      const double max_spacing = is_curve(s) ? ds * (1.0 + 0.5 / static_cast<double>(n)) : ds * (1.0 + 1e-12);
      for (std::size_t i = 0; i < n; ++i) {
        const double gap = dragdem::norm(c[(i + 1) % n] - c[i]);
        EXPECT_LE(gap, max_spacing);
        EXPECT_GE(gap, 0.5 * ds);
        // Ordered counter-clockwise: each step turns left about the centroid.
        EXPECT_GT(c[i].x * c[(i + 1) % n].y - c[(i + 1) % n].x * c[i].y, 0.0);
      }
    }
  }
}

TEST(SurfaceDisks, CurveDisksAreEvenlySpacedByArcLength) {
  const double ds = 1.0;
  const double r = 0.5 * ds;
  for (const auto& id : {"S3", "S4", "S5"}) {
    SCOPED_TRACE(id);
    const ShapeSpec s = default_shape(id);
    const double a = 0.5 * s.length_x;
    const double b = 0.5 * s.length_y;
    const std::vector<Vec2>& c = build_surface_disks(s, ds).centres;
    // Each centre's foot on the ellipse gives its parameter; the first disk is at the front.
    std::vector<double> t;
    for (const Vec2 p : c) t.push_back(closest_on_ellipse(a, b, p).t);
    EXPECT_NEAR(c[0].x, a - r, 1e-12);
    EXPECT_NEAR(c[0].y, 0.0, 1e-12);
    t[0] = 0.0;
    t.push_back(2.0 * kPi);
    const double length = parallel_arc(a, b, r, 0.0, 2.0 * kPi);
    // Steiner: the inward parallel curve of a convex outline is shorter by 2 pi r.
    EXPECT_NEAR(length, reference_ellipse_perimeter(a, b) - 2.0 * kPi * r, 1e-5);
    const double spacing = length / static_cast<double>(c.size());
    for (std::size_t k = 0; k + 1 < t.size(); ++k) {
      EXPECT_NEAR(parallel_arc(a, b, r, t[k], t[k + 1]), spacing, 1e-6);
    }
  }
}

TEST(SurfaceDisks, EnvelopeOfASingleDisk) {
  const Box2 box = envelope(SurfaceDisks{{{1.0, 2.0}}, 0.5});
  EXPECT_DOUBLE_EQ(box.xmin, 0.75);
  EXPECT_DOUBLE_EQ(box.xmax, 1.25);
  EXPECT_DOUBLE_EQ(box.ymin, 1.75);
  EXPECT_DOUBLE_EQ(box.ymax, 2.25);
  EXPECT_THROW(envelope(SurfaceDisks{{}, 1.0}), Error);
}

// ---- bad inputs ----

TEST(Shapes, UnknownIdThrowsListingTheValidIds) {
  const std::string message = error_message([] { default_shape("S8"); });
  EXPECT_NE(message.find("S8"), std::string::npos) << message;
  EXPECT_NE(message.find("S1"), std::string::npos) << message;
  EXPECT_NE(message.find("S7"), std::string::npos) << message;
  EXPECT_THROW(default_shape(""), Error);
  EXPECT_THROW(default_shape("square"), Error);
}

TEST(Shapes, BadSizesThrow) {
  const ShapeSpec s2 = default_shape("S2");
  EXPECT_THROW(with_size(s2, -1.0, 10.0), Error);
  EXPECT_THROW(with_size(s2, 20.0, 0.0), Error);
  EXPECT_THROW(with_size(s2, std::nan(""), 10.0), Error);
  EXPECT_THROW(with_size(s2, std::numeric_limits<double>::infinity(), 10.0), Error);
  EXPECT_THROW(with_size(default_shape("S1"), 10.0, 12.0), Error);  // a square needs equal sides
  EXPECT_THROW(with_size(default_shape("S3"), 10.0, 12.0), Error);  // a disk too
  EXPECT_NE(error_message([&] { with_size(s2, -1.0, 10.0); }).find("positive"), std::string::npos);
  // A hand-built spec is checked too.
  ShapeSpec broken = default_shape("S4");
  broken.length_y = -3.0;
  EXPECT_THROW(perimeter(broken), Error);
  EXPECT_THROW(build_surface_disks(broken), Error);
  EXPECT_THROW(outline(default_shape("S1"), 0), Error);
  // Valid resizes keep the id and take the new extents.
  const ShapeSpec big = with_size(s2, 15.0, 12.0);
  EXPECT_EQ(big.id, "S2");
  EXPECT_DOUBLE_EQ(cross_section(big), 12.0);
  EXPECT_NO_THROW(with_size(default_shape("S7"), 12.0, 10.0));  // isosceles
}

TEST(SurfaceDisks, BadDiametersThrow) {
  const ShapeSpec s1 = default_shape("S1");
  EXPECT_THROW(build_surface_disks(s1, 0.0), Error);
  EXPECT_THROW(build_surface_disks(s1, -1.0), Error);
  EXPECT_THROW(build_surface_disks(s1, std::nan("")), Error);
  // ds/2 reaching the inradius (5 for S1, 5/sqrt(3) = 2.887 for S6) collapses the offset polygon.
  EXPECT_THROW(build_surface_disks(s1, 10.0), Error);
  EXPECT_NO_THROW(build_surface_disks(s1, 9.9));
  EXPECT_THROW(build_surface_disks(default_shape("S6"), 10.0 / kSqrt3), Error);
  EXPECT_NO_THROW(build_surface_disks(default_shape("S6"), 0.99 * 10.0 / kSqrt3));
  // S4's smallest radius of curvature is 5^2/10 = 2.5 at its front and rear: ds = 5 degenerates.
  const std::string message = error_message([] { build_surface_disks(default_shape("S4"), 5.0); });
  EXPECT_NE(message.find("too large"), std::string::npos) << message;
  EXPECT_NO_THROW(build_surface_disks(default_shape("S4"), 4.9));
  // S3 with ds = 9: the centre circle of radius 0.5 has length pi, room for round(0.35) = 0 disks.
  EXPECT_THROW(build_surface_disks(default_shape("S3"), 9.0), Error);
  EXPECT_THROW(build_surface_disks(default_shape("S3"), 10.0), Error);
}

}  // namespace

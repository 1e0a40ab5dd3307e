// Tests of the exact outlines (surface = "exact"): closest point, signed distance, normal and
// curvature against a brute-force dense sampling of the outline built here independently of the
// library (offset edge lines and circles around the inner corners; the ellipse by its
// parameterisation), for random points inside, outside, near corners, axes and the centre.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "body/exact_outline.hpp"
#include "body/shapes.hpp"
#include "core/error.hpp"

namespace {

using dragdem::Error;
using dragdem::Vec2;
using namespace dragdem::body;

constexpr double kPi = std::numbers::pi;
const std::vector<std::string> kIds = {"S1", "S2", "S3", "S4", "S5", "S6", "S7"};

double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }

// ---- the reference outline ----

// Nominal corners, counter-clockwise, written out from DESIGN section 6 (not from the library).
std::vector<Vec2> nominal_corners(const ShapeSpec& s) {
  const double hx = 0.5 * s.length_x, hy = 0.5 * s.length_y, h = s.length_x;
  if (s.kind != ShapeKind::Triangle) return {{hx, -hy}, {hx, hy}, {-hx, hy}, {-hx, -hy}};
  if (s.vertex_forward) return {{2 * h / 3, 0}, {-h / 3, hy}, {-h / 3, -hy}};
  return {{h / 3, -hy}, {h / 3, hy}, {-2 * h / 3, 0}};
}

// The polygon moved inward by r: each edge line shifted by r, corners where shifted lines meet.
std::vector<Vec2> inner_polygon(const std::vector<Vec2>& v, double r) {
  const std::size_t n = v.size();
  std::vector<Vec2> out;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 p0 = v[(i + n - 1) % n], p1 = v[i], p2 = v[(i + 1) % n];
    const Vec2 d0 = (1.0 / dragdem::norm(p1 - p0)) * (p1 - p0), d1 = (1.0 / dragdem::norm(p2 - p1)) * (p2 - p1);
    const Vec2 a = p0 + r * Vec2{-d0.y, d0.x}, b = p1 + r * Vec2{-d1.y, d1.x};  // points on the moved lines
    const double t = cross(b - a, d1) / cross(d0, d1);
    out.push_back(a + t * d0);
  }
  return out;
}

double segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double u = std::clamp(dot(p - a, ab) / dot(ab, ab), 0.0, 1.0);
  return dragdem::norm(p - (a + u * ab));
}

bool inside_polygon(const std::vector<Vec2>& v, Vec2 p) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (cross(v[(i + 1) % v.size()] - v[i], p - v[i]) < 0) return false;
  return true;
}

double polygon_distance(const std::vector<Vec2>& v, Vec2 p) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < v.size(); ++i) d = std::min(d, segment_distance(p, v[i], v[(i + 1) % v.size()]));
  return d;
}

struct Reference {
  std::vector<Vec2> pts;
  std::function<bool(Vec2)> inside;
};

// The rounded polygon as a closed polyline: around each inner corner the arc of radius rc from
// the previous edge's outward normal to the next one's, then the next edge moved out by rc.
Reference rounded_reference(const ShapeSpec& s, double rc, double h) {
  const auto inner = inner_polygon(nominal_corners(s), rc);
  const std::size_t n = inner.size();
  auto outward = [&](std::size_t i) {
    const Vec2 d = inner[(i + 1) % n] - inner[i];
    return (1.0 / dragdem::norm(d)) * Vec2{d.y, -d.x};
  };
  Reference ref;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 n0 = outward((i + n - 1) % n), n1 = outward(i);
    const double start = std::atan2(n0.y, n0.x), sweep = std::atan2(cross(n0, n1), dot(n0, n1));
    const int m = std::max(4, static_cast<int>(std::ceil(sweep * rc / h)));
    for (int k = 0; k < m; ++k) {
      const double t = start + sweep * k / m;
      ref.pts.push_back(inner[i] + rc * Vec2{std::cos(t), std::sin(t)});
    }
    const Vec2 a = inner[i] + rc * n1, b = inner[(i + 1) % n] + rc * n1;
    const int e = static_cast<int>(std::ceil(dragdem::norm(b - a) / h));
    for (int k = 0; k < e; ++k) ref.pts.push_back(a + (static_cast<double>(k) / e) * (b - a));
  }
  ref.inside = [inner, rc](Vec2 p) { return inside_polygon(inner, p) || polygon_distance(inner, p) < rc; };
  return ref;
}

Reference ellipse_reference(double a, double b, int n) {
  Reference ref;
  for (int k = 0; k < n; ++k) ref.pts.push_back({a * std::cos(2 * kPi * k / n), b * std::sin(2 * kPi * k / n)});
  ref.inside = [a, b](Vec2 p) { return (p.x / a) * (p.x / a) + (p.y / b) * (p.y / b) < 1; };
  return ref;
}

// Query points: uniform around the shape, clustered at corners and ellipse vertices, on the axes,
// and the centre.
std::vector<Vec2> query_points(const ShapeSpec& s, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  const double hx = 0.5 * s.length_x + 3, hy = 0.5 * s.length_y + 3;
  std::vector<Vec2> pts = {{0, 0}, {1e-12, 0}, {0, -1e-12}};
  for (int k = 0; k < 120; ++k) pts.push_back({hx * u(rng), hy * u(rng)});
  std::vector<Vec2> spots;
  if (s.kind == ShapeKind::Triangle || s.kind == ShapeKind::Square || s.kind == ShapeKind::Rectangle)
    spots = nominal_corners(s);
  else
    spots = {{0.5 * s.length_x, 0}, {-0.5 * s.length_x, 0}, {0, 0.5 * s.length_y}, {0, -0.5 * s.length_y}};
  for (const Vec2 c : spots)
    for (int k = 0; k < 25; ++k) pts.push_back(c + Vec2{0.3 * u(rng), 0.3 * u(rng)});
  for (int k = 0; k < 20; ++k) {
    pts.push_back({hx * u(rng), 0});
    pts.push_back({0, hy * u(rng)});
  }
  return pts;
}

void check_against(const ExactOutline& o, const Reference& ref, const std::vector<Vec2>& queries, double h,
                   const std::string& what) {
  for (const Vec2 p : queries) {
    // The distance to the reference polyline (segments, so no bias for points near the outline).
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < ref.pts.size(); ++k)
      best = std::min(best, segment_distance(p, ref.pts[k], ref.pts[(k + 1) % ref.pts.size()]));
    const double expected = ref.inside(p) ? -best : best;
    const OutlinePoint c = o.closest(p);
    SCOPED_TRACE(what + " at (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ")");
    ASSERT_NEAR(c.distance, expected, 1e-6);
    // The closest point lies on the reference outline, at the reported distance from p.
    double on = std::numeric_limits<double>::infinity();
    std::size_t at = 0;
    for (std::size_t k = 0; k < ref.pts.size(); ++k)
      if (dragdem::norm(c.point - ref.pts[k]) < on) { on = dragdem::norm(c.point - ref.pts[k]); at = k; }
    ASSERT_LT(on, h);
    ASSERT_NEAR(dragdem::norm(p - c.point), std::abs(c.distance), 1e-9);
    // The normal: unit, outward (p = point + distance * normal) and across the outline's tangent.
    ASSERT_NEAR(dragdem::norm(c.normal), 1.0, 1e-12);
    if (std::abs(c.distance) > 1e-6) {
      const Vec2 back = c.point + c.distance * c.normal;
      ASSERT_NEAR(back.x, p.x, 1e-9);
      ASSERT_NEAR(back.y, p.y, 1e-9);
    }
    const Vec2 t = ref.pts[(at + 1) % ref.pts.size()] - ref.pts[(at + ref.pts.size() - 1) % ref.pts.size()];
    if (dragdem::norm(t) < 3 * h) {
      ASSERT_LT(std::abs(dot(c.normal, t)) / dragdem::norm(t), 0.02);
    }
  }
}

TEST(ExactOutline, ClosestPointMatchesBruteForceForEveryShape) {
  std::mt19937_64 rng(16);
  for (const auto& id : kIds) {
    const ShapeSpec s = default_shape(id);
    const ExactOutline o = ExactOutline::of(s, 0.05);
    const bool curve = s.kind == ShapeKind::Disk || s.kind == ShapeKind::Ellipse;
    const double h = 4e-4;
    const Reference ref = curve ? ellipse_reference(0.5 * s.length_x, 0.5 * s.length_y, 200000)
                                : rounded_reference(s, 0.05, h);
    check_against(o, ref, query_points(s, rng), curve ? 2e-3 : 2 * h, id);
  }
}

TEST(ExactOutline, LargerCornerRadiusAlsoMatches) {
  std::mt19937_64 rng(7);
  for (const auto& id : {"S1", "S6", "S7"}) {
    const ShapeSpec s = default_shape(id);
    const Reference ref = rounded_reference(s, 1.2, 4e-4);
    check_against(ExactOutline::of(s, 1.2), ref, query_points(s, rng), 8e-4, id);
  }
}

TEST(ExactOutline, CurvatureRadius) {
  const ExactOutline sq = ExactOutline::of(default_shape("S1"), 0.05);
  EXPECT_TRUE(std::isinf(sq.closest({6, 0}).curvature_radius));
  EXPECT_EQ(sq.closest({6, 0}).feature, Feature::Edge);
  const OutlinePoint corner = sq.closest({6, 6});
  EXPECT_EQ(corner.feature, Feature::Corner);
  EXPECT_DOUBLE_EQ(corner.curvature_radius, 0.05);
  EXPECT_NEAR(corner.point.x, 4.95 + 0.05 / std::sqrt(2.0), 1e-12);
  // The ellipse: a b / speed^3 ... written as (a^2 sin^2 t + b^2 cos^2 t)^(3/2) / (a b).
  const double a = 10, b = 5;
  const ExactOutline e = ExactOutline::of(default_shape("S4"));
  for (double t : {0.0, 0.3, 1.0, kPi / 2, 2.5, 4.0}) {
    const Vec2 on{a * std::cos(t), b * std::sin(t)};
    const Vec2 n{b * std::cos(t), a * std::sin(t)};
    const Vec2 p = on + (0.2 / dragdem::norm(n)) * n;
    const double expected = std::pow(a * a * std::sin(t) * std::sin(t) + b * b * std::cos(t) * std::cos(t), 1.5) / (a * b);
    EXPECT_NEAR(e.closest(p).curvature_radius, expected, 1e-9 * expected) << t;
  }
  EXPECT_NEAR(ExactOutline::of(default_shape("S3")).closest({7, 1}).curvature_radius, 5.0, 1e-12);
}

TEST(ExactOutline, RoundedSquareKeepsItsExtents) {
  const Box2 b = ExactOutline::of(default_shape("S1"), 0.3).bounds();
  EXPECT_DOUBLE_EQ(b.xmax, 5.0);
  EXPECT_DOUBLE_EQ(b.ymin, -5.0);
  EXPECT_NEAR(ExactOutline::of(default_shape("S1"), 0.3).signed_distance({5.2, 1}), 0.2, 1e-12);
}

TEST(ExactOutline, MeanCurvatureRampsOntoTheCorner) {
  const double rc = 0.05;
  const ExactOutline sq = ExactOutline::of(default_shape("S1"), rc);
  EXPECT_DOUBLE_EQ(sq.mean_curvature(sq.closest({6, 0}), 0.01), 0.0);
  EXPECT_NEAR(sq.mean_curvature(sq.closest({6, 6}), 0.01), 1.0 / rc, 1e-9);
  // Sliding along the top edge onto the corner: the mean curvature changes continuously.
  double last = 0;
  for (int k = 0; k <= 2000; ++k) {
    const double x = 4.8 + 0.0002 * k;
    const double m = sq.mean_curvature(sq.closest({x, 5.4}), 0.01);
    EXPECT_LE(std::abs(m - last), 0.0002 / (2 * 0.01 * rc) * 1.01 + 1e-9) << x;
    last = m;
  }
}

TEST(ExactOutline, SamplesLieOnTheOutlineCounterClockwise) {
  for (const auto& id : kIds) {
    const ExactOutline o = ExactOutline::of(default_shape(id), 0.3);
    const auto pts = o.sample(20);
    ASSERT_GT(pts.size(), 100u) << id;
    double area2 = 0, length = 0;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const Vec2 a = pts[k], b = pts[(k + 1) % pts.size()];
      EXPECT_NEAR(o.signed_distance(a), 0.0, 1e-12) << id << " point " << k;
      area2 += cross(a, b);
      length += dragdem::norm(b - a);
    }
    EXPECT_GT(area2, 0.0) << id;
    EXPECT_NEAR(length, o.perimeter(), 1e-3 * o.perimeter()) << id;
  }
}

// ---- invalid geometry ----

void expect_error(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one mentioning '" << needle << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(ExactOutline, InvalidGeometryGivesClearErrors) {
  const std::string key = "intruder.corner_radius";
  expect_error([&] { (void)ExactOutline::of(default_shape("S1"), 5.0); }, key + " = 5 is too large");
  expect_error([&] { (void)ExactOutline::of(default_shape("S6"), 2.9); }, "inradius");
  expect_error([&] { (void)ExactOutline::of(default_shape("S1"), 0.0); }, key + " = 0");
  expect_error([&] { (void)ExactOutline::of(default_shape("S2"), -0.1); }, "positive");
  expect_error([&] { (void)ExactOutline::of(default_shape("S1"), std::nan("")); }, "positive finite");
  // A non-convex (arrow) outline, a clockwise one and a degenerate one.
  expect_error([&] { (void)ExactOutline::polygon({{0, 0}, {4, 0}, {1, 1}, {4, 2}, {0, 2}}, 0.05, "body"); },
               "not convex");
  expect_error([&] { (void)ExactOutline::polygon({{0, 0}, {0, 2}, {2, 2}, {2, 0}}, 0.05, "body"); }, "not convex");
  expect_error([&] { (void)ExactOutline::polygon({{0, 0}, {1, 0}}, 0.05, "body"); }, "at least 3");
  // Zero or negative sizes.
  ShapeSpec bad = default_shape("S4");
  bad.length_x = 0;
  expect_error([&] { (void)ExactOutline::of(bad); }, "positive");
  bad = default_shape("S6");
  bad.length_y = -10;
  expect_error([&] { (void)ExactOutline::of(bad); }, "positive");
  expect_error([&] { (void)ExactOutline::ellipse(-1, 2, "intruder.size"); }, "intruder.size");
  // A corner radius that fits the square but not a thin rectangle.
  EXPECT_NO_THROW((void)ExactOutline::of(default_shape("S1"), 4.0));
  expect_error([&] { (void)ExactOutline::of(with_size(default_shape("S2"), 20, 2), 1.5); }, "too large");
}

}  // namespace

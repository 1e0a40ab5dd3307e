// The `particles` surface mode: the intruder's outline covered by equal disks (DESIGN section 6).
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "body/geometry.hpp"
#include "body/shapes.hpp"
#include "core/error.hpp"

namespace dragdem::body {
namespace {

// Segments needed so that no gap between neighbouring disks exceeds ds. The tolerance keeps an
// edge of exactly 9 ds (the square's) at 9 segments despite rounding in its length.
int segments_for(double length, double ds) {
  return std::max(1, static_cast<int>(std::ceil(length / ds - 1e-9)));
}

// Polygons: disks on the corners of the inward-offset polygon, each edge cut evenly.
std::vector<Vec2> polygon_centres(const ShapeSpec& s, double ds) {
  const double r = 0.5 * ds;
  const double limit = geom::inradius(s);
  if (r >= limit * (1.0 - 1e-12)) {
    throw Error(fmt::format("surface disks of {}: ds = {} is too large; ds/2 must be below the "
                            "inradius {} of the outline", s.id, ds, limit));
  }
  const std::vector<Vec2> inner = geom::offset_inward(geom::corners(s), r);
  std::vector<Vec2> centres;
  for (std::size_t i = 0; i < inner.size(); ++i) {
    const Vec2 a = inner[i];
    const Vec2 b = inner[(i + 1) % inner.size()];
    const int n = segments_for(norm(b - a), ds);
    // The corner a, then the interior points; b is the next edge's corner, so no duplicate.
    for (int j = 0; j < n; ++j) centres.push_back(a + (static_cast<double>(j) / n) * (b - a));
  }
  return centres;
}

// Disk and ellipses: round(L/ds) disks evenly spaced by arc length on the inward parallel curve,
// the first at the front (t = 0). Spacing by arc length, not by angle, keeps the gaps equal on
// an elongated ellipse; starting at t = 0 makes the set mirror-symmetric about the x axis, so the
// representation itself adds no lift.
std::vector<Vec2> curve_centres(const ShapeSpec& s, double ds) {
  const double r = 0.5 * ds;
  const geom::Ellipse e = geom::ellipse_of(s);
  const double limit = geom::min_curvature_radius(e);
  if (r >= limit * (1.0 - 1e-12)) {
    throw Error(fmt::format("surface disks of {}: ds = {} is too large; ds/2 must be below the "
                            "minimum radius of curvature {} of the outline", s.id, ds, limit));
  }
  const geom::ParallelCurve curve(e, r);
  const double length = curve.length();
  const long count = std::lround(length / ds);
  if (count < 3) {
    throw Error(fmt::format("surface disks of {}: ds = {} is too large; the offset outline of "
                            "length {} would carry only {} disks", s.id, ds, length, count));
  }
  std::vector<Vec2> centres;
  centres.reserve(static_cast<std::size_t>(count));
  for (long k = 0; k < count; ++k) {
    const double arc = length * static_cast<double>(k) / static_cast<double>(count);
    centres.push_back(curve.point(curve.param_at_arc(arc)));
  }
  return centres;
}

}  // namespace

SurfaceDisks build_surface_disks(const ShapeSpec& s, double ds) {
  validate(s);
  if (!std::isfinite(ds) || ds <= 0.0) {
    throw Error(fmt::format("surface disks of {}: the disk diameter ds must be positive and "
                            "finite, got {}", s.id, ds));
  }
  // Past a million disks the intruder would outweigh any bed (and the counts
  // below would overflow long before ds reaches 1e-30).
  constexpr double kMaxDisks = 1e6;
  if (perimeter(s) / ds > kMaxDisks) {
    throw Error(fmt::format("surface disks of {}: ds = {} would put {:.3g} disks on an outline of length {:.6g}, more "
                            "than the {:.0e} allowed; use a larger intruder.surface_diameter",
                            s.id, ds, perimeter(s) / ds, perimeter(s), kMaxDisks));
  }
  SurfaceDisks disks;
  disks.diameter = ds;
  disks.centres = geom::is_polygon(s.kind) ? polygon_centres(s, ds) : curve_centres(s, ds);
  return disks;
}

Box2 envelope(const SurfaceDisks& disks) {
  if (disks.centres.empty()) throw Error("envelope: the set of surface disks is empty");
  const double r = 0.5 * disks.diameter;
  Box2 box{disks.centres[0].x, disks.centres[0].x, disks.centres[0].y, disks.centres[0].y};
  for (const Vec2 c : disks.centres) {
    box.xmin = std::min(box.xmin, c.x);
    box.xmax = std::max(box.xmax, c.x);
    box.ymin = std::min(box.ymin, c.y);
    box.ymax = std::max(box.ymax, c.y);
  }
  return {box.xmin - r, box.xmax + r, box.ymin - r, box.ymax + r};
}

}  // namespace dragdem::body

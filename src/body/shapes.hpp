#pragma once
// The intruder's shape: the seven nominal outlines of the paper (DESIGN section 6), their
// geometry (perimeter, area, outline, inside test) and the surface disks that represent the
// intruder in the `particles` surface mode.
//
// Frame: every outline is centred on its own area centroid, the intruder moves along +x, and
// y is up. Angles and "front" refer to +x. All lengths are in grain diameters d.
#include <string>
#include <vector>

#include "core/vec2.hpp"

namespace dragdem::body {

enum class ShapeKind { Square, Rectangle, Disk, Ellipse, Triangle };

// Lower-case name of a kind ("square", "rectangle", "disk", "ellipse", "triangle").
std::string kind_name(ShapeKind kind);

// What touches the grains: the intruder's surface disks (the paper's LAMMPS set-up) or its
// exact outline (body/exact_outline.hpp).
enum class SurfaceKind { Particles, Exact };

// "particles" or "exact", as in the configuration (intruder.surface) and a bed's metadata.
std::string surface_name(SurfaceKind s);
// The kind of a name; throws dragdem::Error naming `where` and the valid names otherwise.
SurfaceKind surface_from_name(const std::string& name, const std::string& where);

// A nominal outline, centred on its area centroid, moving along +x.
//   Square, Rectangle: axis-aligned, length_x by length_y (a square needs equal extents).
//   Disk: diameter length_x == length_y.
//   Ellipse: semi-axes length_x/2 along x and length_y/2 along y.
//   Triangle: isosceles, with a flat face of length length_y perpendicular to x and the apex at
//     distance length_x (the height) from it, on the x axis. Equilateral when
//     length_x == length_y * sqrt(3)/2. The centroid lies at 1/3 of the height from the face.
struct ShapeSpec {
  std::string id;               // "S1".."S7" or "custom"
  ShapeKind kind = ShapeKind::Square;
  double length_x = 10.0;       // extent along x of the nominal outline
  double length_y = 10.0;       // extent along y (the cross-section facing the flow)
  bool vertex_forward = false;  // triangles only: true = S7 (apex points +x),
                                // false = S6 (flat face forward, apex points -x)
};

// The paper's shapes with their default sizes: S1 square 10x10, S2 rectangle 20x10, S3 disk of
// diameter 10, S4 ellipse 20x10, S5 ellipse 6.7x10, S6/S7 equilateral triangles of side 10
// (flat face forward / apex forward). Case-insensitive; an unknown id throws dragdem::Error
// listing the valid ids.
ShapeSpec default_shape(const std::string& id);

// A shape built from scratch (id "custom"), validated like with_size.
ShapeSpec custom_shape(ShapeKind kind, double length_x, double length_y,
                       bool vertex_forward = false);

// `s` resized to length_x by length_y; keeps the id, so a resized S4 still reports as S4.
// Throws dragdem::Error unless both extents are positive and finite, and equal for a square
// or a disk. Triangles accept any isosceles shape given by the two extents.
ShapeSpec with_size(ShapeSpec s, double length_x, double length_y);

// Throws dragdem::Error if `s` breaks the rules that with_size enforces (for hand-built specs).
// Every function below validates its ShapeSpec this way.
void validate(const ShapeSpec& s);

// Nominal perimeter S (ellipses by numerical integration, accurate to rounding error).
double perimeter(const ShapeSpec& s);

// Nominal extent in y, l_cs: the cross-section facing the flow.
double cross_section(const ShapeSpec& s);

// Nominal area.
double area(const ShapeSpec& s);

// Closed polyline of the nominal outline for drawing: counter-clockwise, the last point repeats
// the first, at least points_per_unit_length points per unit of perimeter (polygons keep their
// exact corners). Throws dragdem::Error if points_per_unit_length < 1.
std::vector<Vec2> outline(const ShapeSpec& s, int points_per_unit_length = 8);

// Signed distance from p (relative to the centroid) to the nominal outline: negative inside,
// zero on it, positive outside. Exact for every kind (ellipses by a robust root search).
double signed_distance(const ShapeSpec& s, Vec2 p);

// Whether p (relative to the centroid) lies within the nominal outline grown by `margin`, i.e.
// signed_distance(s, p) <= margin. The grown outline has rounded corners, as the set a grain
// centre must avoid. A negative margin shrinks the outline instead.
bool inside(const ShapeSpec& s, Vec2 p, double margin = 0.0);

// The intruder as a rigid set of equal disks (the `particles` surface mode); centres relative
// to the centroid, ordered counter-clockwise along the outline.
struct SurfaceDisks {
  std::vector<Vec2> centres;
  double diameter = 0.0;
};

// Disks of diameter ds whose centres lie on the nominal outline offset inward by ds/2, so the
// disks' envelope touches the nominal edges.
//   Polygons: one disk on each corner of the inward-offset polygon and each of its edges cut
//     into ceil(L_edge/ds) equal segments (neighbours touch or overlap, leaving no gap). The
//     first disk sits on the foremost corner (the lower one if two are level).
//   Disk, ellipses: round(L/ds) disks evenly spaced by arc length along the inward parallel
//     curve (length L = S - pi*ds), the first at the front (+x). The set is mirror-symmetric
//     about the x axis; a disk sits on the rear and top/bottom extremes only when the count
//     allows it (even, multiple of 4), otherwise the envelope falls slightly short there.
// Throws dragdem::Error if ds is not positive and finite, or too large for the shape (ds/2 not
// below the polygon's inradius or the ellipse's minimum radius of curvature; fewer than 3 disks).
SurfaceDisks build_surface_disks(const ShapeSpec& s, double ds = 1.0);

struct Box2 {
  double xmin, xmax, ymin, ymax;
};

// Bounding box of the disks themselves (centres +- diameter/2). Throws on an empty set.
Box2 envelope(const SurfaceDisks& disks);

}  // namespace dragdem::body

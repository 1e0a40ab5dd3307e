#pragma once
// VTK XML files for ParaView: UnstructuredGrid pieces (.vtu) and the
// collection (.pvd) that gives ParaView their times. Written by the project
// (the format is small; libvtk would bring some 200 packages) in ASCII, so
// any reader (ParaView, VisIt, meshio) opens them. .vtu, not PolyData .vtp,
// because that is what Debian's meshio, the independent reader of the tests,
// reads.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace dragdem::io {

// One data array: `components` values per point (or per cell), Float64 or
// Int64 (integers held in doubles, exact up to 2^53).
struct VtkArray {
  enum class Type { Float64, Int64 };
  std::string name;
  Type type = Type::Float64;
  int components = 1;
  std::vector<double> values;
};

// Cells of one kind: vertices (1 point each), lines (2) or one poly line.
enum class VtkCell : std::uint8_t { Vertex = 1, Line = 3, PolyLine = 4 };

struct VtuGrid {
  std::vector<double> points;                 // x, y, z per point
  std::vector<std::vector<std::int64_t>> cells;  // point indices of each cell
  std::vector<VtkCell> cell_types;             // one per cell
  std::vector<VtkArray> point_data, cell_data;
};

std::string vtu_text(const VtuGrid& g);

// A regular 2D grid (ImageData, .vti): nx x ny points from `origin`, `spacing`
// apart; point k = j * nx + i. ParaView opens it as an image.
struct VtiImage {
  double origin_x = 0, origin_y = 0, spacing = 1;
  int nx = 0, ny = 0;
  std::vector<VtkArray> point_data;
};

std::string vti_text(const VtiImage& g);

struct PvdEntry {
  double time = 0;
  int part = 0;
  std::string file;  // relative to the .pvd
};
std::string pvd_text(const std::vector<PvdEntry>& entries);

}  // namespace dragdem::io

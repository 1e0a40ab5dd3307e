#include "io/vtk.hpp"

#include <fmt/format.h>

#include <cstddef>

#include "core/error.hpp"

namespace dragdem::io {
namespace {

void append_values(std::string& s, const VtkArray& a) {
  for (std::size_t k = 0; k < a.values.size(); ++k) {
    if (a.type == VtkArray::Type::Int64)
      fmt::format_to(std::back_inserter(s), "{}", static_cast<std::int64_t>(a.values[k]));
    else
      fmt::format_to(std::back_inserter(s), "{}", a.values[k]);  // shortest form that reads back exactly
    s += (k + 1) % 12 == 0 ? '\n' : ' ';
  }
}

void append_array(std::string& s, const VtkArray& a, std::size_t count) {
  if (a.values.size() != count * static_cast<std::size_t>(a.components))
    throw Error(fmt::format("VTK array '{}': {} values for {} entries of {} components", a.name, a.values.size(),
                            count, a.components));
  fmt::format_to(std::back_inserter(s), "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" "
                 "format=\"ascii\">\n",
                 a.type == VtkArray::Type::Int64 ? "Int64" : "Float64", a.name, a.components);
  append_values(s, a);
  s += "\n        </DataArray>\n";
}

void append_cells(std::string& s, const VtuGrid& g) {
  VtkArray conn{"connectivity", VtkArray::Type::Int64, 1, {}}, offsets{"offsets", VtkArray::Type::Int64, 1, {}},
      types{"types", VtkArray::Type::Int64, 1, {}};
  std::int64_t end = 0;
  for (std::size_t c = 0; c < g.cells.size(); ++c) {
    for (auto p : g.cells[c]) conn.values.push_back(static_cast<double>(p));
    end += static_cast<std::int64_t>(g.cells[c].size());
    offsets.values.push_back(static_cast<double>(end));
    types.values.push_back(static_cast<double>(g.cell_types[c]));
  }
  s += "      <Cells>\n";
  append_array(s, conn, conn.values.size());
  append_array(s, offsets, g.cells.size());
  append_array(s, types, g.cells.size());
  s += "      </Cells>\n";
}

}  // namespace

std::string vtu_text(const VtuGrid& g) {
  if (g.points.size() % 3 != 0 || g.cells.size() != g.cell_types.size())
    throw Error("VTK grid: points must be x, y, z triples and every cell needs a type");
  const std::size_t npoints = g.points.size() / 3;
  std::string s = "<?xml version=\"1.0\"?>\n"
                  "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
                  "header_type=\"UInt64\">\n  <UnstructuredGrid>\n";
  fmt::format_to(std::back_inserter(s), "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", npoints,
                 g.cells.size());
  s += "      <Points>\n";
  append_array(s, {"Points", VtkArray::Type::Float64, 3, g.points}, npoints);
  s += "      </Points>\n";
  append_cells(s, g);
  s += "      <PointData>\n";
  for (const auto& a : g.point_data) append_array(s, a, npoints);
  s += "      </PointData>\n      <CellData>\n";
  for (const auto& a : g.cell_data) append_array(s, a, g.cells.size());
  s += "      </CellData>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  return s;
}

std::string vti_text(const VtiImage& g) {
  if (g.nx < 1 || g.ny < 1 || !(g.spacing > 0)) throw Error("VTK image: needs at least one point and a positive spacing");
  const auto npoints = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny);
  std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" "
                  "header_type=\"UInt64\">\n";
  fmt::format_to(std::back_inserter(s),
                 "  <ImageData WholeExtent=\"0 {} 0 {} 0 0\" Origin=\"{} {} 0\" Spacing=\"{} {} 1\">\n"
                 "    <Piece Extent=\"0 {} 0 {} 0 0\">\n      <PointData>\n",
                 g.nx - 1, g.ny - 1, g.origin_x, g.origin_y, g.spacing, g.spacing, g.nx - 1, g.ny - 1);
  for (const auto& a : g.point_data) append_array(s, a, npoints);
  s += "      </PointData>\n      <CellData>\n      </CellData>\n    </Piece>\n  </ImageData>\n</VTKFile>\n";
  return s;
}

std::string pvd_text(const std::vector<PvdEntry>& entries) {
  std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  for (const auto& e : entries)
    fmt::format_to(std::back_inserter(s), "    <DataSet timestep=\"{}\" part=\"{}\" file=\"{}\"/>\n", e.time, e.part,
                   e.file);
  s += "  </Collection>\n</VTKFile>\n";
  return s;
}

}  // namespace dragdem::io

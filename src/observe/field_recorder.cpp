#include "observe/field_recorder.hpp"

#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "fmt/format.h"
#include "io/atomic_file.hpp"
#include "io/vtk.hpp"

namespace dragdem::observe {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double*> members(CgFields& f) {
  std::vector<double*> out;
  for (const auto* v : field_values(f)) out.push_back(const_cast<double*>(v->data()));
  return out;
}

}  // namespace

void FieldRecorder::add(std::int64_t sample, const Particles& ps, const std::vector<ContactForce>& contacts,
                        Vec2 centre, double box_width) {
  if (!due(sample)) return;
  const auto b = static_cast<std::size_t>(sample / block_samples);
  while (blocks.size() <= b) blocks.emplace_back(grid.points());
  cg_accumulate(grid, ps, contacts, centre, box_width, blocks[b]);
}

nlohmann::json FieldRecorder::state() const {
  nlohmann::json bs = nlohmann::json::array();
  for (const auto& b : blocks) bs.push_back({{"samples", b.samples}, {"values", b.values}});
  return {{"every", every}, {"block_samples", block_samples}, {"points", grid.points()}, {"blocks", bs}};
}

void FieldRecorder::restore(const nlohmann::json& j) {
  every = j.at("every");
  block_samples = j.at("block_samples");
  if (j.at("points").get<std::size_t>() != grid.points())
    throw Error("the checkpoint's fields were taken on another grid than its configuration's [fields]");
  blocks.clear();
  for (const auto& b : j.at("blocks")) {
    CgSums s;
    s.samples = b.at("samples");
    s.values = b.at("values").get<std::vector<double>>();
    if (s.values.size() != static_cast<std::size_t>(kCgChannels) * grid.points())
      throw Error("the checkpoint's field blocks do not match its grid");
    blocks.push_back(std::move(s));
  }
}

FieldsResult steady_fields(const FieldRecorder& r, std::int64_t first_sample, double body_vx) {
  const std::size_t n = r.grid.points();
  CgSums total(n);
  std::vector<CgFields> per_block;
  for (std::size_t b = 0; b < r.blocks.size(); ++b) {
    // A block belongs to the steady state when most of it does (its midpoint): blocks are
    // coarser than the profile's chunks, and a window opening inside the last one must not leave none.
    if ((2 * static_cast<std::int64_t>(b) + 1) * r.block_samples < 2 * first_sample || r.blocks[b].samples == 0) continue;
    for (std::size_t k = 0; k < total.values.size(); ++k) total.values[k] += r.blocks[b].values[k];
    total.samples += r.blocks[b].samples;
    per_block.push_back(cg_fields(r.blocks[b], n, body_vx));
  }
  FieldsResult out{cg_fields(total, n, body_vx), cg_fields(CgSums(n), n, body_vx), total.samples,
                   static_cast<int>(per_block.size())};
  if (per_block.size() < 2) return out;  // no scatter to take: the errors stay NaN
  const auto m = members(out.mean), e = members(out.error);
  std::vector<std::vector<double*>> pb;
  for (auto& f : per_block) pb.push_back(members(f));
  const double nb = static_cast<double>(per_block.size());
  for (std::size_t q = 0; q < m.size(); ++q)
    for (std::size_t k = 0; k < n; ++k) {
      double s2 = 0;
      for (const auto& b : pb) s2 += (b[q][k] - m[q][k]) * (b[q][k] - m[q][k]);
      e[q][k] = std::sqrt(s2 / (nb - 1) / nb);
    }
  return out;
}

void write_fields(const std::filesystem::path& dir, const FieldRecorder& r, const FieldsResult& f) {
  const auto& names = cg_field_names();
  const auto mean = field_values(f.mean), err = field_values(f.error);
  std::string csv = "x,y";
  for (const auto& nm : names) csv += fmt::format(",{},{}_err", nm, nm);
  csv += "\n";
  for (std::size_t k = 0; k < r.grid.points(); ++k) {
    const Vec2 p = r.grid.point(k);
    csv += fmt::format("{:.6g},{:.6g}", p.x, p.y);
    for (std::size_t q = 0; q < names.size(); ++q) csv += fmt::format(",{:.8g},{:.3g}", (*mean[q])[k], (*err[q])[k]);
    csv += "\n";
  }
  io::write_file_atomically(dir / "fields.csv", csv);
  io::VtiImage img{r.grid.x_min, r.grid.y_min, r.grid.spacing, r.grid.nx(), r.grid.ny(), {}};
  for (std::size_t q = 0; q < names.size(); ++q) {
    img.point_data.push_back({names[q], io::VtkArray::Type::Float64, 1, *mean[q]});
    img.point_data.push_back({names[q] + "_err", io::VtkArray::Type::Float64, 1, *err[q]});
  }
  io::write_file_atomically(dir / "fields.vti", io::vti_text(img));
}

}  // namespace dragdem::observe

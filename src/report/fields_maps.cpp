#include "report/fields_maps.hpp"

#include <cmath>
#include <string>

#include "config/config.hpp"
#include "core/error.hpp"
#include "fmt/format.h"
#include "io/atomic_file.hpp"
#include "io/table.hpp"
#include "nlohmann/json.hpp"
#include "report/python_tool.hpp"
#include "run/bed.hpp"

namespace dragdem::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// summary.json's fields entry, or an Error that says what the run lacks.
json fields_entry(const fs::path& run_dir) {
  const fs::path file = run_dir / "summary.json";
  if (!fs::is_regular_file(file))
    throw Error(fmt::format("{}: no such file: '{}' is not a finished run directory", file.string(), run_dir.string()));
  json s;
  try {
    s = json::parse(io::read_file(file));
  } catch (const json::exception& e) {
    throw Error(fmt::format("{}: not valid JSON ({})", file.string(), e.what()));
  }
  if (!s.contains("fields") || !s["fields"].is_object())
    throw Error(fmt::format("{}: the run has no coarse-grained fields (its configuration needs [fields] every > 0)",
                            file.string()));
  return s["fields"];
}

observe::CgGrid grid_of(const json& f, const fs::path& run_dir) {
  try {
    const json& g = f.at("grid");
    observe::CgGrid grid;
    grid.x_min = g.at("x_min"), grid.x_max = g.at("x_max"), grid.y_min = g.at("y_min"), grid.y_max = g.at("y_max");
    grid.spacing = g.at("spacing");
    grid.kernel = f.at("kernel") == "lucy" ? observe::CgKernel::Lucy : observe::CgKernel::Gaussian;
    grid.width = f.at("width");
    return grid;
  } catch (const json::exception& e) {
    throw Error(fmt::format("{}: its fields entry has no usable grid ({})", (run_dir / "summary.json").string(),
                            e.what()));
  }
}

// The run directory's own name, also when it was given with a trailing slash.
std::string name_of(const fs::path& run) {
  const fs::path p = run.lexically_normal();
  return p.has_filename() ? p.filename().string() : p.parent_path().filename().string();
}

std::string cell(double v) { return std::isfinite(v) ? fmt::format("{:.10g}", v) : "nan"; }

}  // namespace

observe::VoidMeasure run_void(const fs::path& run_dir, double share) {
  const json f = fields_entry(run_dir);
  const observe::CgGrid grid = grid_of(f, run_dir);
  const io::Table t = io::read_table(run_dir / "fields.csv");
  const auto& packing = t.column("packing");
  if (packing.size() != grid.points())
    throw Error(fmt::format("{}: {} rows, but the grid of summary.json has {} x {} points",
                            (run_dir / "fields.csv").string(), packing.size(), grid.nx(), grid.ny()));
  const auto shape = run::shape_of(config::load_config(run_dir / "config.toml"));
  return observe::measure_void(grid, packing, shape, share);
}

std::vector<fs::path> fields_maps(const FieldsMapsRequest& req) {
  if (req.runs.empty()) throw Error("dragdem fields: no run directory given");
  std::string csv = "run,shape,mu,velocity,depth,share,bulk_packing,threshold,points,area,top,bottom,length\n";
  for (const auto& run : req.runs) {
    const auto m = run_void(run, req.share);
    const auto c = config::load_config(run / "config.toml");
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", name_of(run),
                       c.intruder.shape, cell(c.material.contact.mu), cell(c.intruder.velocity),
                       cell(c.intruder.depth), cell(m.share), cell(m.bulk_packing), cell(m.threshold), m.points,
                       cell(m.area), cell(m.top), cell(m.bottom), cell(m.length));
  }
  fs::create_directories(req.out);
  std::vector<fs::path> written{req.out / "void.csv"};
  io::write_file_atomically(written.front(), csv);
  if (!req.maps) return written;
  const std::string python = find_python("dragdem fields");
  std::string cmd = fmt::format("MPLBACKEND=Agg {} {} -o {}", shell_quote(python),
                                shell_quote(find_tool("dragdem fields", "fields-map").string()),
                                shell_quote(req.out.string()));
  for (const auto& run : req.runs) {
    cmd += ' ';
    cmd += shell_quote(run.string());
  }
  if (const int rc = run_shell(cmd); rc != 0)
    throw Error(fmt::format("dragdem fields: the map script failed (exit {}); its messages are above. Command: {}", rc,
                            cmd));
  for (const auto& run : req.runs) {
    const std::string name = name_of(run);
    for (const char* ext : {".png", ".pdf"}) written.push_back(req.out / (name + ext));
  }
  return written;
}

}  // namespace dragdem::report

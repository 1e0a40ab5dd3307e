#include "run/frames.hpp"

#include <fmt/format.h>

#include "body/shapes.hpp"
#include "io/atomic_file.hpp"
#include "io/vtk.hpp"
#include "observe/contact_forces.hpp"
#include "run/engine_setup.hpp"

namespace dragdem::run {
namespace fs = std::filesystem;
using io::VtkArray;

namespace {

io::VtuGrid disks_grid(const Particles& ps) {
  io::VtuGrid g;
  VtkArray id{"id", VtkArray::Type::Int64, 1, {}}, role{"role", VtkArray::Type::Int64, 1, {}},
      radius{"radius", VtkArray::Type::Float64, 1, {}}, mass{"mass", VtkArray::Type::Float64, 1, {}},
      vel{"velocity", VtkArray::Type::Float64, 3, {}},
      spin{"spin", VtkArray::Type::Float64, 1, {}}, force{"force", VtkArray::Type::Float64, 3, {}};
  for (std::size_t i = 0; i < ps.size(); ++i) {
    g.points.insert(g.points.end(), {ps.x[i], ps.y[i], 0.0});
    g.cells.push_back({static_cast<std::int64_t>(i)});
    g.cell_types.push_back(io::VtkCell::Vertex);
    id.values.push_back(ps.id[i]);
    role.values.push_back(static_cast<double>(ps.role[i]));
    radius.values.push_back(ps.radius[i]);
    mass.values.push_back(ps.mass[i]);
    vel.values.insert(vel.values.end(), {ps.vx[i], ps.vy[i], 0.0});
    spin.values.push_back(ps.omega[i]);
    force.values.insert(force.values.end(), {ps.fx[i], ps.fy[i], 0.0});
  }
  g.point_data = {id, role, radius, mass, vel, spin, force};
  return g;
}

io::VtuGrid contacts_grid(const std::vector<observe::ContactForce>& cs) {
  io::VtuGrid g;
  VtkArray id_i{"id_i", VtkArray::Type::Int64, 1, {}}, id_j{"id_j", VtkArray::Type::Int64, 1, {}},
      fn{"normal_force", VtkArray::Type::Float64, 1, {}}, ft{"tangential_force", VtkArray::Type::Float64, 1, {}},
      overlap{"overlap", VtkArray::Type::Float64, 1, {}}, force{"force_on_i", VtkArray::Type::Float64, 3, {}},
      point{"contact_point", VtkArray::Type::Float64, 3, {}};
  for (const auto& c : cs) {
    const auto first = static_cast<std::int64_t>(g.points.size() / 3);
    g.points.insert(g.points.end(), {c.xi, c.yi, 0.0, c.xj, c.yj, 0.0});
    g.cells.push_back({first, first + 1});
    g.cell_types.push_back(io::VtkCell::Line);
    id_i.values.push_back(c.id_i);
    id_j.values.push_back(c.id_j);
    fn.values.push_back(c.fn);
    ft.values.push_back(c.ft);
    overlap.values.push_back(c.overlap);
    force.values.insert(force.values.end(), {c.fx, c.fy, 0.0});
    point.values.insert(point.values.end(), {c.px, c.py, 0.0});
  }
  g.cell_data = {id_i, id_j, fn, ft, overlap, force, point};
  return g;
}

io::VtuGrid outline_grid(const observe::IntruderProbe& probe, const engine::Engine& e) {
  io::VtuGrid g;
  const Vec2 c = probe.centre(e);
  std::vector<std::int64_t> line;
  for (const Vec2 p : body::outline(probe.intruder().shape)) {
    line.push_back(static_cast<std::int64_t>(g.points.size() / 3));
    g.points.insert(g.points.end(), {c.x + p.x, c.y + p.y, 0.0});
  }
  line.push_back(0);  // closed
  g.cells.push_back(line);
  g.cell_types.push_back(io::VtkCell::PolyLine);
  return g;
}

std::string frame_name(const char* part, std::size_t n) { return fmt::format("vtk/{}_{:06d}.vtu", part, n); }

}  // namespace

VtkFrames::VtkFrames(fs::path run_dir, std::int64_t every, double dt, std::size_t frames_before)
    : dir_(std::move(run_dir)), every_(every), dt_(dt), frames_(frames_before) {
  io::make_output_subdirectory(dir_ / "vtk");  // a link planted there is replaced, not written through
}

void VtkFrames::write(const engine::Engine& e, const observe::IntruderProbe& probe) {
  ++frames_;
  io::write_file_atomically(dir_ / frame_name("grains", frames_), io::vtu_text(disks_grid(e.particles())));
  io::write_file_atomically(dir_ / frame_name("contacts", frames_),
                            io::vtu_text(contacts_grid(observe::contact_forces(e))));
  io::write_file_atomically(dir_ / frame_name("outline", frames_), io::vtu_text(outline_grid(probe, e)));
  // The collection lists every frame so far, at its time since the drag started.
  std::vector<io::PvdEntry> entries;
  for (std::size_t n = 1; n <= frames_; ++n) {
    const double t = static_cast<double>(static_cast<std::int64_t>(n) * every_) * dt_;
    int part = 0;
    for (const char* name : {"grains", "contacts", "outline"}) entries.push_back({t, part++, frame_name(name, n)});
  }
  io::write_file_atomically(dir_ / "frames.pvd", io::pvd_text(entries));
}

ContactsDump::ContactsDump(fs::path file) : out_(std::move(file), io::OutputFile::Compression::none) {}

void ContactsDump::write_raw(std::string_view text, std::size_t frames) {
  out_.write(text);
  frames_ += frames;
}

void ContactsDump::write(const engine::Engine& e) {
  const auto cs = observe::contact_forces(e);
  std::string s = fmt::format(
      "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ENTRIES\n{}\nITEM: BOX BOUNDS pp ff pp\n0 {}\n0 {}\n-0.5 0.5\n"
      "ITEM: ENTRIES id1 id2 px py fn ft overlap fx fy\n",
      e.step_count(), cs.size(), e.params().box_width, top_of(e.particles()));  // as dump.lammpstrj
  // ids as in dump.lammpstrj (LAMMPS atom ids start at 1); the force acts on id1.
  for (const auto& c : cs)
    fmt::format_to(std::back_inserter(s), "{} {} {:.10g} {:.10g} {:.10g} {:.10g} {:.10g} {:.10g} {:.10g}\n",
                   c.id_i + 1, c.id_j + 1, c.px, c.py, c.fn, c.ft, c.overlap, c.fx, c.fy);
  out_.write(s);
  ++frames_;
}

}  // namespace dragdem::run

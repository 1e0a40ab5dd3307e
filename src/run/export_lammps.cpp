#include "run/export_lammps.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.hpp"
#include "fmt/format.h"
#include "io/atomic_file.hpp"
#include "io/lammps_data.hpp"
#include "config/time_step.hpp"
#include "engine/engine.hpp"
#include "run/engine_setup.hpp"

namespace dragdem::run {
namespace fs = std::filesystem;

namespace {

int lammps_type(Role r) {
  switch (r) {
    case Role::Grain: return 1;
    case Role::Wall: return 2;
    case Role::Intruder: return 3;
  }
  return 1;
}

// Doubles in the shortest form that reads back exactly (fmt's default).
std::string num(double v) { return fmt::format("{}", v); }

// What the bed's metadata says of the intruder, for the files' comments.
struct BedFacts {
  std::string shape = "?";
  double depth = std::nan(""), centre_x = std::nan("");
};

BedFacts bed_facts(const io::Checkpoint& bed) {
  BedFacts f;
  f.depth = bed.meta.value("depth", std::nan(""));
  if (bed.meta.contains("intruder") && bed.meta["intruder"].is_object()) {
    const auto& in = bed.meta["intruder"];
    if (in.contains("shape") && in["shape"].is_object()) f.shape = in["shape"].value("id", f.shape);
    if (in.contains("centre") && in["centre"].is_array() && !in["centre"].empty() && in["centre"][0].is_number())
      f.centre_x = in["centre"][0].get<double>();
  }
  return f;
}

// The checks and the numbers both files need; throws before anything is written.
LammpsExport plan_export(const config::Config& c, const io::Checkpoint& bed, const fs::path& dir, std::int64_t steps) {
  const Particles& ps = bed.particles;
  const double W = bed.box_width;
  if (ps.size() == 0) throw Error("export-lammps: the bed has no particles");
  if (!(W > 0)) throw Error(fmt::format("export-lammps: the bed's box width is {}", W));
  if (bed.meta.contains("intruder") && bed.meta["intruder"].is_object() &&
      bed.meta["intruder"].value("surface", std::string("particles")) == "exact")
    throw Error("export-lammps: this bed's intruder has an exact surface (intruder.surface = \"exact\"), which LAMMPS's "
                "granular pair styles cannot represent; export a bed prepared with intruder.surface = \"particles\"");
  const double v = c.intruder.velocity;
  const auto ts = config::choose_time_step(c, v + c.time.impact_margin);
  if (steps <= 0) {
    if (!(v > 0))
      throw Error(fmt::format("export-lammps: intruder.velocity = {}: give the number of steps", v));
    steps = static_cast<std::int64_t>(std::llround(c.intruder.travel / v / ts.dt));
  }
  LammpsExport out;
  out.data = dir / "bed.data";
  out.script = dir / "in.drag";
  out.masses = dir / "bed.mass";
  out.dt = ts.dt;
  out.steps = steps;
  out.steps_per_sample = ts.steps_per_sample;
  out.dt_source = ts.source;
  out.grains = ps.count(Role::Grain);
  out.wall = ps.count(Role::Wall);
  out.intruder = ps.count(Role::Intruder);
  if (out.intruder == 0) throw Error("export-lammps: the bed has no intruder disks");
  if (steps < ts.steps_per_sample)
    throw Error(fmt::format("export-lammps: {} steps is less than one sample interval ({} steps)", steps,
                            ts.steps_per_sample));
  return out;
}

// Disk i as a data file atom; a mass no density reproduces is added to mass_fix.
io::LammpsAtom lammps_atom(const Particles& ps, std::size_t i, double W, std::string& mass_fix) {
  io::LammpsAtom a;
  a.id = static_cast<std::int64_t>(ps.id[i]) + 1;
  a.type = lammps_type(ps.role[i]);
  a.diameter = 2.0 * ps.radius[i];
  a.mass = ps.mass[i];
  a.density = io::lammps_sphere_density(a.diameter, a.mass);
  // About one mass in ten has no density d with d * (4/3 pi r^3) == m in
  // doubles; LAMMPS's read_data then gives a mass 1 ulp off. Those are set
  // exactly afterwards (bed.mass, `set atom ID mass M`).
  if (io::lammps_sphere_mass(a.diameter, a.density) != a.mass)
    mass_fix += fmt::format("set atom {} mass {}\n", a.id, num(a.mass));
  // Positions inside [0, W) (dragdem keeps them there; a wrapped kinematic
  // disk is re-anchored by fix move from its position at the run's start).
  double x = ps.x[i];
  if (x < 0 || x >= W) x -= std::floor(x / W) * W;
  if (x >= W) x = 0;
  a.x = x;
  a.y = ps.y[i];
  a.z = 0;
  // Velocities and spins as in the bed, the intruder's included (at rest in
  // a fresh bed): LAMMPS's setup forces then equal the bed's saved forces
  // (up to the tangential history), which dragdem's first step uses; the
  // drag velocity starts with fix move in the first step, as dragdem's
  // set_intruder_velocity does.
  a.vx = ps.vx[i];
  a.vy = ps.vy[i];
  a.wz = ps.omega[i];
  return a;
}

// bed.data and bed.mass.
void write_data_files(const config::Config& c, const io::Checkpoint& bed, const LammpsExport& out,
                      const BedFacts& facts) {
  const Particles& ps = bed.particles;
  const double W = bed.box_width;
  io::LammpsData d;
  d.atom_style = "sphere";
  d.atom_types = 3;
  double ymin = 0;
  std::string mass_fix;
  // In id order, so that the data file's atom ids run in order too.
  std::vector<std::size_t> order(ps.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return ps.id[a] < ps.id[b]; });
  d.atoms.reserve(ps.size());
  for (std::size_t i : order) {
    d.atoms.push_back(lammps_atom(ps, i, W, mass_fix));
    ymin = std::min(ymin, ps.y[i] - ps.radius[i]);
  }
  d.xlo = 0;
  d.xhi = W;
  // dragdem's floor and ceiling guards of a drag run; with `fm` LAMMPS grows
  // the top further if ever needed.
  d.ylo = std::min(engine::EngineParams{}.y_floor, ymin - 1.0);
  d.yhi = ceiling_for(ps, c.intruder.velocity, c.time.gravity);
  d.zlo = -0.5;
  d.zhi = 0.5;
  d.title = fmt::format("dragdem bed exported by export-lammps: {} grains (type 1), {} wall disks (type 2), {} "
                        "intruder disks (type 3, {}), box width {}, depth h = {:.3f}",
                        out.grains, out.wall, out.intruder, facts.shape, W, facts.depth);
  io::write_lammps_data(out.data, d);
  io::write_file_atomically(
      out.masses, "# LAMMPS commands written by dragdem export-lammps, included by in.drag after read_data bed.data:\n"
                  "# the disks whose mass no density column reproduces exactly (read_data computes\n"
                  "# density * 4/3 pi r^3, which is then 1 ulp off) get dragdem's mass here.\n" +
                      mass_fix);
}

// in.drag as it is written: a line, or a command with its comment in a column.
class Script {
 public:
  void line(const std::string& text) {
    s_ += text;
    s_ += '\n';
  }
  void cmd(const std::string& command, const std::string& comment) {
    if (comment.empty()) {
      line(command);
      return;
    }
    const std::size_t col = 44;
    s_ += command;
    s_ += std::string(command.size() < col ? col - command.size() : 1, ' ');
    s_ += "# " + comment + '\n';
  }
  const std::string& str() const { return s_; }

 private:
  std::string s_;
};

// The opening comment: where the run comes from, what transfers and what does not, how to run it.
void script_header(Script& s, const config::Config& c, const io::Checkpoint& bed, const LammpsExport& out,
                   const BedFacts& facts) {
  const double v = c.intruder.velocity;
  const std::int64_t steps = out.steps, sps = out.steps_per_sample;
  s.line("# LAMMPS input written by dragdem export-lammps: dragdem's drag run as a LAMMPS run.");
  s.line(fmt::format("# Configuration: {}", c.source.empty() ? std::string("(built in)") : c.source));
  s.line(fmt::format("# Bed: {} grains, {} wall disks, {} intruder disks ({}), box width {}, free surface y = {:.3f},",
                     out.grains, out.wall, out.intruder, facts.shape, bed.box_width,
                     bed.meta.value("surface_height", std::nan(""))));
  s.line(fmt::format("#      intruder depth h = {:.3f}, centre x = {:.4f} at the start.", facts.depth, facts.centre_x));
  s.line(fmt::format("# Drag: v = {} along +x, mu = {}, {} steps of dt = {} ({} time units, {:.4g} d of travel).", v,
                     c.material.contact.mu, steps, num(out.dt), num(static_cast<double>(steps) * out.dt),
                     static_cast<double>(steps) * out.dt * v));
  s.line("#");
  s.line("# Same as dragdem: the contact law (gran/hertz/history, which dragdem reproduces bit for bit on");
  s.line("# two-body tests), the integrator (fix nve/sphere), masses (bed.data's density column is mass /");
  s.line("# sphere volume; bed.mass sets the few that no density reproduces), positions, velocities and");
  s.line("# spins of the bed, dt, skin and rebuild rule, gravity, and the infinitely massive kinematic");
  s.line("# intruder and wall.");
  s.line("# NOT transferable: the contact (tangential) histories of the settled bed. A data file cannot hold");
  s.line("# them, so LAMMPS starts this run with zero tangential history (and, as every LAMMPS run, does not");
  s.line("# advance history at its setup force evaluation), while dragdem continues the bed with its saved");
  s.line("# histories. Beyond two bodies the force summation order differs as well, so trajectories diverge");
  s.line("# chaotically: the two runs agree statistically (mean drag and lift within their errors), not bit");
  s.line("# for bit. For a history-free start in both codes, run dragdem from this bed.data imported back");
  s.line("# (dragdem import bed.data --grain-types 1 --wall-types 2 --intruder-types 3); docs/lammps-export.md.");
  s.line("#");
  s.line("# Run:   lmp -in in.drag                        (in this directory; one core)");
  s.line("#        mpirun -np 2 lmp -in in.drag           (two MPI ranks; as root add --allow-run-as-root)");
  s.line(fmt::format("# Options: -var steps N (default {}; N >= {}), -var series 0 (no time-series file)", steps, sps));
  s.line("# Output: thermo: step, time, F_D = -F_x and F_L = F_y on the intruder (instantaneous), and their");
  s.line("#   running means over every step so far.");
  s.line(fmt::format("#   drag_series.txt: step, F_D, F_L every {} steps ({} time units: dragdem's sample interval; its",
                     sps, num(c.output.sample_interval)));
  s.line("#   series.csv has t = step * dt, F_D, F_L at the same steps).");
  s.line("#   Last line 'dragdem-export: mean drag ...': the means over exactly dragdem's sampling steps (SPS,");
  s.line("#   2 SPS, ..., not step 0) and over every step.");
  s.line("");
}

// Variables, the box and the bed, the groups, the contact law and the neighbour list.
void script_setup(Script& s, const config::Config& c, const LammpsExport& out) {
  const auto& k = c.material.contact;
  s.cmd(fmt::format("variable steps index {}", out.steps), "steps to run (override: -var steps N)");
  s.cmd("variable series index 1", "1: write drag_series.txt, 0: do not");
  s.cmd(fmt::format("variable sps equal {}", out.steps_per_sample), "steps per sample (dragdem's sample interval / dt)");
  s.line("");
  s.cmd("units lj", "reduced units: d = 1, g = 1, rho = 1, as dragdem");
  s.cmd("dimension 2", "2D disks");
  s.cmd("atom_style sphere", "per-atom diameter, mass and spin");
  s.cmd("boundary p fm p", "x periodic [0, W); y: fixed floor, top grows if needed");
  s.cmd("processors * 1 1", "split along x only (the top of the box is empty)");
  s.cmd("comm_modify vel yes", "ghosts carry velocities (needed by granular pairs)");
  s.cmd("newton on", "each pair once (dragdem: one visit per pair too)");
  s.cmd("read_data bed.data", "the bed: grains, wall, intruder");
  s.cmd("include bed.mass", "masses exactly dragdem's (see the file)");
  s.line("");
  s.cmd("group grains type 1", "mobile grains");
  s.cmd("group wall type 2", "bottom wall disks (immobile)");
  s.cmd("group intruder type 3", "the intruder's surface disks (kinematic)");
  s.cmd("group frozen type 2 3", "wall + intruder: infinitely massive partners");
  s.line("");
  std::string ps_cmd = fmt::format("pair_style gran/hertz/history {} {} {} {} {} 1", num(k.kn), num(k.kt),
                                   num(k.gamma_n), num(k.gamma_t), num(k.mu));
  if (k.limit_damping) ps_cmd += " limit_damping";
  s.line("# kn kt gamma_n gamma_t mu dampflag = 1 (tangential damping on): dragdem's [material.contact]" +
         std::string(k.limit_damping ? "; limit_damping: no attractive normal force" : ""));
  s.line(ps_cmd);
  s.cmd("pair_coeff * *", "one law for every pair of types");
  s.cmd(fmt::format("neighbor {} bin", num(c.time.skin)), "dragdem's time.skin");
  s.cmd("neigh_modify delay 0 every 1 check yes", "rebuild when a disk moved > skin/2 (as dragdem)");
  s.cmd(fmt::format("timestep {}", num(out.dt)), "dragdem's dt for this config");
  s.line(fmt::format("# dt: {}", out.dt_source));
  s.line("");
}

// The fixes in dragdem's step order, the intruder's force, the means and the run.
void script_run(Script& s, const config::Config& c) {
  const bool disc = c.material.inertia == integrate::Inertia::Disc;
  s.line("# Fixes in LAMMPS's order within a step, as dragdem's step: integrate, move the intruder, pair");
  s.line("# forces, gravity, (record the intruder's force), freeze, enforce2d, integrate.");
  s.cmd(std::string("fix integrate grains nve/sphere") + (disc ? " disc" : ""),
        disc ? "velocity Verlet, I = m r^2 / 2 (inertia = disc)" : "velocity Verlet, I = 2/5 m r^2 (inertia = sphere)");
  s.cmd(fmt::format("fix drive intruder move linear {} 0.0 0.0", num(c.intruder.velocity)), "x = x0 + V t, v = V (as dragdem)");
  s.cmd(fmt::format("fix gravity grains gravity {} vector 0.0 -1.0 0.0", num(c.time.gravity)), "gravity on grains only");
  s.cmd("fix intruder_force intruder store/force", "the force on each intruder disk, before freeze");
  s.cmd("fix freeze frozen freeze", "m_eff = the grain's mass against wall/intruder");
  s.cmd("fix 2d all enforce2d", "zero the out-of-plane components");
  s.line("# fix freeze's vector is the total over wall AND intruder (LAMMPS allows one freeze fix); the");
  s.line("# intruder's force alone comes from fix store/force (defined before freeze, which zeroes it).");
  s.cmd("compute fint intruder reduce sum f_intruder_force[1] f_intruder_force[2]", "");
  s.cmd("variable drag equal -c_fint[1]", "F_D = -F_x (positive resists the motion)");
  s.cmd("variable lift equal c_fint[2]", "F_L = F_y (positive up)");
  s.cmd("variable nsamples equal floor(v_steps/v_sps)", "dragdem's samples: steps SPS, 2 SPS, ...");
  s.cmd("variable nlast equal v_nsamples*v_sps", "the last sample's step");
  s.line("if \"${nsamples} < 1\" then \"print 'dragdem-export: steps = ${steps} is less than one sample (${sps} steps)'\" "
         "\"quit 1\"");
  s.cmd("fix mean all ave/time ${sps} ${nsamples} ${nlast} v_drag v_lift", "mean over dragdem's sampling steps");
  s.cmd("fix running all ave/time 1 ${sps} ${sps} v_drag v_lift ave running", "running mean over steps 1..n");
  s.line("if \"${series} != 0\" then &");
  s.line("  \"fix series all print ${sps} '$(step) $(v_drag:%.10g) $(v_lift:%.10g)' file drag_series.txt screen no title '# step F_D F_L (dragdem: series.csv)'\"");
  s.line("");
  s.cmd("thermo_style custom step time v_drag v_lift f_running[1] f_running[2] atoms", "");
  s.cmd("thermo_modify norm no", "totals, not per-atom values");
  s.cmd("variable nthermo equal v_sps*(floor(v_steps/(20*v_sps))+1)", "");
  s.cmd("thermo ${nthermo}", "about 20 lines, a whole number of samples");
  s.line("");
  s.cmd("run ${steps}", "");
  s.line("");
  s.line("print \"dragdem-export: mean drag $(f_mean[1]:%.10g) mean lift $(f_mean[2]:%.10g) over ${nsamples} samples "
         "(steps ${sps}..${nlast}); over every step: drag $(f_running[1]:%.10g) lift $(f_running[2]:%.10g); atoms "
         "$(atoms)\"");
}

}  // namespace

LammpsExport export_lammps(const config::Config& c, const io::Checkpoint& bed, const fs::path& dir,
                           std::int64_t steps) {
  const LammpsExport out = plan_export(c, bed, dir, steps);
  const BedFacts facts = bed_facts(bed);
  fs::create_directories(dir);
  write_data_files(c, bed, out, facts);
  Script s;
  script_header(s, c, bed, out, facts);
  script_setup(s, c, out);
  script_run(s, c);
  io::write_file_atomically(out.script, s.str());
  return out;
}

}  // namespace dragdem::run

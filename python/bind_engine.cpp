// dragdem.Engine: the time stepper of a drag, driven step by step from
// Python. Its per-disk arrays are NumPy views of the engine's own storage
// (structure of arrays, one std::vector per quantity, never reallocated: the
// disk count is fixed), read-only, indexed by storage slot; the engine
// re-sorts slots at neighbour builds, and `id` is the stable identity.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <memory>
#include <mutex>
#include <optional>

#include "fmt/format.h"

#include "bindings.hpp"
#include "core/error.hpp"
#include "io/output_guard.hpp"
#include "config/time_step.hpp"
#include "observe/intruder_probe.hpp"
#include "run/bed.hpp"
#include "run/drag_run.hpp"
#include "run/run_checks.hpp"
#include "run/engine_setup.hpp"
#include "run/stop.hpp"

namespace py = pybind11;

namespace dragdem::python {
namespace {

struct PyEngine {
  std::unique_ptr<engine::Engine> e;
  config::Config c;
  nlohmann::json meta;
  std::optional<observe::IntruderProbe> probe;  // when the metadata describes the intruder
  std::int64_t step0 = 0;                       // the engine step the drag started at
  mutable std::mutex busy;                      // held by the call using the engine (Call)
  std::string failure;                          // the SimulationError that stopped it, if one did
};

// One call on an engine at a time (issue 34, defect 1): step() releases the
// GIL, so another Python thread may call in meanwhile, and the engine's
// neighbour list and arrays are not made for two. A call that finds the
// engine busy waits for it with the GIL released, never holding it, so the
// stepping thread can take the GIL back at its chunk boundaries. The array
// views stay valid throughout (the arrays are permuted in place, never
// reallocated); values read while another thread steps are mid-step.
class Call {
 public:
  explicit Call(const PyEngine& pe) : lock_(pe.busy, std::defer_lock) {
    if (lock_.try_lock()) return;
    py::gil_scoped_release nogil;
    lock_.lock();
  }

 private:
  std::unique_lock<std::mutex> lock_;
};

// After a SimulationError the state is not physical (NaN, overlaps): stepping
// or saving it would only spread it (issue 34, defect 14).
void require_usable(const PyEngine& pe, const char* what) {
  if (!pe.failure.empty())
    throw Error(fmt::format("Engine.{}: this engine stopped with a simulation error and cannot go on: {}; start a new "
                            "one (from a configuration or an earlier checkpoint)",
                            what, pe.failure));
}

// origin names the state in messages about its metadata.
void attach(PyEngine& pe, io::Checkpoint ck, double v, const std::string& origin) {
  run::set_threads(pe.c.run.threads);
  auto ep = run::engine_params(pe.c, ck.dt, ck.box_width);
  ep.y_ceiling = run::ceiling_for(ck.particles, v, pe.c.time.gravity);
  pe.meta = ck.meta;
  if (ck.meta.contains("intruder")) pe.probe.emplace(run::usable_intruder(ck, origin), ck.particles.size(), 1);
  pe.e = run::engine_from(std::move(ck), ep);
}

// What run_drag does before its first drag step: the bed, the engine, the
// intruder set moving.
std::unique_ptr<PyEngine> from_config(const config::Config& c, std::optional<std::filesystem::path> bed,
                                      std::optional<int> threads, bool quiet) {
  auto pe = std::make_unique<PyEngine>();
  pe->c = c;
  if (threads) config::set_run_threads(pe->c, *threads, "threads");  // as -j does
  if (bed) pe->c.bed.file = bed->string();
  run::check_drag_config(pe->c);  // the run's own checks, before a bed is poured
  std::string origin;
  io::Checkpoint ck;
  // The pour may take minutes: other threads run meanwhile, and Ctrl-C stops
  // it as the command line's SIGINT does (issue 34, defect 18).
  std::exception_ptr interrupt;
  try {
    py::gil_scoped_release nogil;
    run::RunStop stop([&interrupt] { return keyboard_interrupt_pending(interrupt); });
    ck = run::obtain_bed(pe->c, bed, quiet, origin);
  } catch (const run::Interrupted& e) {
    PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    throw py::error_already_set();
  }
  // What `dragdem run` checks of this bed (its shape, surface, corners), with its messages.
  run::check_bed_matches(run::usable_intruder(ck, origin), pe->c, origin);
  ck.dt = config::choose_time_step(pe->c, pe->c.intruder.velocity + pe->c.time.impact_margin).dt;
  attach(*pe, std::move(ck), pe->c.intruder.velocity, origin);
  pe->meta["kind"] = "engine";
  pe->meta["bed_origin"] = origin;
  pe->e->set_intruder_velocity(pe->c.intruder.velocity, 0.0);
  pe->step0 = pe->e->step_count();
  return pe;
}

// A run checkpoint carries its configuration; a bed needs one for the
// contact law (the defaults otherwise).
std::unique_ptr<PyEngine> from_checkpoint(const std::filesystem::path& file, std::optional<config::Config> c,
                                          std::optional<int> threads) {
  auto ck = io::read_checkpoint(file);
  auto pe = std::make_unique<PyEngine>();
  const auto* rs = ck.meta.contains("run_state") ? &ck.meta.at("run_state") : nullptr;
  if (c)
    pe->c = *c;
  else if (rs)
    pe->c = config::parse_config(rs->at("config").get<std::string>(), file.string() + " (its configuration)");
  if (threads) config::set_run_threads(pe->c, *threads, "threads");  // as -j does
  // Where the drag began: a run's step0, an engine's own, else here.
  pe->step0 = rs ? rs->at("step0").get<std::int64_t>() : ck.meta.value("engine_step0", ck.step);
  const double v = std::abs(ck.motion.vx) + std::abs(ck.motion.vy);
  attach(*pe, std::move(ck), v, file.string());
  pe->meta.erase("run_state");  // it describes the run's recorder, not this engine's future
  return pe;
}

// Steps with the GIL released, taking it back every `chunk` steps to look
// for Ctrl-C: KeyboardInterrupt then leaves the engine after a whole step.
void advance(PyEngine& pe, std::int64_t n) {
  constexpr std::int64_t chunk = 256;
  Call call(pe);
  require_usable(pe, "step");
  if (n < 0) throw Error(fmt::format("Engine.step: n = {}: expected a number of steps >= 0", n));
  for (std::int64_t done = 0; done < n;) {
    const std::int64_t k = std::min(chunk, n - done);
    try {
      py::gil_scoped_release nogil;
      for (std::int64_t i = 0; i < k; ++i) pe.e->step();
    } catch (const SimulationError& err) {
      pe.failure = err.what();
      throw;
    }
    done += k;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  }
}

void set_velocity(PyEngine& pe, double vx, double vy) {
  Call call(pe);
  require_usable(pe, "set_intruder_velocity");
  // The bound of intruder.velocity, so that dt (chosen for the configuration's speed) stays meaningful.
  for (const auto& [name, v] : {std::pair{"vx", vx}, std::pair{"vy", vy}})
    if (!std::isfinite(v) || std::abs(v) > config::kMaxVelocity)
      throw Error(fmt::format("Engine.set_intruder_velocity: {} = {}: expected a finite velocity of at most {} in "
                              "magnitude",
                              name, v, config::kMaxVelocity));
  pe.e->set_intruder_velocity(vx, vy);
}

template <class T>
py::array view(const std::vector<T>& v, py::handle owner) {
  py::array_t<T> a({static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(sizeof(T))}, v.data(), owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

py::array role_view(const std::vector<Role>& v, py::handle owner) {
  static_assert(sizeof(Role) == 1);
  py::array_t<std::uint8_t> a({static_cast<py::ssize_t>(v.size())}, {py::ssize_t{1}},
                              reinterpret_cast<const std::uint8_t*>(v.data()), owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

py::dict intruder_force(PyEngine& pe) {
  Call call(pe);
  if (!pe.probe) throw Error("this engine's checkpoint describes no intruder (no 'intruder' in its metadata)");
  observe::ThetaHistogram h(1);
  const auto s = pe.probe->measure(*pe.e, h);
  py::dict d;
  d["t"] = static_cast<double>(pe.e->step_count() - pe.step0) * pe.e->params().dt;  // as series.csv: since the drag began
  d["x"] = s.x;
  d["F_D"] = s.drag;
  d["F_L"] = s.lift;
  d["torque"] = s.torque;
  d["N"] = s.contacts;
  return d;
}

// The touching contacts, each pair once, by stable id (lo, hi), with the
// tangential displacement (shear history) of lo relative to hi.
py::dict contacts(const PyEngine& pe) {
  Call call(pe);
  const auto saved = pe.e->contacts();
  py::array_t<std::uint32_t> a(static_cast<py::ssize_t>(saved.size())), b(static_cast<py::ssize_t>(saved.size()));
  py::array_t<double> sx(static_cast<py::ssize_t>(saved.size())), sy(static_cast<py::ssize_t>(saved.size()));
  for (std::size_t k = 0; k < saved.size(); ++k) {
    a.mutable_at(k) = static_cast<std::uint32_t>(saved[k].key >> 32);
    b.mutable_at(k) = static_cast<std::uint32_t>(saved[k].key & 0xffffffffu);
    sx.mutable_at(k) = saved[k].s.x;
    sy.mutable_at(k) = saved[k].s.y;
  }
  py::dict d;
  d["id_a"] = a;
  d["id_b"] = b;
  d["shear_x"] = sx;
  d["shear_y"] = sy;
  return d;
}

// The ids of the grains touching the intruder, ascending.
py::array_t<std::uint32_t> intruder_contacts(const PyEngine& pe) {
  Call call(pe);
  const Particles& ps = pe.e->particles();
  std::vector<std::uint32_t> ids;
  auto role_of = [&](std::uint32_t id) { return ps.role[ps.index_of_id(id)]; };
  for (const auto& s : pe.e->contacts()) {
    const auto lo = static_cast<std::uint32_t>(s.key >> 32), hi = static_cast<std::uint32_t>(s.key & 0xffffffffu);
    if (role_of(lo) == Role::Intruder && role_of(hi) == Role::Grain) ids.push_back(hi);
    if (role_of(hi) == Role::Intruder && role_of(lo) == Role::Grain) ids.push_back(lo);
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return py::array_t<std::uint32_t>(static_cast<py::ssize_t>(ids.size()), ids.data());
}

void save(const PyEngine& pe, const std::filesystem::path& file, bool force) {
  Call call(pe);
  require_usable(pe, "save_checkpoint");
  io::check_output(file, {}, force, "force=True");  // the command line's rule for every file it writes
  auto meta = pe.meta;
  meta["engine_step0"] = pe.step0;
  io::write_checkpoint(file, run::checkpoint_of(*pe.e, std::move(meta)));
}

void bind_arrays(py::class_<PyEngine>& cls) {
  using Member = std::vector<double> Particles::*;
  const std::pair<const char*, Member> fields[] = {
      {"x", &Particles::x},         {"y", &Particles::y},           {"vx", &Particles::vx},
      {"vy", &Particles::vy},       {"omega", &Particles::omega},   {"fx", &Particles::fx},
      {"fy", &Particles::fy},       {"torque", &Particles::torque}, {"radius", &Particles::radius},
      {"mass", &Particles::mass}};
  for (const auto& [name, member] : fields)
    cls.def_property_readonly(
        name, [member](py::object self) {
          const auto& pe = self.cast<const PyEngine&>();
          Call call(pe);
          return view(pe.e->particles().*member, self);
        },
        (std::string("Read-only float64 view of the engine's '") + name +
         "' array, one entry per disk in storage order (see id).")
            .c_str());
  cls.def_property_readonly(
      "id", [](py::object self) {
        const auto& pe = self.cast<const PyEngine&>();
        Call call(pe);
        return view(pe.e->particles().id, self);
      },
      "Read-only uint32 view: the stable id of the disk in each storage slot (slots are re-sorted at neighbour "
      "builds; ids are not).");
  cls.def_property_readonly(
      "role", [](py::object self) {
        const auto& pe = self.cast<const PyEngine&>();
        Call call(pe);
        return role_view(pe.e->particles().role, self);
      },
      "Read-only uint8 view of each slot's role: 0 grain, 1 wall disk, 2 intruder surface disk.");
}

}  // namespace

void bind_engine(py::module_& m) {
  py::class_<PyEngine> cls(m, "Engine", R"(A drag's time stepper, driven step by step.

Engine.from_config(config) prepares (or reuses) the bed and sets the intruder
moving, exactly as `dragdem run` does before its first step;
Engine.from_checkpoint(path) continues a checkpoint exactly. step(n) advances
n velocity-Verlet steps with the GIL released. x, y, vx, vy, omega, fx, fy,
torque, radius, mass, id and role are read-only NumPy views of the engine's
arrays (no copy), valid while the engine lives, indexed by storage slot.)");
  cls.def_static("from_config", &from_config, py::arg("config"), py::arg("bed") = py::none(),
                 py::arg("threads") = py::none(), py::arg("quiet") = true,
                 "The engine of a drag run of `config`, at its first step: the bed from `bed`, bed.file, the cache or "
                 "a fresh pour (as dragdem run chooses), dt as the run chooses it, the intruder moving at "
                 "intruder.velocity.")
      .def_static("from_checkpoint", &from_checkpoint, py::arg("path"), py::arg("config") = py::none(),
                  py::arg("threads") = py::none(),
                  "An engine that continues the checkpoint exactly. Its configuration (contact law, gravity, skin) is "
                  "`config`, else the one a run checkpoint carries, else the defaults.")
      .def("step", &advance, py::arg("n") = 1,
           "Advances n steps (GIL released). Raises dragdem.SimulationError when a guard trips, KeyboardInterrupt "
           "on Ctrl-C (after a whole step).")
      .def("set_intruder_velocity", &set_velocity, py::arg("vx"), py::arg("vy") = 0.0,
           "Moves the intruder at (vx, vy) from its current position on (finite, at most intruder.velocity's bound "
           "in magnitude).")
      .def("save_checkpoint", &save, py::arg("path"), py::arg("force") = false,
           "Writes the state as a checkpoint (atomically), meta.kind = 'engine': Engine.from_checkpoint continues "
           "it exactly, and `dragdem run --bed` accepts it. An existing file is replaced only with force=True.")
      .def("intruder_force", &intruder_force,
           "The force on the intruder at this step, as a run samples it into series.csv: dict t (since the drag "
           "began), x (centre, unwrapped), F_D (= -F_x), F_L, torque, N (grains touching).")
      .def("intruder_contacts", &intruder_contacts, "The ids of the grains touching the intruder (uint32, ascending).")
      .def("contacts", &contacts,
           "The touching contacts: dict of arrays id_a < id_b (uint32 stable ids) and shear_x, shear_y (the "
           "tangential history of id_a relative to id_b).")
      .def("kinetic_energy", [](const PyEngine& pe) { Call call(pe); return pe.e->kinetic_energy(); },
           "Translational plus rotational kinetic energy of the grains.")
      .def_property_readonly("step_count", [](const PyEngine& pe) { Call call(pe); return pe.e->step_count(); },
                             "The engine's step (its whole life, the bed's preparation included).")
      .def_property_readonly("drag_steps", [](const PyEngine& pe) { Call call(pe); return pe.e->step_count() - pe.step0; },
                             "Steps since the drag started (what summary.json calls steps).")
      .def_property_readonly("time", [](const PyEngine& pe) { Call call(pe); return pe.e->time(); }, "step_count * dt.")
      .def_property_readonly("dt", [](const PyEngine& pe) { Call call(pe); return pe.e->params().dt; }, "The time step.")
      .def_property_readonly("box_width", [](const PyEngine& pe) { Call call(pe); return pe.e->params().box_width; },
                             "The periodic box width W: x in [0, W).")
      .def_property_readonly("size", [](const PyEngine& pe) { Call call(pe); return pe.e->particles().size(); },
                             "Disks in the engine (grains, wall and intruder disks).")
      .def_property_readonly("config", [](const PyEngine& pe) { Call call(pe); return pe.c; }, "The configuration (a copy).")
      .def_property_readonly("meta", [](const PyEngine& pe) { Call call(pe); return to_python(pe.meta); },
                             "The checkpoint metadata (scene description) as a dict.");
  bind_arrays(cls);
}

}  // namespace dragdem::python

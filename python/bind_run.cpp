// dragdem._core.run_drag: `dragdem run` from Python. The drag steps with the
// GIL released; RunOptions::on_progress is where Python gets it back, every
// callback_every seconds, to call the user's progress callable and to look
// for Ctrl-C. The run itself installs no signal handler: Python's SIGINT
// handler stays, and a KeyboardInterrupt it raises (seen by the run's own
// RunStop while a bed is poured, by the progress hook during the drag) stops
// this run only, which then writes its checkpoint and throws run::Interrupted,
// exactly as the command line does on SIGINT. Other runs in other threads go on.
#include <exception>
#include <optional>

#include <pybind11/functional.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "run/drag_run.hpp"
#include "run/stop.hpp"

namespace py = pybind11;

namespace dragdem::python {
namespace {

// What the running thread found while it held the GIL: the exception of the
// progress callable or of Ctrl-C, to raise once the run has stopped.
struct ProgressBridge {
  py::object callable;  // None: Ctrl-C only
  std::exception_ptr error;

  void operator()(const run::RunProgress& p) {
    py::gil_scoped_acquire gil;
    if (error) return;  // the stop is asked already
    try {
      if (!callable.is_none()) callable(p);
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    } catch (...) {
      error = std::current_exception();
      run::request_stop();  // this thread's run: its RunStop
    }
  }

  // The RunStop's poll, between progress calls (the bed's pour has none):
  // whether Ctrl-C came. Called without the GIL.
  bool interrupted() { return keyboard_interrupt_pending(error); }
};

bool is_keyboard_interrupt(const std::exception_ptr& p) {
  try {
    std::rethrow_exception(p);
  } catch (py::error_already_set& e) {
    return e.matches(PyExc_KeyboardInterrupt);
  } catch (...) {
    return false;
  }
}

// After run::Interrupted: KeyboardInterrupt with the command line's message
// (which says how to resume) for Ctrl-C, else what the progress callable raised.
[[noreturn]] void raise_interrupted(const run::Interrupted& e, const std::exception_ptr& cause) {
  if (cause && !is_keyboard_interrupt(cause)) std::rethrow_exception(cause);
  PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
  throw py::error_already_set();
}

py::object run_drag(config::Config c, std::optional<std::filesystem::path> output, std::optional<int> threads,
                    std::optional<std::filesystem::path> bed, std::optional<std::filesystem::path> resume, bool force,
                    bool quiet, py::object progress, double callback_every) {
  run::RunOptions o;
  o.output = std::move(output);
  o.bed = std::move(bed);
  o.resume = std::move(resume);
  o.force = force;
  o.quiet = quiet;
  if (threads) config::set_run_threads(c, *threads, "threads");  // as -j does, with -j's check
  ProgressBridge bridge{std::move(progress), nullptr};
  o.on_progress = [&bridge](const run::RunProgress& p) { bridge(p); };
  o.callback_every = callback_every;
  nlohmann::json summary;
  try {
    py::gil_scoped_release nogil;
    run::RunStop stop([&bridge] { return bridge.interrupted(); });
    summary = run::run_drag(c, o);
  } catch (const run::Interrupted& e) {
    raise_interrupted(e, bridge.error);
  }
  // Ctrl-C (or the callable's exception) at the final call: the run is
  // complete on disk, but the caller asked to stop.
  if (bridge.error) std::rethrow_exception(bridge.error);
  return to_python(summary);
}

}  // namespace

void bind_run(py::module_& m) {
  py::class_<run::RunProgress>(m, "RunProgress", "How far a drag run is, as given to a progress callable.")
      .def_readonly("step", &run::RunProgress::step, "Drag steps done.")
      .def_readonly("total_steps", &run::RunProgress::total_steps, "Drag steps at the maximum travel.")
      .def_readonly("travel", &run::RunProgress::travel, "Distance travelled (d).")
      .def_readonly("wall_seconds", &run::RunProgress::wall_seconds, "Wall-clock seconds since this drag started.")
      .def("__repr__", [](const run::RunProgress& p) {
        return "RunProgress(step=" + std::to_string(p.step) + ", total_steps=" + std::to_string(p.total_steps) +
               ", travel=" + std::to_string(p.travel) + ", wall_seconds=" + std::to_string(p.wall_seconds) + ")";
      });
  m.def("run_drag", &run_drag, py::arg("config"), py::arg("output") = py::none(), py::arg("threads") = py::none(),
        py::arg("bed") = py::none(), py::arg("resume") = py::none(), py::arg("force") = false,
        py::arg("quiet") = true, py::arg("progress") = py::none(), py::arg("callback_every") = 0.2,
        R"(Runs a drag as `dragdem run` does and returns its summary (summary.json) as a dict.

Use dragdem.run(), which also reads the run directory back. Ctrl-C raises
KeyboardInterrupt after the run has written checkpoint.ckpt (resume=dir
continues it); an exception raised by `progress` stops the run the same way
and is re-raised.)");
}

}  // namespace dragdem::python

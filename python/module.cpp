// dragdem._core: the C++ side of the Python package dragdem (python/dragdem/
// adds the pandas layer on top). Errors keep the command line's wording:
// dragdem.Error's message is exactly what `dragdem` prints after
// "dragdem: error: ".
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "core/error.hpp"
#include "core/printable.hpp"
#include "run/stop.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_core, m) {
  // Python's own SIGINT handler stays (KeyboardInterrupt): a bed's
  // preparation installs none of ours, and each run polls for it.
  dragdem::run::leave_signals_to_host();
  m.doc() = "dragdem's C++ core: configurations, drag runs, engines and results (use the package dragdem).";
  // Static as py::register_exception keeps its own: the translator below outlives this function.
  static py::exception<dragdem::Error> error(m, "Error");
  error.doc() = "A dragdem error: bad input, a refused configuration, an unreadable file. str() is the message the "
                "command line prints after 'dragdem: error: '.";
  static py::exception<dragdem::SimulationError> sim(m, "SimulationError", error.ptr());
  sim.doc() = "A simulation that went wrong while running (an overlap too large, a grain leaving the box): str() is "
              "what the command line prints after 'dragdem: simulation stopped: '.";
  // The message escaped as the command line prints it (core/printable): one
  // that quotes a damaged file puts no terminal escape into a traceback.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const dragdem::SimulationError& e) {
      PyErr_SetString(sim.ptr(), dragdem::printable(e.what()).c_str());
    } catch (const dragdem::Error& e) {
      PyErr_SetString(error.ptr(), dragdem::printable(e.what()).c_str());
    }
  });
  dragdem::python::bind_config(m);
  dragdem::python::bind_run(m);
  dragdem::python::bind_engine(m);
  dragdem::python::bind_results(m);
}

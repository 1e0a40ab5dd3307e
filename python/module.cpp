// dragdem._core: the C++ side of the Python package dragdem (python/dragdem/
// adds the pandas layer on top). Errors keep the command line's wording:
// dragdem.Error's message is exactly what `dragdem` prints after
// "dragdem: error: ".
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "core/error.hpp"
#include "run/stop.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_core, m) {
  // Python's own SIGINT handler stays (KeyboardInterrupt): a bed's
  // preparation installs none of ours, and each run polls for it.
  dragdem::run::leave_signals_to_host();
  m.doc() = "dragdem's C++ core: configurations, drag runs, engines and results (use the package dragdem).";
  // Registered base first: pybind11 tries the later (more derived) one first.
  auto& error = py::register_exception<dragdem::Error>(m, "Error");
  error.doc() = "A dragdem error: bad input, a refused configuration, an unreadable file. str() is the message the "
                "command line prints after 'dragdem: error: '.";
  auto& sim = py::register_exception<dragdem::SimulationError>(m, "SimulationError", error.ptr());
  sim.doc() = "A simulation that went wrong while running (an overlap too large, a grain leaving the box): str() is "
              "what the command line prints after 'dragdem: simulation stopped: '.";
  dragdem::python::bind_config(m);
  dragdem::python::bind_run(m);
  dragdem::python::bind_engine(m);
  dragdem::python::bind_results(m);
}

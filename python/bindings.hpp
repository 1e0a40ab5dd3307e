#pragma once
// The pieces of the extension module dragdem._core, one file per job:
// configurations, drag runs, step-level engines, campaign results.
#include <pybind11/pybind11.h>

#include <exception>

#include "nlohmann/json.hpp"

namespace dragdem::python {

void bind_config(pybind11::module_& m);
void bind_run(pybind11::module_& m);
void bind_engine(pybind11::module_& m);
void bind_results(pybind11::module_& m);

// JSON crosses into Python as text, parsed there by the json module: doubles
// are printed with 17 significant digits, so they come back bit for bit.
inline pybind11::object to_python(const nlohmann::json& j) {
  return pybind11::module_::import("json").attr("loads")(j.dump());
}

// A run::RunStop's poll (called without the GIL): whether Ctrl-C came
// (PyErr_CheckSignals, which sees it on the main thread only). The
// KeyboardInterrupt is kept in `error`, to be raised once the run has
// stopped with its checkpoint; true from then on.
inline bool keyboard_interrupt_pending(std::exception_ptr& error) {
  pybind11::gil_scoped_acquire gil;
  if (!error && PyErr_CheckSignals() != 0) error = std::make_exception_ptr(pybind11::error_already_set());
  return error != nullptr;
}

}  // namespace dragdem::python

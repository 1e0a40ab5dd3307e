#pragma once
// The pieces of the extension module dragdem._core, one file per job:
// configurations, drag runs, step-level engines, campaign results.
#include <pybind11/pybind11.h>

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

}  // namespace dragdem::python

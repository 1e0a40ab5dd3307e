// dragdem.Config: a configuration as the command line resolves it (a TOML
// file, then --set overrides), with every default filled in.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "config/config.hpp"

namespace py = pybind11;

namespace dragdem::python {

void bind_config(py::module_& m) {
  using config::Config;
  py::class_<Config>(m, "Config", R"(A dragdem configuration: every key of a dragdem TOML file, typed, with its default.

Config() is the defaults; Config.load(path) reads a file and Config.parse(text)
a string, checking every key's type and range as `dragdem run` does (a bad one
raises dragdem.Error with the command line's message). set() applies
"section.key=value" overrides as `--set` does; to_toml() is the resolved file
`dragdem config` prints.)")
      .def(py::init([] {
             Config c;
             c.source = "<defaults>";  // messages start with the source, as with a file's name
             return c;
           }),
           "The default configuration.")
      .def_static("load", &config::load_config, py::arg("path"),
                  "Reads and validates a TOML file (relative paths in it stay relative to the working directory).")
      .def_static("parse", &config::parse_config, py::arg("text"), py::arg("source") = "<string>",
                  "Parses and validates TOML text; `source` names it in error messages.")
      .def(
          "set",
          [](Config& c, const std::vector<std::string>& assignments) { config::apply_overrides(c, assignments); },
          py::arg("assignments"),
          "Applies 'section.key=value' overrides (a list, as repeated --set), validated together after all are in "
          "place, so their order does not matter. Raises dragdem.Error naming the key on a bad one.")
      .def(
          "set", [](Config& c, const std::string& assignment) { config::apply_override(c, assignment); },
          py::arg("assignment"), "Applies one 'section.key=value' override (as --set).")
      .def("to_toml", &config::to_toml, "The resolved configuration as TOML: every key, defaults filled in.")
      .def_property(
          "threads", [](const Config& c) { return c.run.threads; },
          [](Config& c, long long t) { config::set_run_threads(c, t, "Config.threads"); },
          "run.threads: OpenMP threads (0: all cores), as -j sets it.")
      .def_property_readonly(
          "source", [](const Config& c) { return c.source; }, "Where the configuration came from, for messages.")
      .def("__copy__", [](const Config& c) { return Config(c); }, "A copy.")
      .def("__deepcopy__", [](const Config& c, py::object) { return Config(c); }, py::arg("memo"), "A copy.")
      .def("copy", [](const Config& c) { return Config(c); }, "A copy (set() on it leaves this one as it is).");
}

}  // namespace dragdem::python

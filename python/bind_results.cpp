// What a campaign found, as `dragdem analyze` computes it, and a checkpoint
// read as arrays. The pandas side (run directories, the cases table) is
// python/dragdem/results.py.
#include <unistd.h>

#include <cstdio>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "observe/void_measure.hpp"
#include "report/fields_maps.hpp"
#include "report/report.hpp"

namespace py = pybind11;

namespace dragdem::python {
namespace {

// analyze prints its tables on stdout as well; in a notebook only the files
// are wanted. The descriptor itself is redirected: the report writes through
// C stdio, which Python's sys.stdout does not see.
class MuteStdout {
 public:
  explicit MuteStdout(bool on) {
    if (!on) return;
    std::fflush(stdout);
    saved_ = ::dup(STDOUT_FILENO);
    if (std::FILE* null = std::fopen("/dev/null", "w")) {
      ::dup2(::fileno(null), STDOUT_FILENO);
      std::fclose(null);
    }
  }
  ~MuteStdout() {
    if (saved_ < 0) return;
    std::fflush(stdout);
    ::dup2(saved_, STDOUT_FILENO);
    ::close(saved_);
  }
  MuteStdout(const MuteStdout&) = delete;
  MuteStdout& operator=(const MuteStdout&) = delete;

 private:
  int saved_ = -1;
};

void analyze(const std::filesystem::path& db, const std::filesystem::path& out_dir, bool quiet) {
  int code = 0;
  {
    py::gil_scoped_release nogil;
    MuteStdout mute(quiet);
    code = report::analyze(db, out_dir);
  }
  if (code != 0) throw Error("analyze " + db.string() + ": exited with code " + std::to_string(code));
}

template <class T>
py::array_t<T> copy_of(const std::vector<T>& v) {
  return py::array_t<T>(static_cast<py::ssize_t>(v.size()), v.data());
}

py::dict read_checkpoint(const std::filesystem::path& file) {
  const auto ck = io::read_checkpoint(file);
  const Particles& ps = ck.particles;
  py::dict d;
  d["meta"] = to_python(ck.meta);
  d["step"] = ck.step;
  d["dt"] = ck.dt;
  d["box_width"] = ck.box_width;
  d["x"] = copy_of(ps.x);
  d["y"] = copy_of(ps.y);
  d["vx"] = copy_of(ps.vx);
  d["vy"] = copy_of(ps.vy);
  d["omega"] = copy_of(ps.omega);
  d["fx"] = copy_of(ps.fx);
  d["fy"] = copy_of(ps.fy);
  d["torque"] = copy_of(ps.torque);
  d["radius"] = copy_of(ps.radius);
  d["mass"] = copy_of(ps.mass);
  d["id"] = copy_of(ps.id);
  std::vector<std::uint8_t> roles(ps.role.size());
  for (std::size_t k = 0; k < roles.size(); ++k) roles[k] = static_cast<std::uint8_t>(ps.role[k]);
  d["role"] = copy_of(roles);
  d["contacts"] = ck.contacts.size();
  return d;
}

py::object run_void(const std::filesystem::path& run_dir, double share) {
  return to_python(observe::void_json(report::run_void(run_dir, share)));
}

}  // namespace

void bind_results(py::module_& m) {
  m.def("run_void", &run_void, py::arg("run_dir"), py::arg("share") = 0.5,
        "The void behind the body in a run's coarse-grained fields, as `dragdem fields` measures it: the grid "
        "points behind the centre, connected to the body, whose packing is below share times the bulk packing. "
        "A dict: share, bulk_packing, threshold, points, area (d^2), top, bottom, length (d; None without a void).");
  m.def("analyze", &analyze, py::arg("db"), py::arg("out_dir"), py::arg("quiet") = true,
        "Runs `dragdem analyze DB -o OUT_DIR`: writes report.md and the paper's tables as CSV into out_dir "
        "(quiet: without printing them). Raises dragdem.Error when the database cannot be analysed.");
  m.def("read_checkpoint", &read_checkpoint, py::arg("path"),
        "A checkpoint's state as a dict: meta (dict), step, dt, box_width and the per-disk arrays x, y, vx, vy, "
        "omega, fx, fy, torque, radius, mass, id, role (copies, in storage order); contacts: their count.");
}

}  // namespace dragdem::python

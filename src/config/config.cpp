#include "config/config.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <vector>

#include "core/error.hpp"
#include "fmt/format.h"
#include "toml++/toml.h"

namespace dragdem::config {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// One configuration key: how to read it from TOML (with validation) and how
// to write its resolved value back.
struct Field {
  std::string section, key, expect;
  std::function<void(Config&, const toml::node&, const std::string& where)> read;
  std::function<void(const Config&, toml::table&)> write;
};

[[noreturn]] void bad(const std::string& where, const std::string& value, const std::string& expect) {
  throw Error(fmt::format("{} = {}: expected {}", where, value, expect));
}

// A value as a TOML literal, numbers in their shortest round-trip form.
std::string show(const toml::node& n) {
  std::ostringstream os;
  if (n.is_floating_point()) {
    std::string t = fmt::format("{}", *n.value<double>());
    if (t.find_first_of(".eEn") == std::string::npos) t += ".0";  // TOML floats need a '.' or exponent
    return t;
  }
  if (n.is_string()) {
    std::string t = "\"";
    const std::string v = *n.value<std::string>();  // a copy: the optional is a temporary
    for (char ch : v) {
      const auto u = static_cast<unsigned char>(ch);
      if (ch == '"' || ch == '\\') {
        t += '\\';
        t += ch;
      } else if (u < 0x20 || u == 0x7f) {
        t += fmt::format("\\u{:04X}", u);  // TOML forbids raw control characters in strings
      } else {
        t += ch;
      }
    }
    return t + "\"";
  }
  if (n.is_table()) return "a table";
  if (n.is_array()) return "an array";
  n.visit([&](auto&& v) { os << v; });
  return os.str();
}

std::string range_text(double lo, double hi, bool lo_open) {
  if (hi == kInf) return fmt::format("a number {} {}", lo_open ? ">" : ">=", lo);
  return fmt::format("a number in {}{}, {}]", lo_open ? "(" : "[", lo, hi);
}

double read_number(const toml::node& n, const std::string& where, double lo, double hi, bool lo_open) {
  const std::string expect = range_text(lo, hi, lo_open);
  std::optional<double> v;
  if (n.is_floating_point()) v = *n.value<double>();
  else if (n.is_integer()) v = static_cast<double>(*n.value<std::int64_t>());
  if (!v) bad(where, show(n), expect);
  if (!std::isfinite(*v) || (lo_open ? !(*v > lo) : !(*v >= lo)) || *v > hi) bad(where, show(n), expect);
  return *v;
}

Field number(std::string s, std::string k, double lo, double hi, bool lo_open,
             std::function<double&(Config&)> ref) {
  Field f{s, k, range_text(lo, hi, lo_open), {}, {}};
  f.read = [=](Config& c, const toml::node& n, const std::string& w) { ref(c) = read_number(n, w, lo, hi, lo_open); };
  f.write = [=](const Config& c, toml::table& t) { t.insert_or_assign(k, ref(const_cast<Config&>(c))); };
  return f;
}

Field optional_number(std::string s, std::string k, double lo, double hi,
                      std::function<std::optional<double>&(Config&)> ref) {
  Field f{s, k, range_text(lo, hi, false), {}, {}};
  f.read = [=](Config& c, const toml::node& n, const std::string& w) { ref(c) = read_number(n, w, lo, hi, false); };
  f.write = [=](const Config& c, toml::table& t) {
    if (auto v = ref(const_cast<Config&>(c))) t.insert_or_assign(k, *v);
  };
  return f;
}

template <class Int>
Field integer(std::string s, std::string k, std::int64_t lo, std::int64_t hi, std::function<Int&(Config&)> ref) {
  const std::string expect = fmt::format("an integer in [{}, {}]", lo, hi);
  Field f{s, k, expect, {}, {}};
  f.read = [=](Config& c, const toml::node& n, const std::string& w) {
    if (!n.is_integer()) bad(w, show(n), expect);
    const auto v = *n.value<std::int64_t>();
    if (v < lo || v > hi) bad(w, show(n), expect);
    ref(c) = static_cast<Int>(v);
  };
  f.write = [=](const Config& c, toml::table& t) {
    t.insert_or_assign(k, static_cast<std::int64_t>(ref(const_cast<Config&>(c))));
  };
  return f;
}

Field boolean(std::string s, std::string k, std::function<bool&(Config&)> ref) {
  Field f{s, k, "true or false", {}, {}};
  f.read = [=](Config& c, const toml::node& n, const std::string& w) {
    if (!n.is_boolean()) bad(w, show(n), "true or false");
    ref(c) = *n.value<bool>();
  };
  f.write = [=](const Config& c, toml::table& t) { t.insert_or_assign(k, ref(const_cast<Config&>(c))); };
  return f;
}

// A string, optionally restricted to `choices` (case-sensitive).
Field string(std::string s, std::string k, std::vector<std::string> choices, bool allow_empty,
             std::function<std::string&(Config&)> ref) {
  std::string expect = "a string";
  if (!choices.empty()) {
    expect = "one of";
    for (auto& ch : choices) expect += " \"" + ch + "\"";
  } else if (!allow_empty) {
    expect = "a non-empty string";
  }
  Field f{s, k, expect, {}, {}};
  f.read = [=](Config& c, const toml::node& n, const std::string& w) {
    if (!n.is_string()) bad(w, show(n), expect);
    auto v = *n.value<std::string>();
    if (!choices.empty() && std::find(choices.begin(), choices.end(), v) == choices.end()) bad(w, show(n), expect);
    if (!allow_empty && v.empty()) bad(w, show(n), expect);
    ref(c) = v;
  };
  f.write = [=](const Config& c, toml::table& t) { t.insert_or_assign(k, ref(const_cast<Config&>(c))); };
  return f;
}

// One of a few names, each standing for a value of the enum E.
template <class E>
Field choice(std::string s, std::string k, std::vector<std::pair<std::string, E>> names, std::function<E&(Config&)> ref) {
  std::string expect = "one of";
  for (const auto& [name, value] : names) expect += " \"" + name + "\"";
  Field f{s, k, expect, {}, {}};
  f.read = [=](Config& c, const toml::node& n, const std::string& w) {
    if (!n.is_string()) bad(w, show(n), expect);
    const auto v = *n.value<std::string>();
    const auto it = std::find_if(names.begin(), names.end(), [&](const auto& p) { return p.first == v; });
    if (it == names.end()) bad(w, show(n), expect);
    ref(c) = it->second;
  };
  f.write = [=](const Config& c, toml::table& t) {
    const E value = ref(const_cast<Config&>(c));
    for (const auto& [name, e] : names)
      if (e == value) t.insert_or_assign(k, name);
  };
  return f;
}

const std::vector<Field>& fields() {
  static const std::vector<Field> all = [] {
    std::vector<Field> v;
    // [run]
    v.push_back(string("run", "name", {}, false, [](Config& c) -> std::string& { return c.run.name; }));
    v.push_back(string("run", "output", {}, true, [](Config& c) -> std::string& { return c.run.output; }));
    v.push_back(integer<std::uint64_t>("run", "seed", 0, std::numeric_limits<std::int64_t>::max(),
                                       [](Config& c) -> std::uint64_t& { return c.run.seed; }));
    v.push_back(integer<int>("run", "threads", 0, kMaxThreads, [](Config& c) -> int& { return c.run.threads; }));
    // [material]
    v.push_back(number("material", "kn", 0, kInf, true, [](Config& c) -> double& { return c.material.contact.kn; }));
    v.push_back(number("material", "kt", 0, kInf, true, [](Config& c) -> double& { return c.material.contact.kt; }));
    v.push_back(number("material", "gamma_n", 0, kInf, false, [](Config& c) -> double& { return c.material.contact.gamma_n; }));
    v.push_back(number("material", "gamma_t", 0, kInf, false, [](Config& c) -> double& { return c.material.contact.gamma_t; }));
    v.push_back(number("material", "mu", 0, 100, false, [](Config& c) -> double& { return c.material.contact.mu; }));
    v.push_back(boolean("material", "limit_damping", [](Config& c) -> bool& { return c.material.contact.limit_damping; }));
    v.push_back(number("material", "density", 0, kInf, true, [](Config& c) -> double& { return c.material.density; }));
    {
      Field f{"material", "inertia", "\"sphere\" or \"disc\"", {}, {}};
      f.read = [](Config& c, const toml::node& n, const std::string& w) {
        if (!n.is_string()) bad(w, show(n), "\"sphere\" or \"disc\"");
        try {
          c.material.inertia = integrate::parse_inertia(*n.value<std::string>());
        } catch (const Error&) {
          bad(w, show(n), "\"sphere\" (I = 2/5 m r^2, LAMMPS's default) or \"disc\" (I = 1/2 m r^2)");
        }
      };
      f.write = [](const Config& c, toml::table& t) { t.insert_or_assign("inertia", integrate::to_string(c.material.inertia)); };
      v.push_back(f);
    }
    // [bed]
    // A box beyond 1e6 d would allocate its wall and cells before any geometry check.
    v.push_back(number("bed", "width", 0, 1e6, true, [](Config& c) -> double& { return c.bed.width; }));
    v.push_back(integer<int>("bed", "grains", 1, 100'000'000, [](Config& c) -> int& { return c.bed.grains; }));
    v.push_back(number("bed", "diameter_min", 0, kInf, true, [](Config& c) -> double& { return c.bed.diameter_min; }));
    v.push_back(number("bed", "diameter_max", 0, kInf, true, [](Config& c) -> double& { return c.bed.diameter_max; }));
    v.push_back(number("bed", "wall_diameter", 0, kInf, true, [](Config& c) -> double& { return c.bed.wall_diameter; }));
    v.push_back(number("bed", "packing_fraction", 0.1, 0.907, false, [](Config& c) -> double& { return c.bed.packing_fraction; }));
    v.push_back(number("bed", "pour_spacing", 1.05, 10, false, [](Config& c) -> double& { return c.bed.pour_spacing; }));
    v.push_back(number("bed", "settle_ke", 0, kInf, true, [](Config& c) -> double& { return c.bed.settle_ke; }));
    v.push_back(number("bed", "settle_check", 0, kInf, true, [](Config& c) -> double& { return c.bed.settle_check; }));
    v.push_back(number("bed", "settle_window", 0, kInf, false, [](Config& c) -> double& { return c.bed.settle_window; }));
    v.push_back(number("bed", "settle_max_time", 0, kInf, true, [](Config& c) -> double& { return c.bed.settle_max_time; }));
    v.push_back(number("bed", "settle_damping", 0, 1e3, false, [](Config& c) -> double& { return c.bed.settle_damping; }));
    v.push_back(number("bed", "settle_damping_from", 0, kInf, false, [](Config& c) -> double& { return c.bed.settle_damping_from; }));
    v.push_back(number("bed", "settle_damping_until", 0, kInf, false, [](Config& c) -> double& { return c.bed.settle_damping_until; }));
    v.push_back(number("bed", "insert_damping", 0, 1e3, false, [](Config& c) -> double& { return c.bed.insert_damping; }));
    v.push_back(number("bed", "insert_damping_from", 0, kInf, false, [](Config& c) -> double& { return c.bed.insert_damping_from; }));
    v.push_back(number("bed", "insert_damping_until", 0, kInf, false, [](Config& c) -> double& { return c.bed.insert_damping_until; }));
    v.push_back(boolean("bed", "allow_unsettled", [](Config& c) -> bool& { return c.bed.allow_unsettled; }));
    v.push_back(choice<Placement>("bed", "placement", {{"poured", Placement::Poured}, {"inserted", Placement::Inserted}},
                                  [](Config& c) -> Placement& { return c.bed.placement; }));
    v.push_back(string("bed", "file", {}, true, [](Config& c) -> std::string& { return c.bed.file; }));
    v.push_back(string("bed", "cache", {}, true, [](Config& c) -> std::string& { return c.bed.cache; }));
    // [intruder]
    v.push_back(string("intruder", "shape", {"S1", "S2", "S3", "S4", "S5", "S6", "S7"}, false,
                       [](Config& c) -> std::string& { return c.intruder.shape; }));
    v.push_back(choice<body::SurfaceKind>("intruder", "surface",
                                          {{"particles", body::SurfaceKind::Particles}, {"exact", body::SurfaceKind::Exact}},
                                          [](Config& c) -> body::SurfaceKind& { return c.intruder.surface; }));
    v.push_back(number("intruder", "surface_diameter", 0, kInf, true, [](Config& c) -> double& { return c.intruder.surface_diameter; }));
    v.push_back(number("intruder", "corner_radius", 0, kInf, true, [](Config& c) -> double& { return c.intruder.corner_radius; }));
    v.push_back(optional_number("intruder", "length_x", 1e-6, kInf, [](Config& c) -> std::optional<double>& { return c.intruder.length_x; }));
    v.push_back(optional_number("intruder", "length_y", 1e-6, kInf, [](Config& c) -> std::optional<double>& { return c.intruder.length_y; }));
    v.push_back(number("intruder", "depth", 0, kInf, false, [](Config& c) -> double& { return c.intruder.depth; }));
    v.push_back(optional_number("intruder", "y", 0, kInf, [](Config& c) -> std::optional<double>& { return c.intruder.y; }));
    v.push_back(optional_number("intruder", "x", 0, kInf, [](Config& c) -> std::optional<double>& { return c.intruder.x; }));
    v.push_back(number("intruder", "velocity", 0, kMaxVelocity, true, [](Config& c) -> double& { return c.intruder.velocity; }));
    v.push_back(number("intruder", "travel", 0, kInf, true, [](Config& c) -> double& { return c.intruder.travel; }));
    v.push_back(number("intruder", "target_error", 0, 1, false, [](Config& c) -> double& { return c.intruder.target_error; }));
    v.push_back(number("intruder", "min_travel", 0, kInf, false, [](Config& c) -> double& { return c.intruder.min_travel; }));
    v.push_back(number("intruder", "check_travel", 0, kInf, true, [](Config& c) -> double& { return c.intruder.check_travel; }));
    // [time]
    v.push_back(number("time", "dt", 0, 1, false, [](Config& c) -> double& { return c.time.dt; }));
    v.push_back(number("time", "contact_steps", 5, 1e6, false, [](Config& c) -> double& { return c.time.contact_steps; }));
    v.push_back(number("time", "impact_margin", 0, 1000, false, [](Config& c) -> double& { return c.time.impact_margin; }));
    v.push_back(number("time", "skin", 1e-3, 10, false, [](Config& c) -> double& { return c.time.skin; }));
    v.push_back(number("time", "gravity", 0, 10, false, [](Config& c) -> double& { return c.time.gravity; }));
    v.push_back(number("time", "max_overlap", 0.01, 1, false, [](Config& c) -> double& { return c.time.max_overlap; }));
    // [output]
    v.push_back(number("output", "sample_interval", 0, kInf, true, [](Config& c) -> double& { return c.output.sample_interval; }));
    v.push_back(integer<int>("output", "dump_every", 0, 1'000'000'000, [](Config& c) -> int& { return c.output.dump_every; }));
    v.push_back(integer<int>("output", "vtk_every", 0, 1'000'000'000, [](Config& c) -> int& { return c.output.vtk_every; }));
    v.push_back(integer<int>("output", "contacts_every", 0, 1'000'000'000, [](Config& c) -> int& { return c.output.contacts_every; }));
    v.push_back(number("output", "checkpoint_every", 0, kInf, false, [](Config& c) -> double& { return c.output.checkpoint_every; }));
    v.push_back(integer<std::int64_t>("output", "checkpoint_steps", 0, std::numeric_limits<std::int64_t>::max(),
                                      [](Config& c) -> std::int64_t& { return c.output.checkpoint_steps; }));
    v.push_back(integer<int>("output", "theta_bins", 4, 100000, [](Config& c) -> int& { return c.output.theta_bins; }));
    v.push_back(integer<int>("output", "stats_bin", 1, 1'000'000, [](Config& c) -> int& { return c.output.stats_bin; }));
    v.push_back(choice<Gzip>("output", "gzip", {{"auto", Gzip::Auto}, {"yes", Gzip::Yes}, {"no", Gzip::No}},
                             [](Config& c) -> Gzip& { return c.output.gzip; }));
    v.push_back(number("output", "progress_every", 0, kInf, false, [](Config& c) -> double& { return c.output.progress_every; }));
    // [fields]
    v.push_back(integer<int>("fields", "every", 0, 1'000'000'000, [](Config& c) -> int& { return c.fields.every; }));
    v.push_back(number("fields", "x_min", -1e6, 1e6, false, [](Config& c) -> double& { return c.fields.x_min; }));
    v.push_back(number("fields", "x_max", -1e6, 1e6, false, [](Config& c) -> double& { return c.fields.x_max; }));
    v.push_back(number("fields", "y_min", -1e6, 1e6, false, [](Config& c) -> double& { return c.fields.y_min; }));
    v.push_back(number("fields", "y_max", -1e6, 1e6, false, [](Config& c) -> double& { return c.fields.y_max; }));
    v.push_back(number("fields", "spacing", 1e-3, 1e3, false, [](Config& c) -> double& { return c.fields.spacing; }));
    v.push_back(choice<FieldKernel>("fields", "kernel", {{"gaussian", FieldKernel::Gaussian}, {"lucy", FieldKernel::Lucy}},
                                    [](Config& c) -> FieldKernel& { return c.fields.kernel; }));
    v.push_back(number("fields", "width", 1e-3, 1e3, false, [](Config& c) -> double& { return c.fields.width; }));
    v.push_back(integer<int>("fields", "blocks", 2, 1000, [](Config& c) -> int& { return c.fields.blocks; }));
    return v;
  }();
  return all;
}

std::vector<std::string> section_names() {
  std::vector<std::string> s;
  for (const auto& f : fields())
    if (std::find(s.begin(), s.end(), f.section) == s.end()) s.push_back(f.section);
  return s;
}

std::string unknown_message(const std::string& source, const std::string& what, const std::string& name,
                            const std::string& suggestion, const std::vector<std::string>& valid) {
  std::string msg = fmt::format("{}: unknown {} '{}'", source, what, name);
  if (!suggestion.empty()) msg += fmt::format(" (did you mean '{}'?)", suggestion);
  msg += "; valid:";
  for (const auto& v : valid) msg += " " + v;
  return msg;
}

// A run name becomes a directory (runs/<name>): one path component, no way out.
bool is_run_name(const std::string& n) {
  return !n.empty() && n != "." && n != ".." && std::all_of(n.begin(), n.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.';
  });
}

void check_fields(const Config& c, const std::string& src) {
  const auto& f = c.fields;
  if (!(f.x_min < f.x_max) || !(f.y_min < f.y_max))
    throw Error(fmt::format("{}: fields.x_min = {}, fields.x_max = {}, fields.y_min = {}, fields.y_max = {}: expected "
                            "x_min < x_max and y_min < y_max",
                            src, f.x_min, f.x_max, f.y_min, f.y_max));
  const double points = ((f.x_max - f.x_min) / f.spacing + 1) * ((f.y_max - f.y_min) / f.spacing + 1);
  if (f.every > 0 && points > 1e6)
    throw Error(fmt::format("{}: fields.spacing = {} over the grid makes {:.3g} points, more than 1e6 (each kept in "
                            "fields.blocks = {} blocks of 13 sums): use a larger spacing or a smaller grid",
                            src, f.spacing, points, f.blocks));
}

void check_consistency(const Config& c, const std::string& src) {
  check_fields(c, src);
  if (c.bed.settle_damping > 0 && !(c.bed.settle_damping_from < c.bed.settle_damping_until))
    throw Error(fmt::format("{}: bed.settle_damping_from = {} is not before bed.settle_damping_until = {}: the damping "
                            "needs a window of time to act in",
                            src, c.bed.settle_damping_from, c.bed.settle_damping_until));
  if (c.bed.insert_damping > 0 && !(c.bed.insert_damping_from < c.bed.insert_damping_until))
    throw Error(fmt::format("{}: bed.insert_damping_from = {} is not before bed.insert_damping_until = {}: the damping "
                            "needs a window of time to act in",
                            src, c.bed.insert_damping_from, c.bed.insert_damping_until));
  if (!is_run_name(c.run.name))
    throw Error(fmt::format("{}: run.name = \"{}\": expected a name of letters, digits and _ - . (it names the run's "
                            "directory runs/<name>; give run.output for another place)",
                            src, c.run.name));
  if (c.bed.diameter_min > c.bed.diameter_max)
    throw Error(fmt::format("{}: bed.diameter_min = {} is larger than bed.diameter_max = {}", src,
                            c.bed.diameter_min, c.bed.diameter_max));
  if (c.time.dt > 0 && c.output.sample_interval < c.time.dt)
    throw Error(fmt::format("{}: output.sample_interval = {} is shorter than time.dt = {}", src,
                            c.output.sample_interval, c.time.dt));
  if (c.intruder.min_travel > c.intruder.travel)
    throw Error(fmt::format("{}: intruder.min_travel = {} is longer than intruder.travel = {} (the maximum distance)",
                            src, c.intruder.min_travel, c.intruder.travel));
  if (c.bed.width / c.bed.wall_diameter > 1e7)
    throw Error(fmt::format("{}: bed.wall_diameter = {} in bed.width = {} makes {:.3g} wall disks, more than 1e7", src,
                            c.bed.wall_diameter, c.bed.width, c.bed.width / c.bed.wall_diameter));
  // The periodic cell grid needs 3 cells across, each at least the largest
  // disk's diameter plus the skin.
  const double cell = std::max({c.bed.diameter_max, c.bed.wall_diameter, c.intruder.surface_diameter}) + c.time.skin;
  if (c.bed.width < 3 * cell)
    throw Error(fmt::format("{}: bed.width = {} is less than 3 neighbour cells of {:.4g} (the largest of "
                            "bed.diameter_max, bed.wall_diameter and intruder.surface_diameter, plus time.skin)",
                            src, c.bed.width, cell));
  if (c.intruder.x && *c.intruder.x >= c.bed.width)
    throw Error(fmt::format("{}: intruder.x = {} is outside the box [0, bed.width = {})", src, *c.intruder.x,
                            c.bed.width));
}

}  // namespace

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string nearest(const std::string& word, const std::vector<std::string>& names) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& n : names) {
    const std::size_t d = edit_distance(word, n);
    if (d < best_d) {
      best_d = d;
      best = n;
    }
  }
  return best_d <= std::max<std::size_t>(2, word.size() / 2) ? best : std::string{};
}

Config parse_config(const std::string& text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw Error(fmt::format("{}:{}:{}: invalid TOML: {}", source, e.source().begin.line, e.source().begin.column,
                            e.description()));
  }
  Config c;
  c.source = source;
  const auto sections = section_names();
  for (auto&& [skey, snode] : root) {
    const std::string sname(skey.str());
    const bool known = std::find(sections.begin(), sections.end(), sname) != sections.end();
    if (known && !snode.is_table()) throw Error(fmt::format("{}: '{}' must be a table ([{}])", source, sname, sname));
    if (!snode.is_table()) {
      // A key outside any section: say which section has it.
      std::string where;
      for (const auto& f : fields())
        if (f.key == sname) where += (where.empty() ? "" : ", ") + fmt::format("[{}] {}", f.section, f.key);
      throw Error(fmt::format("{}: key '{}' is outside any section{}", source, sname,
                              where.empty() ? "; every key belongs to a section such as [intruder]"
                                            : fmt::format(" (did you mean {}?)", where)));
    }
    if (std::find(sections.begin(), sections.end(), sname) == sections.end())
      throw Error(unknown_message(source, "section", sname, nearest(sname, sections), sections));
    const auto* table = snode.as_table();
    if (!table) throw Error(fmt::format("{}: '{}' must be a table ([{}])", source, sname, sname));
    std::vector<std::string> keys;
    for (const auto& f : fields())
      if (f.section == sname) keys.push_back(f.key);
    for (auto&& [kkey, knode] : *table) {
      const std::string kname(kkey.str());
      const auto it = std::find_if(fields().begin(), fields().end(),
                                   [&](const Field& f) { return f.section == sname && f.key == kname; });
      if (it == fields().end())
        throw Error(unknown_message(source, "key", sname + "." + kname, nearest(kname, keys).empty() ? "" : sname + "." + nearest(kname, keys), keys));
      it->read(c, knode, fmt::format("{}: {}.{}", source, sname, kname));
    }
  }
  check_consistency(c, source);
  return c;
}

Config load_config(const std::filesystem::path& file) {
  // A directory reads as an empty file (every default), a device forever:
  // only a regular file of a configuration's size is one.
  std::error_code ec;
  const auto st = std::filesystem::status(file, ec);
  if (std::filesystem::is_directory(st))
    throw Error(fmt::format("'{}' is a directory, not a configuration file", file.string()));
  if (std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
    throw Error(fmt::format("'{}' is not a regular file (a device or a pipe?), not a configuration file", file.string()));
  if (std::filesystem::exists(st) && std::filesystem::file_size(file, ec) > (std::uintmax_t{16} << 20))
    throw Error(fmt::format("'{}' is larger than 16 MiB: not a configuration file", file.string()));
  std::ifstream in(file);
  if (!in) throw Error(fmt::format("cannot open configuration file '{}'", file.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_config(ss.str(), file.string());
}

void set_run_threads(Config& c, long long threads, const std::string& what) {
  if (threads < 0 || threads > kMaxThreads)
    throw Error(fmt::format("{} = {}: expected an integer in [0, {}] (OpenMP threads, as run.threads; 0: all cores)",
                            what, threads, kMaxThreads));
  c.run.threads = static_cast<int>(threads);
}

namespace {
// "section.key" -> its value's text, as to_toml writes them.
std::vector<std::pair<std::string, std::string>> resolved_values(const Config& c) {
  std::vector<std::pair<std::string, std::string>> out;
  std::istringstream in(to_toml(c));
  std::string line, section;
  while (std::getline(in, line)) {
    if (line.size() > 2 && line.front() == '[') section = line.substr(1, line.find(']') - 1);
    const auto eq = line.find(" = ");
    if (line.empty() || line.front() == '#' || line.front() == '[' || eq == std::string::npos) continue;
    out.emplace_back(section + "." + line.substr(0, eq), line.substr(eq + 3));
  }
  return out;
}
}  // namespace

std::vector<std::string> differing_keys(const Config& a, const Config& b) {
  const auto va = resolved_values(a), vb = resolved_values(b);
  const auto value_in = [](const auto& values, const std::string& key) -> const std::string* {
    for (const auto& kv : values)
      if (kv.first == key) return &kv.second;
    return nullptr;
  };
  std::vector<std::string> keys;
  for (const auto& kv : va)
    if (const auto* v = value_in(vb, kv.first); v == nullptr || *v != kv.second) keys.push_back(kv.first);
  for (const auto& kv : vb)
    if (value_in(va, kv.first) == nullptr) keys.push_back(kv.first);
  return keys;
}

std::string to_toml(const Config& c) {
  // Written by hand (not toml++'s printer) so numbers take their shortest
  // round-trip form: mu = 0.1, not 0.10000000000000001.
  std::string out = "# dragdem resolved configuration: every key, defaults filled in\n";
  for (const auto& s : section_names()) {
    toml::table t;
    for (const auto& f : fields())
      if (f.section == s) f.write(c, t);
    out += fmt::format("\n[{}]\n", s);
    for (const auto& f : fields())
      if (f.section == s && t.contains(f.key)) out += fmt::format("{} = {}\n", f.key, show(*t.get(f.key)));
  }
  return out;
}

namespace {

// One `section.key=value` of --set, checked and parsed: the value as TOML (a
// bare word is taken as a string) in a one-entry table under "v".
struct Assignment {
  std::string section, key;
  toml::table value;
};

Assignment parse_assignment(const std::string& assignment) {
  const std::string what = "--set " + assignment;
  const auto eq = assignment.find('=');
  const auto dot = assignment.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq || assignment.find('\n') != std::string::npos)
    throw Error(fmt::format("{}: expected section.key=value on one line, e.g. --set intruder.velocity=5", what));
  Assignment a{assignment.substr(0, dot), assignment.substr(dot + 1, eq - dot - 1), {}};
  const std::string value = assignment.substr(eq + 1);
  auto is_name = [](const std::string& w) {
    return !w.empty() && std::all_of(w.begin(), w.end(), [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'; });
  };
  if (!is_name(a.section) || !is_name(a.key))
    throw Error(fmt::format("{}: '{}.{}' is not a section.key name (letters, digits and _ only)", what, a.section, a.key));
  const auto names = section_names();
  if (std::find(names.begin(), names.end(), a.section) == names.end())
    throw Error(unknown_message(what, "section", a.section, nearest(a.section, names), names));
  try {
    a.value = toml::parse(fmt::format("v = {}\n", value));
  } catch (const toml::parse_error&) {
    if (value.find_first_of("\"\\") != std::string::npos)
      throw Error(fmt::format("{}: the value {} is not a valid TOML value", what, value));
    try {
      a.value = toml::parse(fmt::format("v = \"{}\"\n", value));
    } catch (const toml::parse_error&) {
      throw Error(fmt::format("{}: the value {} is not a valid TOML value", what, value));
    }
  }
  return a;
}

}  // namespace

void apply_overrides(Config& c, const std::vector<std::string>& assignments) {
  if (assignments.empty()) return;
  auto base = toml::parse(to_toml(c));
  std::string what;
  for (const auto& s : assignments) {
    auto a = parse_assignment(s);
    base[a.section].as_table()->insert_or_assign(a.key, *a.value.get("v"));
    what += (what.empty() ? "" : ", ") + ("--set " + s);
  }
  // Validated once, with every override in place: the order of --set does
  // not matter, as in a file.
  std::ostringstream os;
  os << base;
  const std::string src = c.source;
  c = parse_config(os.str(), src + " with " + what);
  c.source = src;
}

void apply_override(Config& c, const std::string& assignment) { apply_overrides(c, {assignment}); }

}  // namespace dragdem::config

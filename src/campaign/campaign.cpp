#include "campaign/campaign.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "body/shapes.hpp"
#include "core/error.hpp"
#include "fmt/format.h"
#include "nlohmann/json.hpp"
#include "config/time_step.hpp"
#include "run/bed.hpp"
#include "run/run_checks.hpp"
#include "run/drag_run.hpp"
#include "scene/scene.hpp"
#include "toml++/toml.h"

namespace fs = std::filesystem;

namespace dragdem::campaign {
namespace {

const std::vector<std::string> kSections = {"campaign", "base", "grid", "analysis"};
const std::vector<std::string> kCampaignKeys = {"name", "output", "jobs", "threads_per_case", "replicas",
                                                "replicas_vary", "retry_failed", "reuse", "order"};
const std::vector<std::string> kGridKeys = {"name", "series", "shapes", "mu", "velocities", "depths", "base"};
const std::vector<std::string> kAnalysisKeys = {"regime1", "regime2", "regime3", "nsat"};
const std::vector<std::string> kShapes = {"S1", "S2", "S3", "S4", "S5", "S6", "S7"};

// Keys of a run configuration that the campaign sets for each case.
const std::map<std::string, std::string> kGridOwned = {
    {"intruder.shape", "each [[grid]]'s shapes"},
    {"material.mu", "each [[grid]]'s mu"},
    {"intruder.velocity", "each [[grid]]'s velocities"},
    {"intruder.depth", "each [[grid]]'s depths"},
    {"intruder.y", "each [[grid]]'s depths (a case is placed by its depth below the free surface)"},
    {"run.name", "the sweep (one name per case)"},
    {"run.output", "the sweep (each case gets its directory under campaign.output)"},
    {"run.threads", "campaign.threads_per_case"},
};

// A value as a TOML literal, numbers in their shortest round-trip form.
std::string literal(const toml::node& n) {
  if (n.is_floating_point()) {
    std::string t = fmt::format("{}", *n.value<double>());
    if (t.find_first_of(".eEn") == std::string::npos) t += ".0";
    return t;
  }
  if (n.is_integer()) return fmt::format("{}", *n.value<std::int64_t>());
  if (n.is_boolean()) return *n.value<bool>() ? "true" : "false";
  if (n.is_string()) {
    std::string t = "\"";
    const std::string v = *n.value<std::string>();  // a copy: the optional is a temporary
    for (char ch : v) {
      if (ch == '"' || ch == '\\') t += '\\';
      if (ch == '\n') {
        t += "\\n";
        continue;
      }
      t += ch;
    }
    return t + "\"";
  }
  if (n.is_array()) {
    std::string s = "[";
    for (std::size_t i = 0; i < n.as_array()->size(); ++i) s += (i ? ", " : "") + literal((*n.as_array())[i]);
    return s + "]";
  }
  if (n.is_table()) {
    std::string s = "{";
    bool first = true;
    for (auto&& [k, v] : *n.as_table()) {
      s += (first ? "" : ", ") + std::string(k.str()) + " = " + literal(v);
      first = false;
    }
    return s + "}";
  }
  std::ostringstream os;
  n.visit([&](auto&& v) { os << v; });
  return os.str();
}

[[noreturn]] void bad(const std::string& where, const toml::node& n, const std::string& expect) {
  throw Error(fmt::format("{} = {}: expected {}", where, literal(n), expect));
}

[[noreturn]] void unknown(const std::string& where, const std::string& what, const std::string& name,
                          const std::vector<std::string>& valid) {
  std::string msg = fmt::format("{}: unknown {} '{}'", where, what, name);
  if (auto s = config::nearest(name, valid); !s.empty()) msg += fmt::format(" (did you mean '{}'?)", s);
  msg += "; valid:";
  for (const auto& v : valid) msg += " " + v;
  throw Error(msg);
}

void check_keys(const toml::table& t, const std::string& where, const std::vector<std::string>& valid) {
  for (auto&& [k, v] : t) {
    const std::string name(k.str());
    if (std::find(valid.begin(), valid.end(), name) == valid.end()) unknown(where, "key", name, valid);
  }
}

std::int64_t read_int(const toml::node& n, const std::string& where, std::int64_t lo, std::int64_t hi,
                      const std::string& extra = "") {
  const std::string expect = fmt::format("an integer in [{}, {}]{}", lo, hi, extra);
  if (!n.is_integer()) bad(where, n, expect);
  const auto v = *n.value<std::int64_t>();
  if (v < lo || v > hi) bad(where, n, expect);
  return v;
}

std::string read_string(const toml::node& n, const std::string& where) {
  if (!n.is_string() || n.value<std::string>()->empty()) bad(where, n, "a non-empty string");
  return *n.value<std::string>();
}

bool safe_name(const std::string& s) {
  return !s.empty() && s != "." && s != ".." && s.size() <= 100 &&
         std::all_of(s.begin(), s.end(), [](char ch) {
           return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.';
         });
}

std::string read_name(const toml::node& n, const std::string& where) {
  const auto s = read_string(n, where);
  if (!safe_name(s)) bad(where, n, "a name of letters, digits, '_', '-' and '.' (it names directories)");
  return s;
}

const toml::array& read_array(const toml::node& n, const std::string& where, const std::string& of) {
  if (!n.is_array()) bad(where, n, "a non-empty array of " + of);
  const auto& a = *n.as_array();
  if (a.empty())
    throw Error(fmt::format("{} = []: the grid is empty; expected a non-empty array of {}", where, of));
  return a;
}

double number_of(const toml::node& n, const std::string& where, const std::string& expect) {
  if (n.is_floating_point()) return *n.value<double>();
  if (n.is_integer()) return static_cast<double>(*n.value<std::int64_t>());
  bad(where, n, expect);
}

std::vector<double> read_numbers(const toml::node& n, const std::string& where, const std::string& what,
                                 double lo, double hi, bool lo_open) {
  const std::string expect = fmt::format("{} in {}{}, {}]", what, lo_open ? "(" : "[", lo, hi);
  const auto& a = read_array(n, where, expect + "s");
  std::vector<double> out;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::string w = fmt::format("{}[{}]", where, i);
    const double v = number_of(a[i], w, expect);
    if (!std::isfinite(v) || (lo_open ? !(v > lo) : !(v >= lo)) || v > hi) bad(w, a[i], expect);
    if (std::find(out.begin(), out.end(), v) != out.end())
      throw Error(fmt::format("{} = {}: the value appears twice in {}", w, literal(a[i]), where));
    out.push_back(v);
  }
  return out;
}

std::array<double, 2> read_bounds(const toml::node& n, const std::string& where) {
  const std::string expect = "a pair of velocities [lo, hi] with 0 <= lo < hi";
  if (!n.is_array() || n.as_array()->size() != 2) bad(where, n, expect);
  const auto& a = *n.as_array();
  const double lo = number_of(a[0], where, expect), hi = number_of(a[1], where, expect);
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo < 0 || !(lo < hi)) bad(where, n, expect);
  return {lo, hi};
}

// "section.key = value" lines of a run configuration table (sorted by toml::table's order).
void flatten(const toml::table& t, const std::string& prefix, std::vector<std::string>& lines) {
  for (auto&& [k, v] : t) {
    const std::string name = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (v.is_table() && prefix.empty()) flatten(*v.as_table(), name, lines);
    else lines.push_back(name + " = " + literal(v));
  }
}

void check_not_grid_owned(const toml::table& base, const std::string& src, const std::string& name) {
  for (auto&& [s, node] : base) {
    if (!node.is_table()) continue;
    for (auto&& [k, v] : *node.as_table()) {
      const std::string key = std::string(s.str()) + "." + std::string(k.str());
      if (auto it = kGridOwned.find(key); it != kGridOwned.end())
        throw Error(fmt::format("{}: {}.{} = {}: this key is set by {}; remove it from {}", src, name, key,
                                literal(v), it->second, name));
    }
  }
}

// `over`'s sections merged into `into`, key by key.
void merge(toml::table& into, const toml::table& over) {
  for (auto&& [s, node] : over) {
    auto* dst = into.get(s.str());
    if (dst && dst->is_table() && node.is_table()) {
      for (auto&& [k, v] : *node.as_table()) dst->as_table()->insert_or_assign(k, v);
    } else {
      into.insert_or_assign(s, node);
    }
  }
}

toml::table& section(toml::table& t, const std::string& name) {
  if (!t.contains(name)) t.insert(name, toml::table{});
  return *t.get(name)->as_table();
}

std::string toml_text(const toml::table& t) {
  std::ostringstream os;
  os << t << "\n";
  return os.str();
}

std::string num(double v) { return fmt::format("{}", v); }

fs::path resolve(const fs::path& dir, const std::string& p) {
  if (p.empty()) return {};
  const fs::path q(p);
  return (q.is_absolute() ? q : dir / q).lexically_normal();
}

// Pours (without settling) the bed a case needs, to catch a geometry that
// cannot work (an intruder below the wall, a box too narrow) before anything runs.
void check_geometry(const config::Config& c) {
  (void)scene::pour(run::bed_params(c), run::placement(c));
}

}  // namespace

std::string case_label(const Case& c) {
  return fmt::format("{} {} mu={} v={} h={} r{}", c.series, c.shape, num(c.mu), num(c.velocity), num(c.depth),
                     c.replica);
}

std::string analysis_json(const Analysis& a) {
  nlohmann::json j = {{"regime1", a.regime1}, {"regime2", a.regime2}, {"regime3", a.regime3}, {"nsat", a.nsat}};
  return j.dump();
}

namespace {

std::map<std::string, std::string> spec_values(const std::string& s) {
  std::map<std::string, std::string> m;
  std::istringstream in(s);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find(" = ");
    if (eq != std::string::npos) m[line.substr(0, eq)] = line.substr(eq + 3);
  }
  return m;
}

std::string value_in(const std::map<std::string, std::string>& m, const std::string& k) {
  const auto it = m.find(k);
  return it == m.end() ? "(not set)" : it->second;
}

}  // namespace

std::vector<std::string> spec_differing_keys(const std::string& stored, const std::string& current) {
  const auto a = spec_values(stored), b = spec_values(current);
  std::set<std::string> keys;
  for (const auto& [k, v] : a) keys.insert(k);
  for (const auto& [k, v] : b) keys.insert(k);
  std::vector<std::string> out;
  for (const auto& k : keys)
    if (value_in(a, k) != value_in(b, k)) out.push_back(k);
  return out;
}

std::string spec_difference(const std::string& stored, const std::string& current) {
  const auto a = spec_values(stored), b = spec_values(current);
  std::string out;
  for (const auto& k : spec_differing_keys(stored, current))
    out += fmt::format("{}{}: {} in the database, {} in the file", out.empty() ? "" : "; ", k, value_in(a, k),
                       value_in(b, k));
  return out;
}

Combined combine_replicas(const std::vector<double>& means, const std::vector<double>& errors) {
  Combined c;
  c.n = static_cast<int>(means.size());
  if (c.n == 0) return c;
  double sum = 0, err2 = 0;
  for (std::size_t i = 0; i < means.size(); ++i) {
    sum += means[i];
    if (i < errors.size()) err2 += errors[i] * errors[i];
  }
  const double n = c.n;
  c.mean = sum / n;
  c.err = std::sqrt(err2) / n;
  if (c.n >= 2) {
    double ss = 0;
    for (double m : means) ss += (m - c.mean) * (m - c.mean);
    c.err = std::max(c.err, std::sqrt(ss / (n - 1)) / std::sqrt(n));
  }
  return c;
}

namespace {

void check_sections(const toml::table& root, const std::string& src) {
  for (auto&& [k, node] : root) {
    const std::string name(k.str());
    if (std::find(kSections.begin(), kSections.end(), name) != kSections.end()) continue;
    if (!node.is_table() && !node.is_array_of_tables())
      throw Error(fmt::format("{}: key '{}' is outside any section; a campaign file has the sections [campaign], "
                              "[base], [[grid]] and [analysis]",
                              src, name));
    unknown(src, "section", name, kSections);
  }
}

// An array of paths, relative to the campaign file's directory.
std::vector<fs::path> read_paths(const toml::node& n, const std::string& where, const fs::path& dir) {
  const auto* a = n.as_array();
  if (!a) bad(where, n, "an array of paths, e.g. [\"../other/data/campaign.sqlite\"]");
  std::vector<fs::path> out;
  for (std::size_t i = 0; i < a->size(); ++i)
    out.push_back(resolve(dir, read_string(*a->get(i), fmt::format("{}[{}]", where, i))));
  return out;
}

// [campaign]; also resolves the output directory, which defaults by the name.
void read_campaign_section(const toml::table& root, const std::string& src, Campaign& cp) {
  std::string output;
  if (auto* n = root.get("campaign")) {
    if (!n->is_table()) throw Error(fmt::format("{}: 'campaign' must be a table ([campaign])", src));
    const auto& t = *n->as_table();
    check_keys(t, fmt::format("{}: [campaign]", src), kCampaignKeys);
    const auto w = [&](const char* key) { return fmt::format("{}: campaign.{}", src, key); };
    if (auto* v = t.get("name")) cp.name = read_name(*v, w("name"));
    if (auto* v = t.get("output")) output = read_string(*v, w("output"));
    if (auto* v = t.get("jobs"))
      cp.jobs = static_cast<int>(read_int(*v, w("jobs"), 0, 1024, " (0: the number of cores)"));
    if (auto* v = t.get("threads_per_case")) cp.threads_per_case = static_cast<int>(read_int(*v, w("threads_per_case"), 1, 1024));
    if (auto* v = t.get("replicas")) cp.replicas = static_cast<int>(read_int(*v, w("replicas"), 1, 1000));
    if (auto* v = t.get("replicas_vary")) {
      const auto o = v->is_string() ? *v->value<std::string>() : std::string();
      if (o == "seed") cp.replicas_vary = ReplicaVary::Seed;
      else if (o == "position") cp.replicas_vary = ReplicaVary::Position;
      else bad(w("replicas_vary"), *v, "\"seed\" (replica r pours its own bed with run.seed + r) or \"position\" (with "
               "bed.placement = \"inserted\": replica r is carved into the same shared bed r bed.width / replicas further along x)");
    }
    if (auto* v = t.get("retry_failed")) {
      if (!v->is_boolean()) bad(w("retry_failed"), *v, "true or false");
      cp.retry_failed = *v->value<bool>();
    }
    if (auto* v = t.get("reuse")) cp.reuse = read_paths(*v, w("reuse"), cp.dir);
    if (auto* v = t.get("order")) {
      const auto o = v->is_string() ? *v->value<std::string>() : std::string();
      if (o == "cost") cp.order = CaseOrder::Cost;
      else if (o == "grids") cp.order = CaseOrder::Grids;
      else bad(w("order"), *v, "\"cost\" (the most expensive case first) or \"grids\" (grid by grid, in the file's order)");
    }
  }
  if (!safe_name(cp.name))
    throw Error(fmt::format("{}: the campaign has no usable name (the file name '{}' is not one): set campaign.name",
                            src, cp.name));
  cp.output = resolve(cp.dir, output.empty() ? (fs::path("runs") / cp.name).string() : output);
}

void read_analysis_section(const toml::table& root, const std::string& src, Campaign& cp) {
  auto* n = root.get("analysis");
  if (!n) return;
  if (!n->is_table()) throw Error(fmt::format("{}: 'analysis' must be a table ([analysis])", src));
  const auto& t = *n->as_table();
  check_keys(t, fmt::format("{}: [analysis]", src), kAnalysisKeys);
  const auto w = [&](const char* key) { return fmt::format("{}: analysis.{}", src, key); };
  if (auto* v = t.get("regime1")) cp.analysis.regime1 = read_bounds(*v, w("regime1"));
  if (auto* v = t.get("regime2")) cp.analysis.regime2 = read_bounds(*v, w("regime2"));
  if (auto* v = t.get("regime3")) cp.analysis.regime3 = read_bounds(*v, w("regime3"));
  if (auto* v = t.get("nsat")) cp.analysis.nsat = read_bounds(*v, w("nsat"));
}

toml::table read_base(const toml::table& root, const std::string& src) {
  toml::table base;
  if (auto* n = root.get("base")) {
    if (!n->is_table()) throw Error(fmt::format("{}: 'base' must be a table ([base])", src));
    base = *n->as_table();
  }
  check_not_grid_owned(base, src, "base");
  return base;
}

std::vector<std::string> read_shapes(const toml::node& n, const std::string& kw) {
  std::vector<std::string> shapes;
  const auto& a = read_array(n, kw, "shapes (\"S1\" .. \"S7\")");
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::string iw = fmt::format("{}[{}]", kw, i);
    if (!a[i].is_string()) bad(iw, a[i], "a shape name, one of S1 S2 S3 S4 S5 S6 S7");
    const std::string s = *a[i].value<std::string>();
    if (std::find(kShapes.begin(), kShapes.end(), s) == kShapes.end()) {
      std::string msg = fmt::format("{} = \"{}\": unknown shape", iw, s);
      std::string up = s;
      for (auto& ch : up) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
      if (std::find(kShapes.begin(), kShapes.end(), up) != kShapes.end())
        msg += fmt::format(" (did you mean \"{}\"?)", up);
      throw Error(msg + "; expected one of S1 (square), S2 (rectangle), S3 (disk), S4, S5 (ellipses), S6, S7 "
                        "(triangles)");
    }
    if (std::find(shapes.begin(), shapes.end(), s) != shapes.end())
      throw Error(fmt::format("{} = \"{}\": the shape appears twice in {}", iw, s, kw));
    shapes.push_back(s);
  }
  return shapes;
}

std::vector<double> read_velocities(const toml::node& vn, const std::string& w) {
  // A negative velocity gets its own message: the drag is along +x only.
  if (vn.is_array())
    for (std::size_t i = 0; i < vn.as_array()->size(); ++i) {
      const auto& e = (*vn.as_array())[i];
      if ((e.is_floating_point() && *e.value<double>() <= 0) || (e.is_integer() && *e.value<std::int64_t>() <= 0))
        throw Error(fmt::format("{}.velocities[{}] = {}: a velocity must be > 0 (in sqrt(d g); the intruder is "
                                "dragged along +x, so give speeds, not signed velocities)",
                                w, i, literal(e)));
    }
  return read_numbers(vn, w + ".velocities", "a velocity", 0, 1000, true);
}

// One [[grid]]; its [grid.base] goes to `gb`. `names` holds the grid names so far.
Grid read_grid(const toml::table& t, std::size_t gi, const std::string& src, std::set<std::string>& names,
               toml::table& gb) {
  const std::string gw = fmt::format("{}: grid[{}]", src, gi);
  check_keys(t, gw, kGridKeys);
  Grid g;
  auto* nm = t.get("name");
  if (!nm) throw Error(fmt::format("{}: missing key 'name' (the series name, e.g. name = \"velocity\")", gw));
  g.name = read_name(*nm, gw + ".name");
  if (!names.insert(g.name).second)
    throw Error(fmt::format("{}.name = \"{}\": two grids have this name (grids of one series share their "
                            "series = \"...\", not their name)",
                            gw, g.name));
  g.series = g.name;
  if (auto* se = t.get("series")) g.series = read_name(*se, gw + ".series");
  const std::string w = fmt::format("{}: grid \"{}\"", src, g.name);
  for (const char* key : {"shapes", "mu", "velocities", "depths"})
    if (!t.contains(key)) throw Error(fmt::format("{}: missing key '{}'", w, key));
  g.shapes = read_shapes(*t.get("shapes"), w + ".shapes");
  g.mu = read_numbers(*t.get("mu"), w + ".mu", "a friction coefficient", 0, 100, false);
  g.velocities = read_velocities(*t.get("velocities"), w);
  g.depths = read_numbers(*t.get("depths"), w + ".depths", "a depth (free surface to centre, in d)", 0, 1e6, false);
  if (auto* b = t.get("base")) {
    if (!b->is_table()) throw Error(fmt::format("{}.base: expected a table ([grid.base] after its [[grid]])", w));
    gb = *b->as_table();
    check_not_grid_owned(gb, src, fmt::format("grid \"{}\".base", g.name));
  }
  return g;
}

// Every [[grid]] into cp.grids; returns their [grid.base] tables, one per grid.
std::vector<toml::table> read_grids(const toml::table& root, const std::string& src, Campaign& cp) {
  auto* gnode = root.get("grid");
  if (!gnode)
    throw Error(fmt::format("{}: no [[grid]]: a campaign needs at least one grid (name, shapes, mu, velocities, "
                            "depths)",
                            src));
  if (!gnode->is_array_of_tables() || gnode->as_array()->empty())
    throw Error(fmt::format("{}: 'grid' must be an array of tables: write each grid as [[grid]]", src));
  std::vector<toml::table> grid_bases;
  std::set<std::string> names;
  const auto& garr = *gnode->as_array();
  for (std::size_t gi = 0; gi < garr.size(); ++gi) {
    toml::table gb;
    cp.grids.push_back(read_grid(*garr[gi].as_table(), gi, src, names, gb));
    grid_bases.push_back(std::move(gb));
  }
  return grid_bases;
}

// The case's own keys over its grid's base. c.spec, the sorted "key = value"
// lines a resume compares, comes from this table: before the run name and the
// resolved paths, which depend on where the campaign file lies.
// Replica 0 keeps its grid's keys as they are, so that it is the same case
// (and can be taken through campaign.reuse) whichever way replicas vary.
toml::table case_table(const Case& c, const toml::table& gbase, const config::Config& gcfg, std::uint64_t base_seed,
                       const Campaign& cp) {
  toml::table t = gbase;
  section(t, "intruder").insert_or_assign("shape", c.shape);
  section(t, "material").insert_or_assign("mu", c.mu);
  section(t, "intruder").insert_or_assign("velocity", c.velocity);
  section(t, "intruder").insert_or_assign("depth", c.depth);
  const auto r = static_cast<std::uint64_t>(c.replica);
  if (cp.replicas_vary == ReplicaVary::Seed) {
    section(t, "run").insert_or_assign("seed", static_cast<std::int64_t>(base_seed + r));
  } else {
    section(t, "run").insert_or_assign("seed", static_cast<std::int64_t>(base_seed));
    const double w = gcfg.bed.width;
    const double x0 = gcfg.intruder.x.value_or(scene::default_start_x(w));
    if (r > 0) section(t, "intruder").insert_or_assign("x", std::fmod(x0 + static_cast<double>(r) * w / cp.replicas, w));
  }
  return t;
}

std::string spec_of(const toml::table& t) {
  std::vector<std::string> lines;
  flatten(t, "", lines);
  std::sort(lines.begin(), lines.end());
  std::string spec;
  for (const auto& l : lines) spec += l + "\n";
  return spec;
}

// What the case runs with: its own name, paths resolved against the campaign
// file; the first case's bed cache becomes the campaign's.
void configure_case(Case& c, toml::table t, Campaign& cp, const std::string& csrc) {
  section(t, "run").insert_or_assign("name", fmt::format("{}-{}-{}", cp.name, c.series,
                                                         fs::path(c.dir).filename().string()));
  auto& bed = section(t, "bed");
  const auto* cache = bed.get("cache");
  const bool own = cache == nullptr;
  const std::string cache_path = own ? (cp.output / "beds").string()
                                     : resolve(cp.dir, cache->value_or(std::string{})).string();
  bed.insert_or_assign("cache", cache_path);
  if (const auto* f = bed.get("file"); f && f->is_string() && !f->value<std::string>()->empty())
    bed.insert_or_assign("file", resolve(cp.dir, *f->value<std::string>()).string());
  c.config = config::parse_config(toml_text(t), csrc);
  c.config.source = csrc;
  c.config_toml = config::to_toml(c.config);
  c.bed_key = run::bed_key(c.config);
  if (!c.config.bed.cache.empty() && c.config.bed.file.empty())
    c.bed_file = (fs::path(c.config.bed.cache) / fmt::format("bed-{}.ckpt", c.bed_key)).string();
  if (!c.bed_file.empty() && c.config.bed.placement == config::Placement::Inserted)
    c.base_bed_file = run::base_bed_file(c.config).string();
  if (cp.beds.empty() && !c.config.bed.cache.empty()) {
    cp.beds = c.config.bed.cache;
    cp.own_beds = own;
  }
  // What `dragdem run` would refuse, refused here, case by case and before
  // any bed is poured (issue 34, defect 15): the message names the case.
  run::check_drag_config(c.config);
  const auto ts = config::choose_time_step(c.config, c.velocity + c.config.time.impact_margin);
  c.cost = c.config.intruder.travel / c.velocity / ts.dt * c.config.bed.grains;
}

// The pour's geometry checks depend on neither mu nor (much) the seed: one
// per geometry, and none where the bed is given or already cached.
void check_case_geometry(const Case& c, std::set<std::string>& checked, const std::string& csrc) {
  const auto& b = c.config.bed;
  const auto& in = c.config.intruder;
  const std::string geometry = fmt::format(
      "{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}", b.width, b.grains, b.diameter_min, b.diameter_max,
      b.wall_diameter, b.packing_fraction, b.pour_spacing, in.shape, in.length_x.value_or(-1),
      in.length_y.value_or(-1), in.surface_diameter, in.x.value_or(-1), in.y.value_or(-1), in.depth);
  if (c.config.bed.file.empty() && checked.insert(geometry).second && (c.bed_file.empty() || !fs::exists(c.bed_file))) {
    try {
      check_geometry(c.config);
    } catch (const Error& e) {
      throw Error(fmt::format("{}: {}", csrc, e.what()));
    }
  }
}

// The cases: every combination of each grid, times the replicas.
void expand_cases(Campaign& cp, const toml::table& base, const std::vector<toml::table>& grid_bases,
                  std::uint64_t base_seed, const std::string& src) {
  std::set<std::string> bed_checked;
  std::map<std::string, std::string> dirs;
  for (std::size_t gi = 0; gi < cp.grids.size(); ++gi) {
    const auto& g = cp.grids[gi];
    toml::table gbase = base;
    merge(gbase, grid_bases[gi]);
    const std::string gsrc = grid_bases[gi].empty() ? fmt::format("{} [base]", src)
                                                    : fmt::format("{} [base] with grid \"{}\".base", src, g.name);
    const auto gcfg = config::parse_config(toml_text(gbase), gsrc);
    if (cp.replicas_vary == ReplicaVary::Position && gcfg.bed.placement != config::Placement::Inserted)
      throw Error(fmt::format("{}: campaign.replicas_vary = \"position\" needs bed.placement = \"inserted\" (replicas "
                              "placed along one shared bed); a poured bed is poured anew for each replica anyway: "
                              "use replicas_vary = \"seed\"",
                              gsrc));
    for (const auto& shape : g.shapes)
      for (double mu : g.mu)
        for (double depth : g.depths)
          for (double v : g.velocities)
            for (int r = 0; r < cp.replicas; ++r) {
              Case c;
              c.series = g.series;
              c.grid = static_cast<int>(gi);
              c.shape = shape;
              c.mu = mu;
              c.velocity = v;
              c.depth = depth;
              c.replica = r;
              c.dir = (fs::path("cases") / g.series /
                       fmt::format("{}_mu{}_v{}_h{}_r{}", shape, num(mu), num(v), num(depth), r))
                          .string();
              const toml::table t = case_table(c, gbase, gcfg, base_seed, cp);
              c.spec = spec_of(t);
              const std::string csrc = fmt::format("{} (case {})", gsrc, case_label(c));
              configure_case(c, t, cp, csrc);
              check_case_geometry(c, bed_checked, csrc);
              if (auto [it, fresh] = dirs.emplace(c.dir, case_label(c)); !fresh)
                throw Error(fmt::format("{}: cases '{}' and '{}' would share the directory {}", src, it->second,
                                        case_label(c), c.dir));
              cp.cases.push_back(std::move(c));
            }
  }
}

}  // namespace

Campaign parse_campaign(const std::string& text, const fs::path& file) {
  const std::string src = file.string();
  toml::table root;
  try {
    root = toml::parse(text, src);
  } catch (const toml::parse_error& e) {
    throw Error(fmt::format("{}:{}:{}: invalid TOML: {}", src, e.source().begin.line, e.source().begin.column,
                            e.description()));
  }
  Campaign cp;
  cp.file = file;
  cp.dir = fs::absolute(file).lexically_normal().parent_path();
  cp.text = text;
  cp.name = file.stem().string();
  check_sections(root, src);
  read_campaign_section(root, src, cp);
  read_analysis_section(root, src, cp);
  const toml::table base = read_base(root, src);
  // [base] is validated on its own first, so its mistakes are named as [base]'s.
  const auto base_cfg = config::parse_config(toml_text(base), fmt::format("{} [base]", src));
  const std::vector<toml::table> grid_bases = read_grids(root, src, cp);
  expand_cases(cp, base, grid_bases, base_cfg.run.seed, src);
  if (cp.cases.size() > 1'000'000)
    throw Error(fmt::format("{}: {} cases: more than a sweep should hold; split the campaign", src, cp.cases.size()));
  return cp;
}

Campaign load_campaign(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(fmt::format("cannot open campaign file '{}'", file.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_campaign(ss.str(), file);
}

}  // namespace dragdem::campaign

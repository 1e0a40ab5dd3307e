#include "io/lammps_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numbers>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <unordered_map>

#include "core/error.hpp"
#include "core/printable.hpp"
#include "io/atomic_file.hpp"

namespace dragdem::io {

double lammps_sphere_mass(double diameter, double density) {
  // AtomVecSphere::data_atom_post: radius = 0.5 * diameter;
  // rmass *= 4.0*MY_PI/3.0 * radius*radius*radius;
  const double r = 0.5 * diameter;
  return density * (4.0 * std::numbers::pi / 3.0 * r * r * r);
}

double lammps_sphere_density(double diameter, double mass) {
  const double r = 0.5 * diameter;
  const double volume = 4.0 * std::numbers::pi / 3.0 * r * r * r;
  const double guess = mass / volume;
  if (guess * volume == mass || !std::isfinite(guess)) return guess;
  double up = guess, down = guess;
  for (int k = 0; k < 4; ++k) {
    up = std::nextafter(up, HUGE_VAL);
    down = std::nextafter(down, -HUGE_VAL);
    if (up * volume == mass) return up;
    if (down * volume == mass) return down;
  }
  return guess;
}

namespace {

// One line of the file: its number, the text before any '#', split into
// whitespace-separated tokens, and the text after '#'.
struct Line {
  std::size_t number = 0;
  std::vector<std::string_view> tokens;
  std::string_view comment;
};

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

bool is_number(std::string_view t) {
  double v = 0;
  return parse_double(t, v);
}

std::string join(const std::vector<std::string_view>& t, std::size_t from) {
  std::string s;
  for (std::size_t i = from; i < t.size(); ++i) {
    if (i > from) s += ' ';
    s += t[i];
  }
  return s;
}

// The section names LAMMPS's read_data knows (and so may write); any other
// non-numeric line is damage, not the start of a section.
bool is_section_name(const std::string& name) {
  static const std::set<std::string, std::less<>> kNames = {
      "Atoms",           "Velocities",      "Masses",           "Ellipsoids",          "Lines",
      "Triangles",       "Bodies",          "Bonds",            "Angles",              "Dihedrals",
      "Impropers",       "Pair Coeffs",     "PairIJ Coeffs",    "Bond Coeffs",         "Angle Coeffs",
      "Dihedral Coeffs", "Improper Coeffs", "BondBond Coeffs",  "BondAngle Coeffs",    "MiddleBondTorsion Coeffs",
      "EndBondTorsion Coeffs", "AngleTorsion Coeffs", "AngleAngleTorsion Coeffs", "BondBond13 Coeffs",
      "AngleAngle Coeffs"};
  return kNames.contains(name);
}

class Parser {
 public:
  Parser(const std::filesystem::path& path, const std::string& text) : path_(path) {
    std::size_t pos = 0, number = 0;
    while (pos < text.size()) {
      std::size_t eol = text.find('\n', pos);
      if (eol == std::string::npos) eol = text.size();
      std::string_view raw(text.data() + pos, eol - pos);
      pos = eol + 1;
      ++number;
      if (number == 1) {
        title_ = std::string(trim(raw));
        continue;
      }
      Line line;
      line.number = number;
      const auto hash = raw.find('#');
      if (hash != std::string_view::npos) {
        line.comment = trim(raw.substr(hash + 1));
        raw = raw.substr(0, hash);
      }
      line.tokens = split_ws(raw);
      if (!line.tokens.empty()) lines_.push_back(std::move(line));
    }
    last_line_ = number;
  }

  LammpsData parse();

 private:
  // What a message quotes of the file: escaped and cut, for a terminal.
  static std::string shown(std::string_view text) { return printable(text, 80); }
  [[noreturn]] void fail(std::size_t line, const std::string& what) const {
    throw Error(fmt::format("{}:{}: {}", path_.string(), line, what));
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(fmt::format("{}: {}", path_.string(), what));
  }
  [[noreturn]] void not_a_line(const Line& l, const char* expected) const {
    fail(l.number, fmt::format("'{}' is neither {} nor a section name of a LAMMPS data file", shown(join(l.tokens, 0)),
                               expected));
  }
  std::string truncated_hint(const Line& l) const {
    return l.number >= last_line_ ? " (truncated file?)" : "";
  }

  double number(const Line& l, std::size_t i, const char* name) const {
    double v = 0;
    if (!parse_double(l.tokens[i], v) || !std::isfinite(v))
      fail(l.number,
           fmt::format("column {} ({}): '{}' is not a finite number", i + 1, name, shown(l.tokens[i])));
    return v;
  }
  std::int64_t integer(const Line& l, std::size_t i, const char* name) const {
    std::int64_t v = 0;
    if (!parse_int64(l.tokens[i], v))
      fail(l.number,
           fmt::format("column {} ({}): '{}' is not an integer", i + 1, name, shown(l.tokens[i])));
    return v;
  }
  int small_integer(const Line& l, std::size_t i, const char* name) const {
    const std::int64_t v = integer(l, i, name);
    if (v < -(std::int64_t{1} << 30) || v > (std::int64_t{1} << 30))
      fail(l.number, fmt::format("column {} ({}): {} is out of range", i + 1, name, v));
    return static_cast<int>(v);
  }

  void header();
  void set_once(const Line& l, const std::string& key, std::vector<double> values);
  void atoms_section(const Line& head);
  void velocities_section(const Line& head);
  void skip_section();

  const std::filesystem::path& path_;
  std::string title_;
  std::vector<Line> lines_;
  std::size_t last_line_ = 0;
  std::size_t next_ = 0;  // index into lines_
  std::unordered_map<std::string, std::vector<double>> header_;
  std::optional<std::int64_t> natoms_;
  LammpsData data_{};
  bool have_atoms_ = false, have_velocities_ = false;
  std::size_t masses_line_ = 0;
  std::unordered_map<std::int64_t, std::size_t> index_of_id_;
};

void Parser::set_once(const Line& l, const std::string& key, std::vector<double> values) {
  const auto it = header_.find(key);
  if (it != header_.end() && it->second != values)
    fail(l.number, fmt::format("header keyword '{}' given twice with different values", shown(key)));
  header_[key] = std::move(values);
}

void Parser::header() {
  // Header keywords and how many numbers precede them. Those after the
  // first four must be zero for atom_style sphere (it has none of them).
  struct Keyword {
    std::string_view words;
    std::size_t values;
  };
  static constexpr Keyword kKeywords[] = {
      {"atoms", 1},      {"atom types", 1}, {"xlo xhi", 2},   {"ylo yhi", 2},   {"zlo zhi", 2},
      {"xy xz yz", 3},   {"bonds", 1},      {"angles", 1},    {"dihedrals", 1}, {"impropers", 1},
      {"ellipsoids", 1}, {"lines", 1},      {"triangles", 1}, {"bodies", 1}};
  while (next_ < lines_.size()) {
    const Line& l = lines_[next_];
    if (!is_number(l.tokens.front())) return;  // first section
    ++next_;
    const Keyword* match = nullptr;
    for (const Keyword& k : kKeywords) {
      const auto words = split_ws(k.words);
      if (l.tokens.size() <= words.size()) continue;
      if (std::equal(words.begin(), words.end(),
                     l.tokens.end() - static_cast<std::ptrdiff_t>(words.size()))) {
        match = &k;
        break;
      }
    }
    // Any other header keyword ("bond types", "extra bond per atom", ...)
    // says nothing that atom_style sphere needs.
    if (match == nullptr) continue;
    const std::string key(match->words);
    const std::size_t n = l.tokens.size() - split_ws(match->words).size();
    if (n != match->values)
      fail(l.number, fmt::format("header keyword '{}' needs {} value{}, found {}", key,
                                 match->values, match->values == 1 ? "" : "s", n));
    std::vector<double> v;
    for (std::size_t i = 0; i < n; ++i) v.push_back(number(l, i, key.c_str()));
    if (key == "atoms" || key == "atom types") {
      const std::int64_t count = integer(l, 0, key.c_str());
      if (count < (key == "atoms" ? 0 : 1) || count > (std::int64_t{1} << 40))
        fail(l.number, fmt::format("'{}': {} is out of range", key, count));
      if (key == "atom types" && count > (1 << 30))
        fail(l.number, fmt::format("'{}': {} is out of range", key, count));
      set_once(l, key, v);
      if (key == "atoms")
        natoms_ = count;
      else
        data_.atom_types = static_cast<int>(count);
    } else if (key == "xlo xhi" || key == "ylo yhi" || key == "zlo zhi") {
      if (!(v[0] < v[1]))
        fail(l.number,
             fmt::format("'{}': lower bound {} is not below upper bound {}", key, v[0], v[1]));
      set_once(l, key, v);
    } else if (key == "xy xz yz") {
      if (v[0] != 0 || v[1] != 0 || v[2] != 0)
        fail(l.number, "a triclinic box (non-zero 'xy xz yz') is not supported");
      set_once(l, key, v);
    } else if (v[0] != 0) {
      fail(l.number, fmt::format("'{} {}' contradicts atom_style sphere, which has no {}",
                                 l.tokens[0], key, key));
    }
  }
}

void Parser::skip_section() {
  while (next_ < lines_.size() && is_number(lines_[next_].tokens.front())) ++next_;
}

void Parser::atoms_section(const Line& head) {
  if (have_atoms_) fail(head.number, "a second Atoms section");
  have_atoms_ = true;
  if (!head.comment.empty()) {
    const auto words = split_ws(head.comment);
    if (words.front() != "sphere")
      fail(head.number, fmt::format("the Atoms section is for atom_style '{}'; only atom_style "
                                    "sphere is supported (columns: id type diameter density x "
                                    "y z [ix iy iz])",
                                    shown(head.comment)));
  }
  if (!natoms_) fail(head.number, "Atoms section before the header's 'N atoms' line");
  const auto n = static_cast<std::size_t>(*natoms_);
  // Reserve no more than the lines left could hold: a huge count in a small
  // (or hostile) file must fail as a count mismatch, not exhaust memory.
  data_.atoms.reserve(std::min(n, lines_.size() - std::min(lines_.size(), next_)));
  std::size_t columns = 0;
  while (data_.atoms.size() < n) {
    if (next_ >= lines_.size())
      fail(last_line_, fmt::format("file ends after {} of the {} atoms of the Atoms section "
                                   "(truncated file?)",
                                   data_.atoms.size(), n));
    const Line& l = lines_[next_];
    if (!is_number(l.tokens.front()) && l.tokens.size() < 7) {
      if (!is_section_name(join(l.tokens, 0))) not_a_line(l, "an atom line (id type diameter density x y z)");
      fail(l.number, fmt::format("the Atoms section has {} lines but the header says {} atoms "
                                 "(count mismatch)",
                                 data_.atoms.size(), n));
    }
    ++next_;
    if (columns == 0) {
      columns = l.tokens.size();
      // A section marked "# sphere" is atom_style sphere's by its own word: a
      // wrong column count there is a damaged line or a wrong comment, not another style.
      if ((columns != 7 && columns != 10) && !head.comment.empty())
        fail(l.number, fmt::format("the Atoms section is marked '# {}' but its first line has {} columns, where "
                                   "atom_style sphere has 7 (id type diameter density x y z) or 10 (with image "
                                   "flags ix iy iz): a damaged line, or another atom style under a wrong comment",
                                   shown(head.comment), columns));
      if (columns != 7 && columns != 10)
        fail(l.number, fmt::format("the Atoms section has {} columns; atom_style sphere has 7 (id type diameter "
                                   "density x y z) or 10 (with image flags ix iy iz): this file is of another atom "
                                   "style; only atom_style sphere is supported",
                                   columns));
    } else if (l.tokens.size() != columns) {
      fail(l.number, fmt::format("{} columns where the Atoms section has {}{}", l.tokens.size(),
                                 columns, truncated_hint(l)));
    }
    LammpsAtom a{};
    a.id = integer(l, 0, "id");
    if (a.id <= 0) fail(l.number, fmt::format("atom id {} is not positive", a.id));
    a.type = small_integer(l, 1, "type");
    if (a.type < 1 || a.type > data_.atom_types)
      fail(l.number, fmt::format("atom {}: type {} is outside 1..{} (the header's atom types)",
                                 a.id, a.type, data_.atom_types));
    a.diameter = number(l, 2, "diameter");
    if (!(a.diameter > 0))
      fail(l.number, fmt::format("atom {}: diameter {} must be positive", a.id, a.diameter));
    a.density = number(l, 3, "density");
    if (!(a.density > 0))
      fail(l.number, fmt::format("atom {}: density {} must be positive", a.id, a.density));
    a.mass = lammps_sphere_mass(a.diameter, a.density);
    if (!(a.mass > 0) || !std::isfinite(a.mass))
      fail(l.number, fmt::format("atom {}: diameter {} and density {} give the mass {}, which is not a finite "
                                 "positive number",
                                 a.id, a.diameter, a.density, a.mass));
    a.x = number(l, 4, "x");
    a.y = number(l, 5, "y");
    a.z = number(l, 6, "z");
    if (columns == 10) {
      a.ix = small_integer(l, 7, "ix");
      a.iy = small_integer(l, 8, "iy");
      a.iz = small_integer(l, 9, "iz");
    }
    const auto [it, fresh] = index_of_id_.emplace(a.id, data_.atoms.size());
    if (!fresh) fail(l.number, fmt::format("duplicate atom id {}", a.id));
    data_.atoms.push_back(a);
  }
  if (next_ < lines_.size() && is_number(lines_[next_].tokens.front()))
    fail(lines_[next_].number,
         fmt::format("more lines in the Atoms section than the {} atoms the header declares "
                     "(count mismatch)",
                     n));
}

void Parser::velocities_section(const Line& head) {
  if (!have_atoms_) fail(head.number, "Velocities section before the Atoms section");
  if (have_velocities_) fail(head.number, "a second Velocities section");
  have_velocities_ = true;
  const std::size_t n = data_.atoms.size();
  std::vector<bool> seen(n, false);
  std::size_t count = 0;
  while (count < n) {
    if (next_ >= lines_.size())
      fail(last_line_, fmt::format("file ends after {} of the {} lines of the Velocities "
                                   "section (truncated file?)",
                                   count, n));
    const Line& l = lines_[next_];
    if (!is_number(l.tokens.front()) && l.tokens.size() < 7) {
      if (!is_section_name(join(l.tokens, 0))) not_a_line(l, "a velocity line (id vx vy vz wx wy wz)");
      fail(l.number, fmt::format("the Velocities section has {} lines but there are {} atoms "
                                 "(count mismatch)",
                                 count, n));
    }
    ++next_;
    if (l.tokens.size() != 7)
      fail(l.number, fmt::format("{} columns in the Velocities section, expected 7 (id vx vy vz "
                                 "wx wy wz){}",
                                 l.tokens.size(), truncated_hint(l)));
    const std::int64_t id = integer(l, 0, "id");
    const auto it = index_of_id_.find(id);
    if (it == index_of_id_.end())
      fail(l.number,
           fmt::format("Velocities for atom id {}, which is not in the Atoms section", id));
    if (seen[it->second]) fail(l.number, fmt::format("duplicate atom id {} in Velocities", id));
    seen[it->second] = true;
    LammpsAtom& a = data_.atoms[it->second];
    a.vx = number(l, 1, "vx");
    a.vy = number(l, 2, "vy");
    a.vz = number(l, 3, "vz");
    a.wx = number(l, 4, "wx");
    a.wy = number(l, 5, "wy");
    a.wz = number(l, 6, "wz");
    ++count;
  }
  if (next_ < lines_.size() && is_number(lines_[next_].tokens.front()))
    fail(lines_[next_].number,
         fmt::format("more lines in the Velocities section than the {} atoms (count mismatch)", n));
}

LammpsData Parser::parse() {
  if (last_line_ == 0) fail("empty file: expected a LAMMPS data file");
  data_.title = title_;
  data_.atom_types = 0;
  data_.atom_style = "sphere";
  header();
  if (!natoms_) fail("the header has no 'N atoms' line (truncated or not a LAMMPS data file?)");
  if (*natoms_ > 0 && data_.atom_types == 0) fail("the header has no 'N atom types' line");
  for (const char* key : {"xlo xhi", "ylo yhi"})
    if (!header_.count(key)) fail(fmt::format("the header has no '{}' line", key));
  if (!header_.count("zlo zhi")) header_["zlo zhi"] = {-0.5, 0.5};
  data_.xlo = header_["xlo xhi"][0];
  data_.xhi = header_["xlo xhi"][1];
  data_.ylo = header_["ylo yhi"][0];
  data_.yhi = header_["ylo yhi"][1];
  data_.zlo = header_["zlo zhi"][0];
  data_.zhi = header_["zlo zhi"][1];

  while (next_ < lines_.size()) {
    const Line& head = lines_[next_++];
    const std::string name = join(head.tokens, 0);
    if (name == "Atoms") {
      atoms_section(head);
    } else if (name == "Velocities") {
      velocities_section(head);
    } else if (name == "Masses") {
      // Reported after the Atoms section, whose style error says more.
      if (masses_line_ == 0) masses_line_ = head.number;
      skip_section();
    } else if (is_section_name(name)) {
      skip_section();  // Pair Coeffs and the like: nothing atom_style sphere reads
    } else {
      fail(head.number, fmt::format("'{}' is not a section name of a LAMMPS data file (Atoms, Velocities, "
                                    "Pair Coeffs, ...)",
                                    shown(name)));
    }
  }
  if (masses_line_ != 0)
    fail(masses_line_,
         "a Masses section: atom_style sphere has per-atom masses from the "
         "density column, and LAMMPS rejects Masses for it");
  if (*natoms_ > 0 && !have_atoms_)
    fail(fmt::format("no Atoms section for the header's {} atoms (truncated file?)", *natoms_));
  return std::move(data_);
}

}  // namespace

LammpsData read_lammps_data(const std::filesystem::path& path) {
  const std::string text = read_file(path);
  Parser parser(path, text);
  return parser.parse();
}

void write_lammps_data(const std::filesystem::path& path, const LammpsData& data) {
  auto fail = [&](const std::string& what) {
    throw Error(fmt::format("cannot write LAMMPS data file '{}': {}", path.string(), what));
  };
  if (!data.atom_style.empty() && data.atom_style != "sphere")
    fail(fmt::format("atom_style '{}': only sphere is supported", data.atom_style));
  const double box[3][2] = {{data.xlo, data.xhi}, {data.ylo, data.yhi}, {data.zlo, data.zhi}};
  for (int d = 0; d < 3; ++d)
    if (!(std::isfinite(box[d][0]) && std::isfinite(box[d][1]) && box[d][0] < box[d][1]))
      fail(fmt::format("empty or invalid box along {}: [{}, {}]", "xyz"[d], box[d][0], box[d][1]));
  if (data.atom_types < 1) fail(fmt::format("atom_types is {}, must be >= 1", data.atom_types));

  std::unordered_map<std::int64_t, std::size_t> seen;
  seen.reserve(data.atoms.size());
  std::string title =
      data.title.empty() ? std::string("LAMMPS data file written by dragdem") : data.title;
  for (char& c : title)
    if (c == '\n' || c == '\r') c = ' ';

  std::string out;
  out.reserve(200 + data.atoms.size() * 220);
  auto it = std::back_inserter(out);
  fmt::format_to(it, "{}\n\n{} atoms\n{} atom types\n\n", title, data.atoms.size(),
                 data.atom_types);
  fmt::format_to(it, "{:.17g} {:.17g} xlo xhi\n{:.17g} {:.17g} ylo yhi\n{:.17g} {:.17g} zlo zhi\n",
                 data.xlo, data.xhi, data.ylo, data.yhi, data.zlo, data.zhi);
  out += "\nAtoms # sphere\n\n";
  for (const LammpsAtom& a : data.atoms) {
    if (a.id <= 0) fail(fmt::format("atom id {} is not positive", a.id));
    if (!seen.emplace(a.id, 0).second) fail(fmt::format("duplicate atom id {}", a.id));
    if (a.type < 1 || a.type > data.atom_types)
      fail(fmt::format("atom {}: type {} is outside 1..{}", a.id, a.type, data.atom_types));
    if (!(a.diameter > 0 && std::isfinite(a.diameter)))
      fail(fmt::format("atom {}: diameter {} must be positive", a.id, a.diameter));
    if (!(a.mass > 0 && std::isfinite(a.mass)))
      fail(fmt::format("atom {}: mass {} must be positive", a.id, a.mass));
    for (double v : {a.x, a.y, a.z, a.vx, a.vy, a.vz, a.wx, a.wy, a.wz})
      if (!std::isfinite(v)) fail(fmt::format("atom {}: non-finite position or velocity", a.id));
    const double density = lammps_sphere_mass(a.diameter, a.density) == a.mass
                               ? a.density
                               : lammps_sphere_density(a.diameter, a.mass);
    fmt::format_to(it, "{} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {} {} {}\n", a.id, a.type,
                   a.diameter, density, a.x, a.y, a.z, a.ix, a.iy, a.iz);
  }
  out += "\nVelocities\n\n";
  for (const LammpsAtom& a : data.atoms)
    fmt::format_to(it, "{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", a.id, a.vx, a.vy,
                   a.vz, a.wx, a.wy, a.wz);
  write_file_atomically(path, out);
}

}  // namespace dragdem::io

#include "io/lammps_dump.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <optional>
#include <string_view>
#include <utility>

#include "core/error.hpp"
#include "core/printable.hpp"

namespace dragdem::io {

namespace {
OutputFile open_dump(std::filesystem::path path) {
  const auto compression =
      has_gz_extension(path) ? OutputFile::Compression::gzip : OutputFile::Compression::none;
  return OutputFile(std::move(path), compression);
}
}  // namespace

DumpWriter::DumpWriter(std::filesystem::path path, int precision)
    : out_(open_dump(std::move(path))), precision_(precision) {
  if (precision_ < 1 || precision_ > 17)
    throw Error(
        fmt::format("dump '{}': precision {} is not in 1..17", out_.path().string(), precision_));
}

void DumpWriter::write(const DumpFrame& f) {
  const std::size_t n = f.id.size();
  auto check = [&](std::span<const double> s, const char* name, bool optional) {
    if (s.size() == n || (optional && s.empty())) return;
    throw Error(fmt::format("dump '{}', timestep {}: {} has {} values for {} ids",
                            out_.path().string(), f.timestep, name, s.size(), n));
  };
  if (f.type.size() != n)
    throw Error(fmt::format("dump '{}', timestep {}: type has {} values for {} ids",
                            out_.path().string(), f.timestep, f.type.size(), n));
  check(f.x, "x", false);
  check(f.y, "y", false);
  check(f.radius, "radius", false);
  check(f.vx, "vx", true);
  check(f.vy, "vy", true);
  check(f.omega, "omega", true);
  check(f.fx, "fx", true);
  check(f.fy, "fy", true);

  const int p = precision_;
  text_.clear();
  auto it = std::back_inserter(text_);
  fmt::format_to(it,
                 "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS pp ff pp\n"
                 "{:.{}g} {:.{}g}\n{:.{}g} {:.{}g}\n-0.5 0.5\n"
                 "ITEM: ATOMS id type x y z radius vx vy vz omegaz fx fy\n",
                 f.timestep, n, f.xlo, p, f.xhi, p, f.ylo, p, f.yhi, p);
  auto at = [](std::span<const double> s, std::size_t i) { return s.empty() ? 0.0 : s[i]; };
  for (std::size_t i = 0; i < n; ++i) {
    fmt::format_to(it,
                   "{} {} {:.{}g} {:.{}g} 0 {:.{}g} {:.{}g} {:.{}g} 0 {:.{}g} {:.{}g} {:.{}g}\n",
                   f.id[i], f.type[i], f.x[i], p, f.y[i], p, f.radius[i], p, at(f.vx, i), p,
                   at(f.vy, i), p, at(f.omega, i), p, at(f.fx, i), p, at(f.fy, i), p);
    if (text_.size() > (std::size_t{1} << 20)) {
      out_.write(text_);
      text_.clear();
    }
  }
  out_.write(text_);
  ++frames_;
}

void DumpWriter::write_raw(std::string_view text, std::size_t frames) {
  out_.write(text);
  frames_ += frames;
}

std::string first_frames(const std::string& text, std::size_t n, const std::filesystem::path& file) {
  constexpr std::string_view kStart = "ITEM: TIMESTEP\n";
  std::size_t at = 0, found = 0;
  while (found <= n) {
    const std::size_t next = text.find(kStart, at);
    if (next == std::string::npos) break;
    if (next == 0 || text[next - 1] == '\n') {
      if (found == n) return text.substr(0, next);
      ++found;
    }
    at = next + kStart.size();
  }
  if (found == n) return text;
  throw Error(fmt::format("'{}' has {} frames, fewer than the {} its run's checkpoint saw", file.string(), found, n));
}

void DumpWriter::flush() { out_.flush(); }

void DumpWriter::close() { out_.close(); }

// ------------------------------------------------------------------ reader

namespace {

class DumpParser {
 public:
  DumpParser(const std::filesystem::path& path, std::string text)
      : path_(path), text_(std::move(text)) {}

  // Every frame; a last frame that the file ends in (a run killed while it
  // wrote it, a copy cut short) is left out when `cut` is given and complete
  // frames come before it, and `cut` says so.
  std::vector<DumpFrameData> parse(std::string* cut) {
    std::vector<DumpFrameData> frames;
    while (next_line()) {
      if (line_.find_first_not_of(" \t\r") == std::string_view::npos) continue;
      const std::size_t first_line = line_no_;
      try {
        frames.push_back(frame(frames.empty() ? std::nullopt : std::optional(frames.back().size())));
      } catch (const Error& e) {
        if (!cut || frames.empty() || !cut_short_) throw;
        *cut = fmt::format("the frame from line {} on is cut short and left out ({}); the {} frames before it are "
                           "complete",
                           first_line, e.what(), frames.size());
        break;
      }
    }
    return frames;
  }

 private:
  // What a message quotes of the file: escaped and cut, for a terminal.
  static std::string shown(std::string_view text) { return printable(text, 80); }
  // `cut_short`: the failure is the file's end (or on its last line), not a
  // damaged line inside it.
  [[noreturn]] void fail(const std::string& what) { fail(what, pos_ >= text_.size()); }
  [[noreturn]] void fail(const std::string& what, bool cut_short) {
    cut_short_ = cut_short;
    throw Error(fmt::format("{}:{}: {}", path_.string(), line_no_, what));
  }
  bool next_line() {
    if (pos_ >= text_.size()) return false;
    std::size_t eol = text_.find('\n', pos_);
    if (eol == std::string::npos) eol = text_.size();
    line_ = std::string_view(text_).substr(pos_, eol - pos_);
    if (!line_.empty() && line_.back() == '\r') line_.remove_suffix(1);
    pos_ = eol + 1;
    ++line_no_;
    return true;
  }
  void require_line(const char* what) {
    if (!next_line()) fail(fmt::format("file ends where {} was expected (truncated file?)", what));
  }
  void expect_item(std::string_view item) {
    require_line(fmt::format("'ITEM: {}'", item).c_str());
    if (line_.substr(0, 6 + item.size()) != fmt::format("ITEM: {}", item))
      fail(fmt::format("expected 'ITEM: {}', found '{}'", item, shown(line_)));
  }
  double number(std::string_view t, std::string_view what) {
    double v = 0;
    if (!parse_double(t, v)) fail(fmt::format("{}: '{}' is not a number", what, shown(t)));
    return v;
  }
  std::int64_t integer(std::string_view t, std::string_view what) {
    std::int64_t v = 0;
    if (!parse_int64(t, v)) fail(fmt::format("{}: '{}' is not an integer", what, shown(t)));
    return v;
  }
  std::string_view first_word() const {
    const auto t = split_ws(line_);
    return t.empty() ? std::string_view{} : t.front();
  }
  void bounds(double& lo, double& hi, const char* axis) {
    require_line("box bounds");
    const auto t = split_ws(line_);
    if (t.size() != 2)
      fail(fmt::format("box bounds along {}: expected 'lo hi', found '{}'", axis, shown(line_)));
    lo = number(t[0], "box bound");
    hi = number(t[1], "box bound");
    if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi)
      fail(fmt::format("box bounds along {}: '{}': expected finite numbers lo <= hi", axis, shown(line_)));
  }

  // Which column feeds which vector.
  enum Target { kIgnore, kId, kType, kX, kXs, kY, kYs, kRadius, kDiameter, kVx, kVy, kOmega, kFx, kFy };

  static Target known(const std::string& name) {
    static const std::pair<const char*, Target> kNames[] = {
        {"id", kId},         {"type", kType},         {"x", kX},   {"xu", kX},   {"xs", kXs},
        {"y", kY},           {"yu", kY},              {"ys", kYs}, {"radius", kRadius},
        {"diameter", kDiameter}, {"vx", kVx},         {"vy", kVy}, {"omegaz", kOmega},
        {"fx", kFx},         {"fy", kFy}};
    for (const auto& [key, t] : kNames)
      if (name == key) return t;
    return kIgnore;
  }
  // Scaled coordinates and diameters fill the same vector as x, y and radius.
  static Target group(Target t) { return t == kXs ? kX : t == kYs ? kY : t == kDiameter ? kRadius : t; }

  // The target of each column: the first of x / xu / xs (and y..., radius /
  // diameter) that appears wins.
  std::vector<Target> column_targets(const std::vector<std::string>& columns) {
    std::vector<Target> target(columns.size(), kIgnore);
    std::vector<bool> taken(kFy + 1, false);
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const Target t = known(columns[c]);
      if (t == kIgnore || taken[group(t)]) continue;
      taken[group(t)] = true;
      target[c] = t;
    }
    if (!taken[kId] || !taken[kX] || !taken[kY])
      fail("the ATOMS line needs an id column and x and y coordinates (x/xu/xs, y/yu/ys)");
    return target;
  }

  // TIMESTEP, NUMBER OF ATOMS, BOX BOUNDS and the ATOMS line; returns the
  // number of atoms. `previous`: the atom count of the frame before.
  std::size_t header(DumpFrameData& f, std::optional<std::size_t> previous) {
    if (line_.substr(0, 14) != "ITEM: TIMESTEP")
      fail(fmt::format("expected 'ITEM: TIMESTEP', found '{}'", shown(line_)));
    require_line("the timestep");
    f.timestep = integer(first_word(), "timestep");
    if (f.timestep < 0) fail(fmt::format("timestep {}: expected a step >= 0", f.timestep));
    expect_item("NUMBER OF ATOMS");
    require_line("the number of atoms");
    const std::int64_t n = integer(first_word(), "number of atoms");
    if (n < 0) fail("negative number of atoms");
    // Every atom takes a line of at least two bytes: a count the rest of the
    // file cannot hold is refused before anything is allocated for it. The
    // count of the frame before, so held, is a frame cut short.
    const std::size_t left = text_.size() - std::min(pos_, text_.size());
    if (static_cast<std::uint64_t>(n) > left / 2)
      fail(fmt::format("the header says {} atoms, more than the {} bytes left in the file can hold (a corrupt or "
                       "truncated dump?)",
                       n, left),
           previous == static_cast<std::size_t>(n));
    expect_item("BOX BOUNDS");
    const auto words = split_ws(line_.substr(16));
    for (auto w : words)
      if (w == "xy" || w == "xz" || w == "yz") fail("a triclinic box is not supported");
    for (std::size_t i = 0; i < words.size(); ++i) {
      if (i) f.boundary += ' ';
      f.boundary += words[i];
    }
    bounds(f.xlo, f.xhi, "x");
    bounds(f.ylo, f.yhi, "y");
    bounds(f.zlo, f.zhi, "z");
    expect_item("ATOMS");
    for (auto w : split_ws(line_.substr(11))) f.columns.emplace_back(w);
    return static_cast<std::size_t>(n);
  }

  // Sizes the vectors some column feeds; the others stay empty.
  static void allocate(DumpFrameData& f, const std::vector<Target>& target, std::size_t count) {
    const std::pair<std::vector<double>*, Target> reals[] = {{&f.x, kX},   {&f.y, kY},         {&f.radius, kRadius},
                                                             {&f.vx, kVx}, {&f.vy, kVy},       {&f.omega, kOmega},
                                                             {&f.fx, kFx}, {&f.fy, kFy}};
    auto fed = [&](Target t) {
      return std::any_of(target.begin(), target.end(), [&](Target u) { return u != kIgnore && group(u) == t; });
    };
    if (fed(kId)) f.id.resize(count);
    if (fed(kType)) f.type.resize(count);
    for (const auto& [v, t] : reals)
      if (fed(t)) v->resize(count);
  }

  // Atom i's line into the frame's vectors.
  void atom(DumpFrameData& f, const std::vector<Target>& target, std::size_t i, std::size_t count) {
    if (!next_line())
      fail(fmt::format("file ends after {} of the {} atoms of timestep {} (truncated file?)", i, count, f.timestep));
    const auto t = split_ws(line_);
    if (t.size() != f.columns.size())
      fail(fmt::format("{} fields where the ATOMS line has {} columns{}", t.size(), f.columns.size(),
                       pos_ >= text_.size() ? " (truncated file?)" : ""));
    for (std::size_t c = 0; c < t.size(); ++c) {
      const std::string& name = f.columns[c];
      switch (target[c]) {
        case kIgnore: break;
        case kId: f.id[i] = integer(t[c], name); break;
        case kType: {
          const std::int64_t v = integer(t[c], name);
          if (v < -(1 << 30) || v > (1 << 30)) fail(fmt::format("type {} out of range", v));
          f.type[i] = static_cast<int>(v);
          break;
        }
        case kX: f.x[i] = number(t[c], name); break;
        case kXs: f.x[i] = f.xlo + number(t[c], name) * (f.xhi - f.xlo); break;
        case kY: f.y[i] = number(t[c], name); break;
        case kYs: f.y[i] = f.ylo + number(t[c], name) * (f.yhi - f.ylo); break;
        case kRadius: f.radius[i] = number(t[c], name); break;
        case kDiameter: f.radius[i] = 0.5 * number(t[c], name); break;
        case kVx: f.vx[i] = number(t[c], name); break;
        case kVy: f.vy[i] = number(t[c], name); break;
        case kOmega: f.omega[i] = number(t[c], name); break;
        case kFx: f.fx[i] = number(t[c], name); break;
        case kFy: f.fy[i] = number(t[c], name); break;
      }
    }
  }

  DumpFrameData frame(std::optional<std::size_t> previous) {
    DumpFrameData f;
    const std::size_t count = header(f, previous);
    const std::vector<Target> target = column_targets(f.columns);
    allocate(f, target, count);
    for (std::size_t i = 0; i < count; ++i) atom(f, target, i, count);
    return f;
  }

  const std::filesystem::path& path_;
  std::string text_;
  std::size_t pos_ = 0;
  std::size_t line_no_ = 0;
  std::string_view line_;
  bool cut_short_ = false;  // of the last failure
};

}  // namespace

std::vector<DumpFrameData> read_dump_frames(const std::filesystem::path& path, std::string* cut) {
  DumpParser parser(path, read_text_file(path));
  return parser.parse(cut);
}

}  // namespace dragdem::io

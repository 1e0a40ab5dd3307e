#include "render/snapshot.hpp"

#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <unordered_map>

#include "body/exact_outline.hpp"
#include "config/config.hpp"
#include "core/error.hpp"
#include "core/printable.hpp"
#include "io/atomic_file.hpp"
#include "observe/contact_forces.hpp"
#include "run/engine_setup.hpp"
#include "scene/scene.hpp"

namespace fs = std::filesystem;

namespace dragdem::render {

// ------------------------------------------------------------ colour map

namespace {
// viridis sampled at s = 0, 0.1, ..., 1 (matplotlib's table, as R's
// viridis(11) lists it). Linear interpolation keeps the luminance monotone
// because luminance is linear in the components and rises at every sample.
constexpr std::array<std::uint32_t, 11> kViridis = {0x440154, 0x482576, 0x414487, 0x35608D, 0x2A788E, 0x21908C,
                                                    0x22A884, 0x43BF71, 0x7AD151, 0xBBDF27, 0xFDE725};

Rgb rgb_of(std::uint32_t hex) {
  return {((hex >> 16) & 0xff) / 255.0, ((hex >> 8) & 0xff) / 255.0, (hex & 0xff) / 255.0};
}
}  // namespace

Rgb viridis(double s) {
  if (!(s > 0)) return rgb_of(kViridis.front());
  if (s >= 1) return rgb_of(kViridis.back());
  const double u = s * static_cast<double>(kViridis.size() - 1);
  const auto k = static_cast<std::size_t>(u);
  const double w = u - static_cast<double>(k);
  const Rgb a = rgb_of(kViridis[k]), b = rgb_of(kViridis[k + 1]);
  return {a.r + w * (b.r - a.r), a.g + w * (b.g - a.g), a.b + w * (b.b - a.b)};
}

double luminance(Rgb c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

// ------------------------------------------------------------ reading a run

namespace {

double wrap(double x, double width) {
  if (!(width > 0)) return x;
  const double w = std::fmod(x, width);
  return w < 0 ? w + width : w;
}

// The intruder is rigid and only translates, so every surface disk minus its
// offset gives the centroid; averaging (with the periodic unwrap) only
// evens out rounding.
template <class SlotOf>
Vec2 centroid_of(const scene::Intruder& in, const std::vector<double>& x, const std::vector<double>& y,
                 double width, SlotOf slot_of) {
  Vec2 first{}, sum{};
  for (std::size_t k = 0; k < in.disk_ids.size(); ++k) {
    const std::size_t i = slot_of(in.disk_ids[k]);
    Vec2 c{x[i] - in.offsets[k].x, y[i] - in.offsets[k].y};
    if (k == 0) first = c;
    if (width > 0) c.x -= width * std::round((c.x - first.x) / width);
    sum = sum + c;
  }
  const Vec2 mean = (1.0 / static_cast<double>(in.disk_ids.size())) * sum;
  return {wrap(mean.x, width), mean.y};
}

double intruder_speed_of(const Frame& f) {
  for (std::size_t i = 0; i < f.size(); ++i)
    if (f.role[i] == Role::Intruder) return f.speed[i];
  return 0;
}

std::optional<body::ShapeSpec> drawable_shape(const scene::Intruder& in) {
  // An imported intruder's spec is only its bounding box, not an outline.
  if (in.shape.id == "imported") return std::nullopt;
  return in.shape;
}


scene::Intruder intruder_of(const RunInfo& run) {
  try {
    return scene::intruder_from_json(run.final_state.meta.at("intruder"));
  } catch (const std::exception& e) {
    throw Error(fmt::format("checkpoint '{}': unreadable intruder metadata ({})", run.checkpoint.string(), e.what()));
  }
}

}  // namespace

std::vector<Vec2> drawn_outline(const scene::Intruder& in) {
  if (!drawable_shape(in)) return {};
  if (in.surface == body::SurfaceKind::Exact) return body::ExactOutline::of(in.shape, in.corner_radius).sample(8);
  return body::outline(in.shape);
}

RunInfo read_run(const fs::path& run_dir) {
  if (!fs::exists(run_dir)) throw Error(fmt::format("run directory '{}' does not exist", run_dir.string()));
  if (!fs::is_directory(run_dir))
    throw Error(fmt::format("'{}' is not a directory (expected a run directory written by dragdem run)",
                            run_dir.string()));
  RunInfo run;
  run.checkpoint = run_dir / "final.ckpt";
  if (!fs::exists(run.checkpoint))
    throw Error(fmt::format("'{}' does not exist: '{}' is not a finished run directory{}", run.checkpoint.string(),
                            run_dir.string(),
                            fs::exists(run_dir / "checkpoint.ckpt") ? " (the run was interrupted: resume it first)"
                                                                     : ""));
  run.final_state = io::read_checkpoint(run.checkpoint);
  const auto in = intruder_of(run);
  const Particles& ps = run.final_state.particles;
  for (auto id : in.disk_ids)
    if (id >= ps.size() || ps.role[ps.index_of_id(id)] != Role::Intruder)
      throw Error(fmt::format("checkpoint '{}': intruder disk id {} is not an intruder disk", run.checkpoint.string(), id));
  if (in.disk_ids.empty()) throw Error(fmt::format("checkpoint '{}': no intruder disks", run.checkpoint.string()));
  const auto& meta = run.final_state.meta;
  if (meta.contains("run_state") && meta["run_state"].contains("step0") && meta["run_state"]["step0"].is_number())
    run.step0 = meta["run_state"]["step0"].get<std::int64_t>();
  return run;
}

Frame frame_from_checkpoint(const RunInfo& run) {
  const io::Checkpoint& ck = run.final_state;
  const Particles& ps = ck.particles;
  Frame f;
  f.step = ck.step;
  f.time = static_cast<double>(ck.step - run.step0) * ck.dt;
  f.box_width = ck.box_width;
  f.x = ps.x;
  f.y = ps.y;
  f.radius = ps.radius;
  f.role = ps.role;
  f.speed.resize(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) f.speed[i] = std::hypot(ps.vx[i], ps.vy[i]);
  const auto in = intruder_of(run);
  f.centre = centroid_of(in, f.x, f.y, f.box_width, [&](std::uint32_t id) { return ps.index_of_id(id); });
  f.intruder_speed = intruder_speed_of(f);
  f.shape = drawable_shape(in);
  f.outline = drawn_outline(in);
  return f;
}

void add_force_chains(Frame& f, const RunInfo& run) {
  const io::Checkpoint& ck = run.final_state;
  if (!ck.meta.contains("run_state") || !ck.meta["run_state"].contains("config"))
    throw Error(fmt::format("checkpoint '{}' has no run configuration: --forces needs a drag run's final.ckpt",
                            run.checkpoint.string()));
  const auto c = config::parse_config(ck.meta["run_state"]["config"].get<std::string>(),
                                      run.checkpoint.string() + " (its configuration)");
  const auto e = run::engine_from(ck, run::engine_params(c, ck.dt, ck.box_width));
  // A resumed engine keeps the saved net forces but not the per-contact ones:
  // one force pass (histories untouched) at the final state gives them. Its
  // damping sees the final velocities, not the last pass's half-step ones:
  // a difference far below a line width.
  e->setup(false);
  for (const auto& k : observe::contact_forces(*e))
    if (k.fn > 0) f.chains.push_back({k.xi, k.yi, k.xj, k.yj, k.fn});
}

Frame frame_from_dump(const RunInfo& run, const io::DumpFrameData& d, const fs::path& dump) {
  const Particles& ps = run.final_state.particles;
  const std::size_t n = d.size();
  auto fail = [&](const std::string& what) {
    return Error(fmt::format("{}, timestep {}: {}", dump.string(), d.timestep, what));
  };
  if (d.radius.empty() || d.vx.empty() || d.vy.empty())
    throw fail("the frame lacks a radius, vx or vy column (dragdem run writes them all)");
  if (n != ps.size())
    throw fail(fmt::format("{} atoms, but {} has {}: the dump does not belong to this run", n,
                           run.checkpoint.string(), ps.size()));
  Frame f;
  f.step = d.timestep;
  f.time = frame_time(run, d);
  f.box_width = run.final_state.box_width;
  f.x = d.x;
  f.y = d.y;
  f.radius = d.radius;
  f.role.resize(n);
  f.speed.resize(n);
  // Dump ids are the stable ids + 1 (LAMMPS ids start at 1).
  std::unordered_map<std::uint32_t, std::size_t> row_of_id;
  // A grain of this run is a disk of positive radius under the box's width,
  // somewhere near the box, moving at a finite speed.
  constexpr double kFar = 1e9;
  for (std::size_t i = 0; i < n; ++i) {
    if (d.id[i] < 1 || static_cast<std::size_t>(d.id[i]) > n)
      throw fail(fmt::format("atom id {} is outside 1..{}: the dump does not belong to this run", d.id[i], n));
    if (!(std::abs(d.x[i]) < kFar) || !(std::abs(d.y[i]) < kFar))
      throw fail(fmt::format("atom {} at ({}, {}): expected a finite position within {:.0e} d", d.id[i], d.x[i],
                             d.y[i], kFar));
    if (!(d.radius[i] > 0) || !(d.radius[i] <= f.box_width))
      throw fail(fmt::format("atom {}: radius {}: expected a positive radius under the box width {}", d.id[i],
                             d.radius[i], f.box_width));
    if (!std::isfinite(d.vx[i]) || !std::isfinite(d.vy[i]))
      throw fail(fmt::format("atom {}: velocity ({}, {}): expected finite numbers", d.id[i], d.vx[i], d.vy[i]));
    const auto id = static_cast<std::uint32_t>(d.id[i] - 1);
    row_of_id[id] = i;
    f.role[i] = ps.role[ps.index_of_id(id)];
    f.speed[i] = std::hypot(d.vx[i], d.vy[i]);
  }
  if (row_of_id.size() != n) throw fail("an atom id appears twice");
  const auto in = intruder_of(run);
  f.centre = centroid_of(in, f.x, f.y, f.box_width, [&](std::uint32_t id) { return row_of_id.at(id); });
  f.intruder_speed = intruder_speed_of(f);
  f.shape = drawable_shape(in);
  f.outline = drawn_outline(in);
  return f;
}

double frame_time(const RunInfo& run, const io::DumpFrameData& f) {
  return static_cast<double>(f.timestep - run.step0) * run.final_state.dt;
}

std::size_t nearest_frame(const RunInfo& run, const std::vector<io::DumpFrameData>& frames, double t,
                          const fs::path& dump) {
  if (frames.empty()) throw Error(fmt::format("{} holds no frames", dump.string()));
  const double first = frame_time(run, frames.front()), last = frame_time(run, frames.back());
  const double slack = 0.5 * run.final_state.dt + 1e-9 * std::max(1.0, std::abs(last));
  if (!std::isfinite(t) || t < first - slack || t > last + slack)
    throw Error(fmt::format("--time {}: outside the times dumped in {}: t = {:.6g} .. {:.6g} ({} frames)", t, dump.string(),
                            first, last, frames.size()));
  std::size_t best = 0;
  for (std::size_t k = 1; k < frames.size(); ++k)
    if (std::abs(frame_time(run, frames[k]) - t) < std::abs(frame_time(run, frames[best]) - t)) best = k;
  return best;
}

// ------------------------------------------------------------ geometry of the image

Region region_around(const Frame& f, double window) {
  double xlo = f.centre.x, xhi = f.centre.x, ylo = f.centre.y, yhi = f.centre.y;
  for (std::size_t i = 0; i < f.size(); ++i) {
    xlo = std::min(xlo, f.x[i] - f.radius[i]);
    xhi = std::max(xhi, f.x[i] + f.radius[i]);
    ylo = std::min(ylo, f.y[i] - f.radius[i]);
    yhi = std::max(yhi, f.y[i] + f.radius[i]);
  }
  // A window wider than the bed shows the whole bed (with one periodic image
  // each side at most): a huge window would otherwise draw each disk at
  // millions of images.
  if (f.box_width > 0) {
    const double half = std::min(window, f.box_width);
    return {f.centre.x - half, f.centre.x + half, std::max(ylo, f.centre.y - window),
            std::min(yhi, f.centre.y + window)};
  }
  return {std::max(xlo, f.centre.x - window), std::min(xhi, f.centre.x + window), std::max(ylo, f.centre.y - window),
          std::min(yhi, f.centre.y + window)};
}

namespace {
int band_height(int width_px) { return std::max(32, static_cast<int>(std::lround(0.07 * width_px))); }
}  // namespace

ImageSize image_size(const Region& r, int width_px) {
  ImageSize s;
  s.width = width_px;
  s.map_height = std::max(1, static_cast<int>(std::lround(width_px * (r.y1 - r.y0) / (r.x1 - r.x0))));
  s.height = s.map_height + band_height(width_px);
  return s;
}

double window_for(const Frame& f, const SnapshotOptions& opt) {
  // Wider than half the box, the window would show the intruder's periodic image.
  return opt.window ? *opt.window : std::min(30.0, 0.5 * f.box_width);
}

double vmax_for(const Frame& f, const SnapshotOptions& opt) {
  if (opt.vmax) return *opt.vmax;
  if (f.intruder_speed > 0) return f.intruder_speed;
  std::vector<double> v;
  for (std::size_t i = 0; i < f.size(); ++i)
    if (f.role[i] == Role::Grain) v.push_back(f.speed[i]);
  if (v.empty()) return 1;
  const auto k = static_cast<std::size_t>(0.99 * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k] > 0 ? v[k] : 1;
}

// ------------------------------------------------------------ drawing

namespace {

using Surface = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
using Context = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;

void set(cairo_t* cr, Rgb c, double alpha = 1) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

// Calls draw(x) for every periodic image x of a feature at x that reaches
// within `reach` of the region.
template <class Draw>
void for_images(double x, double reach, double width, const Region& r, Draw draw) {
  if (!(width > 0)) return draw(x);
  const double kmin = std::ceil((r.x0 - reach - x) / width), kmax = std::floor((r.x1 + reach - x) / width);
  // A region holds a few images of a disk: a count beyond that (a value far
  // out, where k + 1 == k, looped for ever) draws none.
  if (!(kmax - kmin < 1000) || !(std::abs(kmin) < 1e15)) return;
  for (int j = 0; kmin + j <= kmax; ++j) draw(x + (kmin + j) * width);
}

struct Style {
  double edge;     // line width of a disk's rim, in d
  double outline;  // line width of the intruder outline, in d
};

void draw_disk(cairo_t* cr, double x, double y, double r, Rgb fill, const Style& st) {
  cairo_new_path(cr);
  cairo_arc(cr, x, y, r, 0, 2 * std::numbers::pi);
  set(cr, fill);
  cairo_fill_preserve(cr);
  set(cr, {0.1, 0.1, 0.1}, 0.55);
  cairo_set_line_width(cr, st.edge);
  cairo_stroke(cr);
}

Rgb fill_of(const Frame& f, std::size_t i, double vmax) {
  switch (f.role[i]) {
    case Role::Wall:
      return {0.62, 0.62, 0.62};
    case Role::Intruder:
      return {0.28, 0.28, 0.30};
    case Role::Grain:
      break;
  }
  return viridis(f.speed[i] / vmax);
}

void draw_disks(cairo_t* cr, const Frame& f, const Region& r, double vmax, const Style& st) {
  // Grains first so that the wall and the intruder sit on top where they touch.
  for (Role pass : {Role::Grain, Role::Wall, Role::Intruder})
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (f.role[i] != pass || f.y[i] + f.radius[i] < r.y0 || f.y[i] - f.radius[i] > r.y1) continue;
      for_images(f.x[i], f.radius[i], f.box_width, r,
                 [&](double x) { draw_disk(cr, x, f.y[i], f.radius[i], fill_of(f, i, vmax), st); });
    }
}

void draw_outline(cairo_t* cr, const Frame& f, const Region& r, const Style& st) {
  if (!f.shape || f.outline.empty()) return;
  const auto& pts = f.outline;
  const double reach = std::max(f.shape->length_x, f.shape->length_y);
  for_images(f.centre.x, reach, f.box_width, r, [&](double cx) {
    cairo_new_path(cr);
    for (const auto& p : pts) cairo_line_to(cr, cx + p.x, f.centre.y + p.y);
    cairo_close_path(cr);
    cairo_set_source_rgb(cr, 0.84, 0.15, 0.16);
    cairo_set_line_width(cr, st.outline);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_stroke(cr);
  });
}

// Line width by normal force, as in the force-chain pictures of the
// granular literature: the strongest contact 0.4 d wide, the weak ones thin.
void draw_chains(cairo_t* cr, const Frame& f, const Region& r) {
  double fmax = 0;
  for (const auto& c : f.chains) fmax = std::max(fmax, c.fn);
  if (!(fmax > 0)) return;
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_source_rgba(cr, 0.05, 0.05, 0.05, 0.85);
  for (const auto& c : f.chains)
    for_images(c.x1, 1.0, f.box_width, r, [&](double x) {
      cairo_new_path(cr);
      cairo_move_to(cr, x, c.y1);
      cairo_line_to(cr, x + (c.x2 - c.x1), c.y2);
      cairo_set_line_width(cr, 0.4 * c.fn / fmax);
      cairo_stroke(cr);
    });
}

void draw_map(cairo_t* cr, const Frame& f, const Region& r, const ImageSize& size, double vmax) {
  const double scale = size.width / (r.x1 - r.x0);
  cairo_save(cr);
  cairo_rectangle(cr, 0, 0, size.width, size.map_height);
  cairo_clip(cr);
  // y up in the simulation, down in the image.
  cairo_translate(cr, 0, size.map_height);
  cairo_scale(cr, scale, -scale);
  cairo_translate(cr, -r.x0, -r.y0);
  const Style st{std::max(0.03, 0.6 / scale), std::max(0.15, 2.0 / scale)};
  draw_disks(cr, f, r, vmax, st);
  draw_chains(cr, f, r);
  draw_outline(cr, f, r, st);
  cairo_restore(cr);
}

double nice_step(double range) {
  const double raw = range / 4, p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

void text_at(cairo_t* cr, const std::string& s, double x, double y, double align) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_move_to(cr, x - align * e.x_advance, y);
  cairo_show_text(cr, s.c_str());
}

// The band's font: `size` px, smaller if `line` would not fit in `room` px
// (narrow images would otherwise run the clock into the title).
void fit_font(cairo_t* cr, const std::string& line, double size, double room) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, line.c_str(), &e);
  if (e.x_advance > room) cairo_set_font_size(cr, size * room / e.x_advance);
}

void draw_colour_bar(cairo_t* cr, const ImageSize& size, double vmax, double time) {
  const double top = size.map_height, band = size.height - size.map_height, w = size.width;
  const double x0 = 0.34 * w, x1 = 0.94 * w, y0 = top + 0.18 * band, y1 = top + 0.48 * band;
  cairo_pattern_t* grad = cairo_pattern_create_linear(x0, 0, x1, 0);
  for (int k = 0; k <= 40; ++k) {
    const Rgb c = viridis(k / 40.0);
    cairo_pattern_add_color_stop_rgb(grad, k / 40.0, c.r, c.g, c.b);
  }
  cairo_rectangle(cr, x0, y0, x1 - x0, y1 - y0);
  cairo_set_source(cr, grad);
  cairo_fill_preserve(cr);
  cairo_pattern_destroy(grad);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_stroke(cr);

  const std::string title = "|v| / (g d)^1/2", clock = fmt::format("t = {:.4g}", time);
  fit_font(cr, clock + "    " + title, 0.26 * band, x0 - 0.04 * w);
  const double step = nice_step(vmax);
  for (double v = 0; v <= vmax * (1 + 1e-9); v += step) {
    const double x = x0 + (x1 - x0) * v / vmax;
    cairo_move_to(cr, x, y1);
    cairo_line_to(cr, x, y1 + 0.1 * band);
    cairo_stroke(cr);
    text_at(cr, fmt::format("{:g}", v), x, y1 + 0.4 * band, 0.5);
  }
  text_at(cr, title, x0 - 0.02 * w, y1, 1.0);
  text_at(cr, clock, 0.02 * w, y1, 0.0);
}

cairo_status_t append_png(void* out, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(out)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

void render_png(const Frame& f, const SnapshotOptions& opt, const fs::path& png) {
  const Region r = region_around(f, window_for(f, opt));
  const ImageSize size = image_size(r, opt.width_px);
  const double vmax = vmax_for(f, opt);
  Surface surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, size.width, size.height), cairo_surface_destroy);
  Context cr(cairo_create(surface.get()), cairo_destroy);
  cairo_set_source_rgb(cr.get(), 1, 1, 1);
  cairo_paint(cr.get());
  draw_map(cr.get(), f, r, size, vmax);
  draw_colour_bar(cr.get(), size, vmax, f.time);
  if (const auto st = cairo_status(cr.get()); st != CAIRO_STATUS_SUCCESS)
    throw Error(fmt::format("{}: drawing failed ({})", png.string(), cairo_status_to_string(st)));
  std::string bytes;
  if (const auto st = cairo_surface_write_to_png_stream(surface.get(), append_png, &bytes); st != CAIRO_STATUS_SUCCESS)
    throw Error(fmt::format("{}: cannot encode the PNG ({})", png.string(), cairo_status_to_string(st)));
  io::write_file_atomically(png, bytes);
}

// ------------------------------------------------------------ the command

std::string snapshot_name(double t) { return fmt::format("snapshot_t{}.png", t); }

namespace {

constexpr double kMinWindow = 0.5;

void validate(const SnapshotOptions& o) {
  // Below half a grain the view's scale overflows (1e-300 gave cairo's "invalid matrix").
  if (o.window && !(std::isfinite(*o.window) && *o.window > 0))
    throw Error(fmt::format("--window {}: expected a half-width > 0 (in d)", *o.window));
  if (o.window && *o.window < kMinWindow)
    throw Error(fmt::format("--window {}: expected a half-width of at least {} d (half a grain)", *o.window, kMinWindow));
  if (o.width_px < 64 || o.width_px > 10000)
    throw Error(fmt::format("--width {}: expected an image width in 64..10000 pixels", o.width_px));
  if (o.vmax && !(std::isfinite(*o.vmax) && *o.vmax > 0))
    throw Error(fmt::format("--vmax {}: expected a speed > 0 (in sqrt(g d))", *o.vmax));
}

Written render_one(const Frame& f, const SnapshotOptions& opt, const fs::path& png) {
  render_png(f, opt, png);
  const Region r = region_around(f, window_for(f, opt));
  return {png, image_size(r, opt.width_px), f.time, vmax_for(f, opt), r};
}

}  // namespace

std::vector<Written> snapshot(const SnapshotRequest& req) {
  validate(req.options);
  for (double t : req.times)
    if (!std::isfinite(t)) throw Error(fmt::format("--time {}: expected a finite time", t));
  const RunInfo run = read_run(req.run_dir);
  const fs::path out = req.out ? *req.out : req.run_dir / "snapshots";
  // The run's own snapshots/ is made a real directory (a link planted there
  // is replaced); a directory the user names with -o is theirs to point anywhere.
  const auto make_out = [&] {
    if (req.out)
      fs::create_directories(out);
    else
      io::make_output_subdirectory(out);
  };
  std::vector<Written> written;
  if (req.options.forces && !req.times.empty())
    throw Error("--forces draws the final state's force chains; it cannot be combined with --time");
  if (req.times.empty()) {
    Frame f = frame_from_checkpoint(run);
    if (req.options.forces) add_force_chains(f, run);
    make_out();
    written.push_back(render_one(f, req.options, out / "final.png"));
    return written;
  }
  const fs::path dump = req.run_dir / "dump.lammpstrj";
  if (!fs::exists(dump))
    throw Error(fmt::format("--time needs dump frames, but '{}' does not exist (run with output.dump_every > 0)",
                            dump.string()));
  std::string cut;  // a last frame cut short (a run killed while writing it): the others are shown
  const auto frames = io::read_dump_frames(dump, &cut);
  if (!cut.empty()) std::fputs(("[snapshot] note: " + printable(cut) + "\n").c_str(), stderr);
  // Every frame read and checked before anything is written.
  std::vector<Frame> picked;
  for (double t : req.times)
    picked.push_back(frame_from_dump(run, frames[nearest_frame(run, frames, t, dump)], dump));
  make_out();
  for (std::size_t k = 0; k < picked.size(); ++k)
    written.push_back(render_one(picked[k], req.options, out / snapshot_name(req.times[k])));
  return written;
}

}  // namespace dragdem::render

#pragma once
// Snapshots of a run: PNG images of the bed around the intruder, as in the
// paper's Fig. 6. Grains are filled by their speed |v| on the viridis scale,
// wall disks grey, the intruder's surface disks dark with the nominal outline
// of its shape on top, every disk a circle of its true radius on white, and
// a colour bar (|v| in sqrt(g d)) and the time in a band below the map.
//
// The states come from a run directory written by `dragdem run`: final.ckpt
// (the final state) and dump.lammpstrj (frames every output.dump_every steps).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "body/shapes.hpp"
#include "core/particles.hpp"
#include "core/vec2.hpp"
#include "io/checkpoint.hpp"
#include "io/lammps_dump.hpp"

namespace dragdem::scene {
struct Intruder;
}

namespace dragdem::render {

// A colour with components in [0, 1].
struct Rgb {
  double r = 0, g = 0, b = 0;
};

// The viridis colour map at s in [0, 1] (clamped; NaN gives the bottom colour):
// dark blue at 0, yellow at 1, its lightness increasing all the way.
Rgb viridis(double s);

// Relative luminance of an sRGB colour (Rec. 709 weights on the components).
double luminance(Rgb c);

// One state to draw: every disk with its speed, and the intruder.
struct Frame {
  double time = 0;  // since the drag started, in sqrt(d/g)
  std::int64_t step = 0;
  double box_width = 0;  // periodic in x
  std::vector<double> x, y, radius, speed;
  std::vector<Role> role;
  Vec2 centre;                           // the intruder's area centroid, x in [0, box_width)
  double intruder_speed = 0;             // |v| of the intruder's disks
  std::optional<body::ShapeSpec> shape;  // the intruder's shape; none for an imported intruder
  std::vector<Vec2> outline;             // the outline drawn (about the centre): rounded for an exact surface
  // Force chains (filled by add_force_chains): a line between the centres of
  // each pair in compressive contact, j's end the image nearest i.
  struct Chain {
    double x1, y1, x2, y2, fn;
  };
  std::vector<Chain> chains;
  std::size_t size() const { return x.size(); }
};

// What every frame of a run shares, read from its final.ckpt: the disks'
// roles by stable id, the intruder's metadata, the step the drag started at.
struct RunInfo {
  std::filesystem::path checkpoint;
  io::Checkpoint final_state;
  std::int64_t step0 = 0;  // the step at which the drag started
};

// The intruder's outline as drawn, about its centre: what the grains touch,
// the nominal outline of a particle-built body (its disks are drawn too) or
// the rounded one of an exact surface; empty for an imported intruder.
std::vector<Vec2> drawn_outline(const scene::Intruder& in);

// Reads RUN_DIR/final.ckpt; throws Error naming the directory or file when
// either is missing or unreadable.
RunInfo read_run(const std::filesystem::path& run_dir);

// The final state of the run.
Frame frame_from_checkpoint(const RunInfo& run);
// The final state's force chains: the contacts of an engine rebuilt from
// final.ckpt with the run's configuration, after one force pass.
void add_force_chains(Frame& f, const RunInfo& run);
// A dump frame of the run; throws Error (naming `dump`) if it lacks radius or
// velocity columns or does not match the checkpoint's particles.
Frame frame_from_dump(const RunInfo& run, const io::DumpFrameData& f, const std::filesystem::path& dump);

// The simulation time of a dump frame (time since the drag started).
double frame_time(const RunInfo& run, const io::DumpFrameData& f);

// Index of the frame nearest time t; throws Error naming `dump` and the
// dumped time range when t lies outside it (by more than half a step).
std::size_t nearest_frame(const RunInfo& run, const std::vector<io::DumpFrameData>& frames, double t,
                          const std::filesystem::path& dump);

// The part of the plane shown: x is unwrapped (may leave [0, box_width)).
struct Region {
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
};

// x: the intruder centroid +- window, at most +- one box width (periodic) or
// the disks' extent; y: the same, clipped to the extent of the disks (so no
// empty rows below the wall or far above the bed).
Region region_around(const Frame& f, double window);

struct ImageSize {
  int width = 0;
  int map_height = 0;  // rows of the map; the colour-bar band follows below
  int height = 0;
};
// Pixel size of the image of `r` at width_px columns.
ImageSize image_size(const Region& r, int width_px);

struct SnapshotOptions {
  std::optional<double> window;  // half-width in d; default min(30, box_width / 2)
  int width_px = 1200;
  std::optional<double> vmax;  // top of the colour scale; default: the intruder speed, else the
                               // 99th percentile of the grain speeds
  bool forces = false;         // draw the force chains over the bed (the final state only)
};

// The half-width used for this frame.
double window_for(const Frame& f, const SnapshotOptions& opt);
// The top of the colour scale used for this frame.
double vmax_for(const Frame& f, const SnapshotOptions& opt);

// Draws `f` into a PNG file; throws Error if the file cannot be written.
void render_png(const Frame& f, const SnapshotOptions& opt, const std::filesystem::path& png);

// What `dragdem snapshot` asks for.
struct SnapshotRequest {
  std::filesystem::path run_dir;
  std::optional<std::filesystem::path> out;  // default RUN_DIR/snapshots
  std::vector<double> times;                 // empty: the final state
  SnapshotOptions options;
};

struct Written {
  std::filesystem::path png;
  ImageSize size;
  double time = 0;
  double vmax = 0;
  Region region;
};

// Validates the request, renders final.png or one snapshot_t<T>.png per time,
// and returns what was written. Throws Error on bad input.
std::vector<Written> snapshot(const SnapshotRequest& req);

// The file name for time t: "snapshot_t" + t as written shortest + ".png".
std::string snapshot_name(double t);

}  // namespace dragdem::render

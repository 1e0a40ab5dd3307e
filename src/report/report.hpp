#pragma once
// What a campaign found: the paper's tables and fits (dragdem analyze), its
// figures (dragdem plot), snapshots of a run (dragdem snapshot).
// Methods, table formats and defaults: docs/analysis.md.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace dragdem::report {

// Reads the campaign database, prints the tables and writes them (Markdown
// and CSV) into out_dir. Returns the process exit code.
int analyze(const std::filesystem::path& db, const std::filesystem::path& out_dir);
// Writes the figures (PNG and PDF) into out_dir. Returns the exit code.
int plot(const std::filesystem::path& db, const std::filesystem::path& out_dir);

// dragdem reproduce: writes out_dir/REPRODUCTION.md, the paper's tables,
// claims and figures beside ours, and analyze's tables into
// out_dir/<tables>. The figures are expected in out_dir/<figures> (written
// by `dragdem plot DB -o out_dir/<figures>`) and linked relative to out_dir.
struct ReproduceOptions {
  std::string figures = "figures";  // relative to out_dir
  std::string tables = "tables";    // relative to out_dir
  std::string db_arg, out_arg;      // the paths as typed, for the regenerate command ("" = db, out_dir)
  std::string beside;               // another campaign database whose claim verdicts stand beside ours ("" = none)
};
int reproduce(const std::filesystem::path& db, const std::filesystem::path& out_dir, const ReproduceOptions& o = {});

// The figures `plot` draws, with the size it asks matplotlib for: a PNG is
// exactly width_in * dpi by height_in * dpi pixels.
struct FigureSpec {
  std::string name;  // file stem: <name>.png and <name>.pdf
  double width_in = 0, height_in = 0;
  int dpi = 0;
  int width_px() const { return static_cast<int>(width_in * dpi + 0.5); }
  int height_px() const { return static_cast<int>(height_in * dpi + 0.5); }
};
const std::vector<FigureSpec>& figure_specs();

// Width and height from a PNG's signature and IHDR chunk; nullopt when the
// file is missing or not a PNG.
struct PngSize {
  int width = 0, height = 0;
};
std::optional<PngSize> png_size(const std::filesystem::path& png);

}  // namespace dragdem::report

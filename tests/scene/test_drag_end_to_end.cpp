// End to end: a small bed poured and settled at two depths, the intruder
// dragged through each; the drag is positive and grows with depth (the
// paper's hydrostatic scaling), and the run directory holds every output.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <unistd.h>

#include "config/config.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/table.hpp"
#include "run/drag_run.hpp"

namespace {

using namespace dragdem;
namespace fs = std::filesystem;

config::Config small(double depth) {
  config::Config c;
  c.run.name = "e2e";
  c.material.contact.mu = 0.3;
  c.bed.width = 24;
  c.bed.grains = 500;
  c.bed.cache = "";
  c.intruder.shape = "S3";
  c.intruder.length_x = 4;
  c.intruder.length_y = 4;
  c.intruder.depth = depth;
  c.intruder.velocity = 1.0;
  c.intruder.travel = 12;
  c.output.progress_every = 0;
  return c;
}

nlohmann::json run_at(double depth, const fs::path& dir) {
  run::RunOptions o;
  o.output = dir;
  o.quiet = true;
  return run::run_drag(small(depth), o);
}

TEST(DragEndToEnd, DragIsPositiveAndGrowsWithDepth) {
  const fs::path root = fs::temp_directory_path() / ("dragdem-e2e-" + std::to_string(getpid()));
  fs::remove_all(root);
  const auto shallow = run_at(3.5, root / "shallow");
  const auto deep = run_at(10.0, root / "deep");

  for (const auto* s : {&shallow, &deep}) {
    EXPECT_EQ((*s)["status"], "ok");
    EXPECT_TRUE((*s)["steady_state"]["reached"].get<bool>());
    EXPECT_GT((*s)["means"]["F_D"]["mean"].get<double>(), 0.0);
    EXPECT_GT((*s)["means"]["N"]["mean"].get<double>(), 1.0);
    EXPECT_GT((*s)["means"]["F_D"]["stderr"].get<double>(), 0.0);
  }
  const double d1 = shallow["depth"], d2 = deep["depth"];
  EXPECT_GT(d2 - d1, 4.0) << "achieved depths " << d1 << " and " << d2;
  const double f1 = shallow["means"]["F_D"]["mean"], e1 = shallow["means"]["F_D"]["stderr"];
  const double f2 = deep["means"]["F_D"]["mean"], e2 = deep["means"]["F_D"]["stderr"];
  EXPECT_GT(f2 - f1, 3 * std::hypot(e1, e2)) << "F_D " << f1 << " +- " << e1 << " at h = " << d1 << ", " << f2
                                             << " +- " << e2 << " at h = " << d2;

  // Every output is there and readable.
  const fs::path dir = root / "deep";
  for (const char* f : {"config.toml", "series.csv", "summary.json", "profile_theta.csv", "final.ckpt"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const auto series = io::read_table(dir / "series.csv");
  EXPECT_EQ(series.rows(), deep["samples"].get<std::size_t>());
  EXPECT_NEAR(series.column("t").back(), 12.0, 1e-9);  // travel / velocity
  const auto profile = io::read_table(dir / "profile_theta.csv");
  double drag_sum = 0;
  for (double d : profile.column("drag")) drag_sum += d;
  EXPECT_NEAR(drag_sum, f2, 0.1 * std::fabs(f2)) << "theta profile sums to the mean drag";
  // The resolved configuration reproduces itself, and the final checkpoint loads.
  const auto resolved = config::load_config(dir / "config.toml");
  EXPECT_EQ(config::to_toml(resolved), io::read_file(dir / "config.toml"));
  EXPECT_NO_THROW(io::read_checkpoint(dir / "final.ckpt"));
  fs::remove_all(root);
}

}  // namespace

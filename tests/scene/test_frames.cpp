// ParaView frames and the contact network of a drag run (output.vtk_every,
// output.contacts_every), read back with an independent reader (Debian's
// meshio, through vtu_to_text.py): the last frame holds exactly the final
// checkpoint's positions, radii and velocities; the contact forces sum, per
// disk, to its net force less gravity; contacts.dump has the same contacts;
// and a resumed run writes the same frames as one that never stopped.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "config/time_step.hpp"
#include "fmt/format.h"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "run/drag_run.hpp"
#include "tiny_bed.hpp"

namespace {

using namespace dragdem;
namespace fs = std::filesystem;

const fs::path kRoot = fs::temp_directory_path() / ("dragdem-frames-test-" + std::to_string(getpid()));

// name -> values of one .vtu, as meshio read them.
std::map<std::string, std::vector<double>> read_vtu(const fs::path& vtu) {
  const fs::path txt = vtu.string() + ".txt";
  const std::string cmd = std::string(DRAGDEM_PYTHON) + " " + DRAGDEM_SOURCE_DIR + "/tests/scene/vtu_to_text.py '" +
                          vtu.string() + "' > '" + txt.string() + "'";
  if (std::system(cmd.c_str()) != 0) return {};
  std::map<std::string, std::vector<double>> out;
  std::istringstream in(io::read_file(txt));
  for (std::string l; std::getline(in, l);) {
    std::istringstream ls(l);
    std::string kind, name;
    ls >> kind;
    if (kind == "point" || kind == "cell" || kind == "cells") ls >> name;
    auto& v = out[kind == "points" ? kind : kind + " " + name];
    for (double x; ls >> x;) v.push_back(x);
  }
  return out;
}

config::Config frames_config(std::int64_t& steps) {
  auto c = dragdem::testing::tiny_bed("frames");
  c.intruder.travel = 1.0;
  c.output.checkpoint_every = 0;
  const auto ts = config::choose_time_step(c, c.intruder.velocity + c.time.impact_margin);
  steps = std::llround(c.intruder.travel / c.intruder.velocity / ts.dt);
  c.output.vtk_every = static_cast<int>(steps / 4);  // 4 frames, the last at the final step
  c.output.contacts_every = static_cast<int>(steps / 4);
  c.output.dump_every = static_cast<int>(steps / 4);
  return c;
}

class Frames : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(kRoot);
    run::RunOptions o;
    o.output = kRoot / "straight";
    o.quiet = true;
    run::run_drag(frames_config(steps_), o);
  }
  static void TearDownTestSuite() { fs::remove_all(kRoot); }
  static inline std::int64_t steps_ = 0;
};

TEST_F(Frames, TheLastFrameIsTheFinalCheckpointExactly) {
  ASSERT_EQ(steps_ % 4, 0) << "the test wants the last frame at the final step";
  const auto g = read_vtu(kRoot / "straight" / "vtk" / "grains_000004.vtu");
  ASSERT_FALSE(g.empty()) << "meshio could not read the frame";
  const auto ck = io::read_checkpoint(kRoot / "straight" / "final.ckpt");
  const auto& ps = ck.particles;
  const auto& id = g.at("point id");
  ASSERT_EQ(id.size(), ps.size());
  ASSERT_EQ(g.at("points").size(), 3 * ps.size());
  for (std::size_t k = 0; k < id.size(); ++k) {
    const auto i = ps.index_of_id(static_cast<std::uint32_t>(id[k]));
    EXPECT_EQ(g.at("points")[3 * k], ps.x[i]);
    EXPECT_EQ(g.at("points")[3 * k + 1], ps.y[i]);
    EXPECT_EQ(g.at("point radius")[k], ps.radius[i]);
    EXPECT_EQ(g.at("point velocity")[3 * k], ps.vx[i]);
    EXPECT_EQ(g.at("point velocity")[3 * k + 1], ps.vy[i]);
    EXPECT_EQ(g.at("point spin")[k], ps.omega[i]);
    EXPECT_EQ(g.at("point role")[k], static_cast<double>(ps.role[i]));
  }
  const std::string pvd = io::read_file(kRoot / "straight" / "frames.pvd");
  for (const char* part : {"vtk/grains_000004.vtu", "vtk/contacts_000004.vtu", "vtk/outline_000004.vtu"})
    EXPECT_NE(pvd.find(part), std::string::npos) << part;
}

TEST_F(Frames, ContactForcesSumToEachDisksNetForceLessGravity) {
  for (int n = 1; n <= 4; ++n) {
    SCOPED_TRACE(n);
    const auto dir = kRoot / "straight" / "vtk";
    const auto g = read_vtu(dir / fmt::format("grains_{:06d}.vtu", n));
    const auto c = read_vtu(dir / fmt::format("contacts_{:06d}.vtu", n));
    ASSERT_FALSE(g.empty());
    ASSERT_FALSE(c.empty());
    std::map<long, std::pair<double, double>> sum;
    const auto &ii = c.at("cell id_i"), &jj = c.at("cell id_j"), &f = c.at("cell force_on_i");
    ASSERT_GT(ii.size(), 100u) << "a bed has many contacts";
    for (std::size_t k = 0; k < ii.size(); ++k) {
      auto& a = sum[std::lround(ii[k])];
      a.first += f[3 * k];
      a.second += f[3 * k + 1];
      auto& b = sum[std::lround(jj[k])];
      b.first -= f[3 * k];
      b.second -= f[3 * k + 1];
      // normal and tangential parts make up the force
      const double fn = c.at("cell normal_force")[k], ft = c.at("cell tangential_force")[k];
      EXPECT_NEAR(fn * fn + ft * ft, f[3 * k] * f[3 * k] + f[3 * k + 1] * f[3 * k + 1],
                  1e-9 * (1 + fn * fn + ft * ft));
      EXPECT_GT(c.at("cell overlap")[k], 0);
    }
    const auto &id = g.at("point id"), &role = g.at("point role"), &force = g.at("point force"),
               &mass = g.at("point mass");
    for (std::size_t k = 0; k < id.size(); ++k) {
      const auto it = sum.find(std::lround(id[k]));
      const double cx = it == sum.end() ? 0 : it->second.first, cy = it == sum.end() ? 0 : it->second.second;
      // Gravity (g = 1) pulls the grains only.
      const double gy = role[k] == static_cast<double>(Role::Grain) ? -mass[k] : 0.0;
      const double scale = 1e-9 * (1 + std::abs(cx) + std::abs(cy) + mass[k]);
      EXPECT_NEAR(force[3 * k], cx, scale) << "disk " << id[k];
      if (role[k] == static_cast<double>(Role::Grain)) {
        EXPECT_NEAR(force[3 * k + 1], cy + gy, scale) << "disk " << id[k];
      }
    }
  }
}

TEST_F(Frames, TheContactsDumpHasTheFramesContacts) {
  const std::string dump = io::read_file(kRoot / "straight" / "contacts.dump");
  std::size_t frames = 0;
  for (std::size_t at = dump.find("ITEM: TIMESTEP"); at != std::string::npos; at = dump.find("ITEM: TIMESTEP", at + 1))
    ++frames;
  EXPECT_EQ(frames, 4u);
  EXPECT_NE(dump.find("ITEM: ENTRIES id1 id2 px py fn ft overlap fx fy"), std::string::npos);
  const auto c = read_vtu(kRoot / "straight" / "vtk" / "contacts_000004.vtu");
  const auto last = dump.rfind("ITEM: NUMBER OF ENTRIES\n");
  ASSERT_NE(last, std::string::npos);
  EXPECT_EQ(std::stoul(dump.substr(last + 24)), c.at("cell id_i").size());
}

TEST_F(Frames, AResumedRunWritesTheSameFrames) {
  std::int64_t steps = 0;
  const auto c = frames_config(steps);
  run::RunOptions o;
  o.output = kRoot / "stopped";
  o.quiet = true;
  o.stop_at_step = steps / 2 + 7;  // after frame 2, before frame 3
  EXPECT_THROW(run::run_drag(c, o), run::Interrupted);
  run::RunOptions r;
  r.resume = kRoot / "stopped";
  r.quiet = true;
  run::run_drag({}, r);
  // dump.lammpstrj too: a resume used to truncate it to the frames after the checkpoint.
  for (const std::string f : {"frames.pvd", "contacts.dump", "dump.lammpstrj", "vtk/grains_000002.vtu", "vtk/grains_000004.vtu",
                              "vtk/contacts_000003.vtu", "vtk/outline_000004.vtu"})
    EXPECT_EQ(io::read_file(kRoot / "stopped" / f), io::read_file(kRoot / "straight" / f)) << f;
}

}  // namespace

// The contact law and integrator against LAMMPS itself: two-body
// trajectories computed by the Debian `lmp` (gran/hertz/history + nve/sphere,
// tools/lammps-fixtures) are replayed by the engine and compared at every
// dumped step. The goal is bit-for-bit agreement; the test demands 1e-10
// relative to each column's scale over the whole trajectory.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "engine/engine.hpp"
#include "nlohmann/json.hpp"

namespace {

using namespace dragdem;
using nlohmann::json;

const char* kColumns[] = {"x", "y", "vx", "vy", "omega", "fx", "fy", "torque"};

struct Row {
  long step;
  int id;
  double v[8];
};

json load_json(const std::string& file) {
  std::ifstream in(file);
  EXPECT_TRUE(in) << "missing fixture " << file;
  return json::parse(in);
}

std::vector<std::vector<double>> load_csv(const std::string& file) {
  std::ifstream in(file);
  EXPECT_TRUE(in) << "missing fixture " << file;
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) r.push_back(std::stod(cell));
    rows.push_back(r);
  }
  return rows;
}

struct Replay {
  json meta;
  std::unique_ptr<engine::Engine> e;
};

Replay start(const std::string& name) {
  Replay r;
  r.meta = load_json(std::string(DRAGDEM_FIXTURES) + "/lammps/" + name + ".json");
  const json& m = r.meta;
  Particles ps;
  for (const auto& p : m["particles"]) {
    ParticleInit in;
    in.x = p["x"];
    in.y = p["y"];
    in.vx = p["vx"];
    in.vy = p["vy"];
    in.omega = p["omega"];
    in.radius = 0.5 * p["diameter"].get<double>();
    in.mass = p["mass"];
    const std::string role = p["role"];
    in.role = role == "grain" ? Role::Grain : role == "fixed" ? Role::Wall : Role::Intruder;
    ps.add(in, 1.0);
  }
  engine::EngineParams ep;
  ep.contact = {m["kn"], m["kt"], m["gamma_n"], m["gamma_t"], m["mu"], m["limit_damping"]};
  ep.dt = m["dt"];
  ep.inertia = integrate::parse_inertia(m["inertia"]);
  ep.gravity = m["gravity"];
  ep.box_width = m["box"]["xhi"].get<double>() - m["box"]["xlo"].get<double>();
  EXPECT_EQ(m["box"]["xlo"].get<double>(), 0.0);
  ep.skin = m["skin"];
  ep.max_overlap_fraction = 1.0;
  ep.y_floor = -1e9;
  ep.y_ceiling = 1e9;
  r.e = std::make_unique<engine::Engine>(std::move(ps), ep);
  if (m.contains("move_velocity")) r.e->set_intruder_velocity(m["move_velocity"][0], m["move_velocity"][1]);
  r.e->setup();
  return r;
}

// Replays a fixture and returns the largest relative difference per column.
struct Comparison {
  std::map<std::string, double> worst;  // column -> max |ours - lammps| / column scale
  long values = 0, identical = 0, contact_steps = 0;
};

Comparison replay(const std::string& name) {
  Replay r = start(name);
  const json& m = r.meta;
  const auto rows = load_csv(std::string(DRAGDEM_FIXTURES) + "/lammps/" + name + ".csv");
  // Column scales: the largest magnitude over the trajectory (grains only).
  double scale[8] = {};
  for (const auto& row : rows)
    for (int c = 0; c < 8; ++c) scale[c] = std::max(scale[c], std::fabs(row[2 + c]));
  Comparison cmp;
  const long steps = m["steps"], every = m["dump_every"];
  std::size_t next = 0;
  auto compare_step = [&](long step) {
    const Particles& ps = r.e->particles();
    for (; next < rows.size() && static_cast<long>(rows[next][0]) == step; ++next) {
      const auto& row = rows[next];
      const auto slot = ps.index_of_id(static_cast<std::uint32_t>(row[1]) - 1);
      const bool grain = ps.role[slot] == Role::Grain;
      const double ours[8] = {ps.x[slot],  ps.y[slot],  ps.vx[slot], ps.vy[slot],
                              ps.omega[slot], ps.fx[slot], ps.fy[slot], ps.torque[slot]};
      // LAMMPS's fix freeze zeroes the forces of frozen and moved disks, so
      // only their kinematics are compared here (their forces: freeze.csv).
      for (int c = 0; c < (grain ? 8 : 5); ++c) {
        const double d = std::fabs(ours[c] - row[2 + c]);
        ++cmp.values;
        if (d == 0) ++cmp.identical;
        const double rel = scale[c] > 0 ? d / scale[c] : d;
        cmp.worst[kColumns[c]] = std::max(cmp.worst[kColumns[c]], rel);
      }
    }
  };
  compare_step(0);
  for (long s = 1; s <= steps; ++s) {
    r.e->step();
    if (r.e->list().touching() > 0) ++cmp.contact_steps;
    if (s % every == 0) compare_step(s);
  }
  EXPECT_EQ(next, rows.size()) << name << ": not every fixture row was compared";
  return cmp;
}

class LammpsFixture : public ::testing::TestWithParam<const char*> {};

TEST_P(LammpsFixture, TrajectoryMatchesLammpsTo1e10) {
  const std::string name = GetParam();
  const Comparison c = replay(name);
  EXPECT_GT(c.contact_steps, 100) << name << ": the fixture must exercise a real contact";
  for (const auto& [col, w] : c.worst) EXPECT_LE(w, 1e-10) << name << ": column " << col;
  RecordProperty("identical_fraction", std::to_string(double(c.identical) / double(c.values)));
  std::printf("%s: %ld of %ld values bit-identical to LAMMPS, %ld steps in contact\n", name.c_str(), c.identical,
              c.values, c.contact_steps);
}

INSTANTIATE_TEST_SUITE_P(Cases, LammpsFixture,
                         ::testing::Values("head_on", "oblique_slide", "oblique_stick", "oblique_disc", "fixed_disk",
                                           "moving_disk", "long_contact"));

// The force and torque that grains exert on fixed and moved disks (what the
// intruder observables sum) against LAMMPS's fix freeze totals.
class FrozenForce : public ::testing::TestWithParam<const char*> {};

TEST_P(FrozenForce, MatchesFixFreeze) {
  const std::string name = GetParam();
  Replay r = start(name);
  const auto rows = load_csv(std::string(DRAGDEM_FIXTURES) + "/lammps/" + name + ".freeze.csv");
  const long steps = r.meta["steps"], every = r.meta["dump_every"];
  double scale = 0;
  for (const auto& row : rows) scale = std::max({scale, std::fabs(row[1]), std::fabs(row[2])});
  ASSERT_GT(scale, 0);
  std::size_t next = 0;
  double worst = 0, worst_t = 0, tscale = 0;
  for (const auto& row : rows) tscale = std::max(tscale, std::fabs(row[3]));
  for (long s = 0; s <= steps; ++s) {
    if (s > 0) r.e->step();
    if (s % every != 0) continue;
    const Particles& ps = r.e->particles();
    double fx = 0, fy = 0, tz = 0;
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (ps.role[i] != Role::Grain) {
        fx += ps.fx[i];
        fy += ps.fy[i];
        tz += ps.torque[i];
      }
    ASSERT_LT(next, rows.size());
    ASSERT_EQ(static_cast<long>(rows[next][0]), s);
    worst = std::max({worst, std::fabs(fx - rows[next][1]) / scale, std::fabs(fy - rows[next][2]) / scale});
    // LAMMPS's hook cannot see the setup (step 0) torque; it records 0 there.
    if (s > 0 && tscale > 0) worst_t = std::max(worst_t, std::fabs(tz - rows[next][3]) / tscale);
    ++next;
  }
  EXPECT_LE(worst, 1e-10);
  EXPECT_LE(worst_t, 1e-10);
}

INSTANTIATE_TEST_SUITE_P(Cases, FrozenForce, ::testing::Values("fixed_disk", "moving_disk", "long_contact"));

TEST(LammpsFixture, LongContactSurvivesManyRebuilds) {
  // The long contact fixture rebuilds the neighbour list hundreds of times
  // during one contact (skin 0.002); the history must ride through them.
  Replay r = start("long_contact");
  const long steps = r.meta["steps"];
  long builds_in_contact = 0, last_builds = r.e->profile().builds;
  for (long s = 1; s <= steps; ++s) {
    r.e->step();
    if (r.e->profile().builds != last_builds && r.e->list().touching() > 0) ++builds_in_contact;
    last_builds = r.e->profile().builds;
  }
  EXPECT_GT(builds_in_contact, 500);
  EXPECT_EQ(r.e->profile().builds - 1, r.meta["neighbor_builds"].get<long>())
      << "same rebuild rule as LAMMPS (our count includes the setup build)";
}

}  // namespace

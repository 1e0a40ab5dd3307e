// Coarse-grained stress in a bed at rest under gravity (issue 35): averaged
// over the periodic width, its divergence balances the weight, d sigma_yy /
// dy = -rho g, and sigma_yy grows linearly with depth (lithostatic), in the
// bed's interior, away from the wall and the free surface where the kernel
// reaches out of the bed.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "io/checkpoint.hpp"
#include "observe/coarse_grain.hpp"
#include "observe/contact_forces.hpp"
#include "run/bed.hpp"
#include "run/engine_setup.hpp"
#include "tiny_bed.hpp"

namespace {

using namespace dragdem;
namespace fs = std::filesystem;

struct Rows {
  std::vector<double> y, syy, rho;
};

// A settled bed without intruder (320 grains, W = 16) after one force pass, and its free surface.
std::unique_ptr<engine::Engine> settled_bed(double& surface) {
  const fs::path cache = fs::temp_directory_path() / ("dragdem-fields-bed-" + std::to_string(getpid()));
  auto c = dragdem::testing::tiny_bed("fields");
  c.bed.width = 16;
  c.bed.grains = 320;
  c.bed.placement = config::Placement::Inserted;
  c.bed.cache = cache.string();
  c.output.checkpoint_every = 0;
  run::PrepareOptions po;
  po.quiet = true;
  (void)run::prepare_bed(c, po);
  auto base = io::read_checkpoint(cache / ("bed-base-" + run::base_bed_key(c) + ".ckpt"));
  fs::remove_all(cache);
  surface = base.meta.at("surface_height").get<double>();
  auto e = run::engine_from(base, run::engine_params(c, base.dt, c.bed.width));
  e->step();  // the contact forces of a force pass of this engine
  return e;
}

// Row means over x of sigma_yy and the density of a settled bed without intruder.
Rows settled_bed_rows(double& surface) {
  const auto e = settled_bed(surface);
  observe::CgGrid g{-8, 7.75, 0, surface, 0.25, observe::CgKernel::Gaussian, 1.0};
  observe::CgSums s(g.points());
  observe::cg_accumulate(g, e->particles(), observe::contact_forces(*e), {8, 0}, e->params().box_width, s);
  const auto f = observe::cg_fields(s, g.points(), 0);
  Rows r;
  const auto nx = static_cast<std::size_t>(g.nx());
  for (int j = 0; j < g.ny(); ++j) {
    double syy = 0, rho = 0;
    for (std::size_t i = 0; i < nx; ++i) {
      syy += f.syy[static_cast<std::size_t>(j) * nx + i] / static_cast<double>(nx);
      rho += f.density[static_cast<std::size_t>(j) * nx + i] / static_cast<double>(nx);
    }
    r.y.push_back(g.y_min + j * g.spacing);
    r.syy.push_back(syy);
    r.rho.push_back(rho);
  }
  return r;
}

TEST(FieldsBed, TheStressOfABedAtRestBalancesItsWeightAndGrowsLinearlyWithDepth) {
  double surface = 0;
  const Rows r = settled_bed_rows(surface);
  ASSERT_GT(surface, 12.0) << "the bed must have an interior";
  // The interior: 3 kernel widths above the wall's top and below the surface.
  double weight = 0, gradient = 0;
  std::vector<double> ys, ss;
  for (std::size_t j = 1; j + 1 < r.y.size(); ++j) {
    if (r.y[j] < 4.0 || r.y[j] > surface - 3.0) continue;
    gradient += (r.syy[j + 1] - r.syy[j - 1]) / (r.y[j + 1] - r.y[j - 1]);
    weight += r.rho[j];  // g = 1
    ys.push_back(r.y[j]);
    ss.push_back(r.syy[j]);
  }
  ASSERT_GE(ys.size(), 8u);
  EXPECT_NEAR(gradient / weight, -1.0, 0.05) << "momentum balance: d sigma_yy / dy = -rho g";
  // Linear in depth: the straight line through the interior explains it.
  const double n = static_cast<double>(ys.size());
  double my = 0, ms = 0;
  for (std::size_t k = 0; k < ys.size(); ++k) my += ys[k] / n, ms += ss[k] / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t k = 0; k < ys.size(); ++k) {
    sxy += (ys[k] - my) * (ss[k] - ms);
    sxx += (ys[k] - my) * (ys[k] - my);
    syy += (ss[k] - ms) * (ss[k] - ms);
  }
  EXPECT_LT(sxy, 0) << "sigma_yy grows with depth";
  EXPECT_GT(sxy * sxy / (sxx * syy), 0.99) << "R^2 of sigma_yy against y";
}

// A run passes only the contacts near its grid (observe::cg_window): the
// sums must be the same bits as with every contact, across the periodic edge too.
TEST(FieldsBed, OnlyTheContactsNearTheGridAreNeededAndTheyGiveTheSameBits) {
  double surface = 0;
  const auto e = settled_bed(surface);
  const double W = e->params().box_width;
  for (const Vec2 centre : {Vec2{8, 6}, Vec2{0.5, 6}}) {  // the second grid reaches across x = 0
    const observe::CgGrid g{-2, 2, -1, 1, 0.25, observe::CgKernel::Gaussian, 0.5};
    const auto all = observe::contact_forces(*e);
    const auto window = observe::cg_window(g, e->particles(), centre, W);
    const auto near = observe::contact_forces(*e, &window);
    EXPECT_LT(near.size(), all.size() / 2) << "a small grid needs few of the contacts";
    EXPECT_GT(near.size(), 0u);
    observe::CgSums a(g.points()), b(g.points());
    observe::cg_accumulate(g, e->particles(), all, centre, W, a);
    observe::cg_accumulate(g, e->particles(), near, centre, W, b);
    EXPECT_EQ(a.values, b.values);
  }
}

}  // namespace

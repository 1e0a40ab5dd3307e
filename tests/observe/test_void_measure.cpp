// The void behind the body (observe/void_measure.hpp) on synthetic packing
// fields around S1 (the 10 x 10 square): the area, reach and bulk packing of a
// void built by hand, and the low regions that are not the body's void.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "core/error.hpp"
#include "observe/void_measure.hpp"

namespace {

using namespace dragdem;

observe::CgGrid grid() {
  observe::CgGrid g;
  g.x_min = -20, g.x_max = 20, g.y_min = -20, g.y_max = 20, g.spacing = 0.5, g.width = 1.0;
  return g;
}

// Bulk 0.8; a thin low skin within 1 d of the square (as the kernel reaching
// into the body gives); `extra` may lower other points.
std::vector<double> field(const std::function<bool(Vec2)>& low) {
  const auto g = grid();
  const auto s = body::default_shape("S1");
  std::vector<double> phi(g.points(), 0.8);
  for (std::size_t k = 0; k < g.points(); ++k) {
    const Vec2 p = g.point(k);
    const double d = body::signed_distance(s, p);
    if (d <= 0) phi[k] = 0.0;
    else if (d <= 1.0) phi[k] = 0.3;
    if (d > 0 && low(p)) phi[k] = 0.1;
  }
  return phi;
}

TEST(VoidMeasure, TheVoidBuiltBehindTheBodyIsMeasuredAsBuilt) {
  // Behind the square (x < -5) from x = -12, y = -3 .. 6.
  const auto phi = field([](Vec2 p) { return p.x >= -12 && p.x < -5 && p.y >= -3 && p.y <= 6; });
  const auto m = observe::measure_void(grid(), phi, body::default_shape("S1"));
  EXPECT_DOUBLE_EQ(m.bulk_packing, 0.8);
  EXPECT_DOUBLE_EQ(m.threshold, 0.4);
  // Beyond the 1 d skin: x = -12 .. -6.5 (12 columns), y = -3 .. 6 (19 rows),
  // and the three points past the skin's rounded corner at (-5, 5):
  // (-5.5, 6), (-6, 5.5) and (-6, 6), each more than 1 d from it.
  EXPECT_EQ(m.points, 12 * 19 + 3);
  EXPECT_DOUBLE_EQ(m.area, (12 * 19 + 3) * 0.25);
  EXPECT_DOUBLE_EQ(m.top, 6.0);
  EXPECT_DOUBLE_EQ(m.bottom, -3.0);
  EXPECT_DOUBLE_EQ(m.length, 12.0);
}

TEST(VoidMeasure, LowPackingAwayFromTheBodyOrAheadOfItIsNotItsVoid) {
  // A free surface above (y > 15) and a cap ahead (x > 6): neither counts, and
  // the skin alone is no void.
  const auto phi = field([](Vec2 p) { return p.y > 15 || (p.x > 6 && std::abs(p.y) < 3); });
  const auto m = observe::measure_void(grid(), phi, body::default_shape("S1"));
  EXPECT_EQ(m.points, 0);
  EXPECT_EQ(m.area, 0.0);
  EXPECT_TRUE(std::isnan(m.top) && std::isnan(m.bottom) && std::isnan(m.length));
  // The same free surface joined to the body by a channel is counted, channel and all.
  const auto joined = field([](Vec2 p) { return p.y > 15 || (p.x >= -8 && p.x < -5 && p.y > 0); });
  const auto j = observe::measure_void(grid(), joined, body::default_shape("S1"));
  EXPECT_DOUBLE_EQ(j.top, 20.0);
  EXPECT_DOUBLE_EQ(j.length, 20.0);
}

TEST(VoidMeasure, BadInputIsRefused) {
  const auto phi = field([](Vec2) { return false; });
  const auto s = body::default_shape("S1");
  EXPECT_THROW(observe::measure_void(grid(), phi, s, 1.0), Error);
  EXPECT_THROW(observe::measure_void(grid(), phi, s, 0.0), Error);
  EXPECT_THROW(observe::measure_void(grid(), std::vector<double>(10, 0.8), s), Error);
  auto small = grid();
  small.x_min = -6, small.x_max = 6, small.y_min = -6, small.y_max = 6;
  EXPECT_THROW(observe::measure_void(small, std::vector<double>(small.points(), 0.8), s), Error);
  const auto e = observe::void_json_or_error(small, std::vector<double>(small.points(), 0.8), s);
  EXPECT_NE(e.at("error").get<std::string>().find("3 d from the body"), std::string::npos);
}

}  // namespace

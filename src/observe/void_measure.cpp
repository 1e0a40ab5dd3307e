#include "observe/void_measure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "core/error.hpp"

namespace dragdem::observe {
namespace {

constexpr double kBulkDistance = 3.0;  // d from the body: beyond the body's own disturbance of the kernel

double median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

// The void points reachable from the body's skin through void points (4-neighbours).
std::vector<char> connected_to_body(const CgGrid& g, const std::vector<char>& is_void, const std::vector<double>& dist,
                                    double skin) {
  const int nx = g.nx(), ny = g.ny();
  std::vector<char> seen(is_void.size(), 0);
  std::vector<std::size_t> todo;
  for (std::size_t k = 0; k < is_void.size(); ++k)
    if (is_void[k] && dist[k] <= skin) seen[k] = 1, todo.push_back(k);
  while (!todo.empty()) {
    const std::size_t k = todo.back();
    todo.pop_back();
    const int i = static_cast<int>(k % nx), j = static_cast<int>(k / nx);
    const int ni[4] = {i - 1, i + 1, i, i}, nj[4] = {j, j, j - 1, j + 1};
    for (int n = 0; n < 4; ++n) {
      if (ni[n] < 0 || ni[n] >= nx || nj[n] < 0 || nj[n] >= ny) continue;
      const std::size_t m = static_cast<std::size_t>(nj[n]) * nx + ni[n];
      if (is_void[m] && !seen[m]) seen[m] = 1, todo.push_back(m);
    }
  }
  return seen;
}

}  // namespace

VoidMeasure measure_void(const CgGrid& g, std::span<const double> packing, const body::ShapeSpec& shape,
                         double share) {
  if (!(share > 0 && share < 1))
    throw Error(fmt::format("void share {}: expected a share of the bulk packing in (0, 1)", share));
  if (packing.size() != g.points())
    throw Error(fmt::format("{} packing values for a grid of {} x {} points", packing.size(), g.nx(), g.ny()));
  std::vector<double> dist(g.points()), far;
  for (std::size_t k = 0; k < g.points(); ++k) {
    dist[k] = body::signed_distance(shape, g.point(k));
    if (dist[k] >= kBulkDistance && std::isfinite(packing[k])) far.push_back(packing[k]);
  }
  if (far.empty()) throw Error("the fields' grid reaches nowhere 3 d from the body: no bulk packing to compare with");
  VoidMeasure m;
  m.share = share;
  m.bulk_packing = median(far);
  m.threshold = share * m.bulk_packing;
  std::vector<char> is_void(g.points(), 0);
  for (std::size_t k = 0; k < g.points(); ++k)
    is_void[k] = dist[k] > 0 && g.point(k).x < 0 && !(packing[k] >= m.threshold);
  const double skin = g.width;
  const auto reached = connected_to_body(g, is_void, dist, skin);
  double top = -std::numeric_limits<double>::infinity(), bottom = -top, back = top;
  for (std::size_t k = 0; k < g.points(); ++k) {
    if (!reached[k] || dist[k] <= skin) continue;
    const Vec2 p = g.point(k);
    ++m.points;
    top = std::max(top, p.y), bottom = std::min(bottom, p.y), back = std::max(back, -p.x);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  m.area = m.points * g.spacing * g.spacing;
  m.top = m.points ? top : nan;
  m.bottom = m.points ? bottom : nan;
  m.length = m.points ? back : nan;
  return m;
}

nlohmann::json void_json(const VoidMeasure& m) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"share", m.share},          {"bulk_packing", m.bulk_packing}, {"threshold", m.threshold},
          {"points", m.points},        {"area", m.area},                 {"top", num(m.top)},
          {"bottom", num(m.bottom)},   {"length", num(m.length)}};
}

nlohmann::json void_json_or_error(const CgGrid& g, std::span<const double> packing, const body::ShapeSpec& shape) {
  try {
    return void_json(measure_void(g, packing, shape));
  } catch (const Error& e) {
    return {{"error", e.what()}};
  }
}

}  // namespace dragdem::observe

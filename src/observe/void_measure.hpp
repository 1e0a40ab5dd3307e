#pragma once
// The void behind the intruder in its coarse-grained packing field (issue 35):
// the paper reads flow detachment off pictures (Fig. 6, "detachment above the
// intruder from v = 8, on both sides by v = 18"); this measures it.
//
// A grid point is void when its packing is below `share` times the bulk
// packing (the median over points at least 3 d from the body). The void
// counted is the part behind the body's centre (x < 0) that is connected to
// the body: a low-packing region elsewhere (the free surface of a shallow
// bed) is not the body's. Points within one kernel width of the outline are
// left out of the area, because the kernel reaches into the body there and
// every such point reads low whether or not grains touch it; they still join
// the void to the body.
#include <span>

#include "body/shapes.hpp"
#include "nlohmann/json.hpp"
#include "observe/coarse_grain.hpp"

namespace dragdem::observe {

struct VoidMeasure {
  double share = 0.5;         // the threshold as a share of the bulk packing
  double bulk_packing = 0.0;  // median packing 3 d or more from the body
  double threshold = 0.0;     // share * bulk_packing
  int points = 0;             // void grid points counted
  double area = 0.0;          // points * spacing^2, in d^2
  double top = 0.0;           // highest and lowest y of the void, relative to the centre (NaN if none)
  double bottom = 0.0;
  double length = 0.0;        // how far behind the centre it reaches (-min x; NaN if none)
};

// `packing`: one value per grid point (k = j * nx + i), about the centre of
// `shape`, whose nominal outline is the body's. Throws Error when the sizes
// disagree, the share is outside (0, 1), or no grid point lies 3 d from the body.
VoidMeasure measure_void(const CgGrid& g, std::span<const double> packing, const body::ShapeSpec& shape,
                         double share = 0.5);

// As summary.json's fields.void and void.csv name them (NaN as null).
nlohmann::json void_json(const VoidMeasure& m);

// The void of a run's fields at the run's end: the measure, or {"error": why}
// when the grid cannot give one (it must not fail a finished run).
nlohmann::json void_json_or_error(const CgGrid& g, std::span<const double> packing, const body::ShapeSpec& shape);

}  // namespace dragdem::observe

#pragma once
// A drag run's coarse-grained fields (observe/coarse_grain.hpp): one field
// sample every `every` samples, summed in blocks of samples, so that the
// fields of the steady state (the blocks whose midpoint lies in it) come
// with an error per grid point: the scatter
// of the blocks' fields over the square root of their number. Its state goes
// into run checkpoints, so a resumed run gives the same fields.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "nlohmann/json.hpp"
#include "observe/coarse_grain.hpp"

namespace dragdem::observe {

struct FieldRecorder {
  CgGrid grid;
  int every = 1;                   // samples between field samples
  std::int64_t block_samples = 1;  // samples (not field samples) per block
  std::vector<CgSums> blocks;

  // Adds the state of sample number `sample` (0-based) when it is a field sample.
  void add(std::int64_t sample, const Particles& ps, const std::vector<ContactForce>& contacts, Vec2 centre,
           double box_width);
  bool due(std::int64_t sample) const { return sample % every == 0; }
  nlohmann::json state() const;
  void restore(const nlohmann::json& j);
};

// The steady state's fields (blocks from first_sample on) and their errors.
struct FieldsResult {
  CgFields mean, error;
  std::int64_t field_samples = 0;
  int blocks = 0;
};
FieldsResult steady_fields(const FieldRecorder& r, std::int64_t first_sample, double body_vx);

// fields.csv (x, y relative to the body's centre, then each field and its error)
// and fields.vti (ParaView: the same grid as image data).
void write_fields(const std::filesystem::path& dir, const FieldRecorder& r, const FieldsResult& f);

}  // namespace dragdem::observe

#pragma once
// dragdem fields: a run's coarse-grained fields read back ([fields] every > 0:
// fields.csv and summary.json's "fields"), the void behind its body
// (observe/void_measure.hpp) and maps drawn by tools/fields-map.
#include <filesystem>
#include <vector>

#include "observe/void_measure.hpp"

namespace dragdem::report {

// The void of one run's steady-state fields, measured again at `share`.
// Throws Error naming the file when the run has no fields.
observe::VoidMeasure run_void(const std::filesystem::path& run_dir, double share);

struct FieldsMapsRequest {
  std::vector<std::filesystem::path> runs;
  std::filesystem::path out;  // void.csv and, with maps, <run>.png / .pdf
  double share = 0.5;
  bool maps = true;
};

// Writes out/void.csv (one row per run) and, when asked, the maps; returns the files written.
std::vector<std::filesystem::path> fields_maps(const FieldsMapsRequest& req);

}  // namespace dragdem::report

#pragma once
// What a drag run keeps of its samples: the series file, the statistics
// points and the theta histograms, and the profile written from them.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "analysis/steady_window.hpp"
#include "io/table.hpp"
#include "nlohmann/json.hpp"
#include "observe/intruder_probe.hpp"

namespace dragdem::observe {

// Per-run sampling state: the time series file, the coarse-grained series
// for statistics and the theta histograms in chunks of samples. Everything
// but the file handle goes into run checkpoints (state / restore), so a
// resumed run continues its statistics exactly.
struct Recorder {
  std::unique_ptr<io::TableWriter> series;
  int stats_bin = 10;
  std::vector<double> drag, lift, contacts, torque;  // one point per stats_bin samples
  std::vector<double> acc = std::vector<double>(4, 0.0);
  int in_bin = 0;
  std::int64_t samples = 0;
  std::int64_t chunk_samples = 1;
  std::vector<ThetaHistogram> chunks;

  analysis::DragSeries points() const { return {drag, lift, contacts, torque}; }
  // Writes the sample's row and adds it to the statistics.
  void add(const Sample& s);
  nlohmann::json state() const;
  void restore(const nlohmann::json& j);
};

// profile_theta.csv: drag, lift and contacts per contact-angle bin, summed
// over the chunks from first_sample on (the steady state), per sample.
void write_profile(const std::filesystem::path& file, const std::vector<ThetaHistogram>& chunks,
                   std::int64_t chunk_samples, std::int64_t first_sample, int bins);

}  // namespace dragdem::observe

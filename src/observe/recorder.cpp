#include "observe/recorder.hpp"

#include <algorithm>
#include <numbers>

namespace dragdem::observe {

void Recorder::add(const Sample& s) {
  series->row({s.t, s.x, s.drag, s.lift, s.torque, static_cast<double>(s.contacts)});
  acc[0] += s.drag;
  acc[1] += s.lift;
  acc[2] += s.contacts;
  acc[3] += s.torque;
  ++samples;
  if (++in_bin == stats_bin) {
    drag.push_back(acc[0] / stats_bin);
    lift.push_back(acc[1] / stats_bin);
    contacts.push_back(acc[2] / stats_bin);
    torque.push_back(acc[3] / stats_bin);
    std::fill(acc.begin(), acc.end(), 0.0);
    in_bin = 0;
  }
}

nlohmann::json Recorder::state() const {
  auto ch = nlohmann::json::array();
  for (const auto& h : chunks) ch.push_back({{"drag", h.drag}, {"lift", h.lift}, {"contacts", h.contacts}, {"samples", h.samples}});
  return {{"stats_bin", stats_bin}, {"drag", drag}, {"lift", lift}, {"contacts", contacts}, {"torque", torque},
          {"acc", acc}, {"in_bin", in_bin}, {"samples", samples}, {"chunk_samples", chunk_samples}, {"chunks", ch}};
}

void Recorder::restore(const nlohmann::json& j) {
  stats_bin = j.at("stats_bin");
  drag = j.at("drag").get<std::vector<double>>();
  lift = j.at("lift").get<std::vector<double>>();
  contacts = j.at("contacts").get<std::vector<double>>();
  torque = j.at("torque").get<std::vector<double>>();
  acc = j.at("acc").get<std::vector<double>>();
  in_bin = j.at("in_bin");
  samples = j.at("samples");
  chunk_samples = j.at("chunk_samples");
  chunks.clear();
  for (const auto& h : j.at("chunks")) {
    ThetaHistogram t(static_cast<int>(h.at("drag").size()));
    t.drag = h.at("drag").get<std::vector<double>>();
    t.lift = h.at("lift").get<std::vector<double>>();
    t.contacts = h.at("contacts").get<std::vector<double>>();
    t.samples = h.at("samples");
    chunks.push_back(std::move(t));
  }
}

void write_profile(const std::filesystem::path& file, const std::vector<ThetaHistogram>& chunks,
                   std::int64_t chunk_samples, std::int64_t first_sample, int bins) {
  ThetaHistogram sum(bins);
  for (std::size_t k = 0; k < chunks.size(); ++k)
    if (static_cast<std::int64_t>(k) * chunk_samples >= first_sample) sum.add(chunks[k]);
  io::TableWriter t(file, {"theta_lo", "theta_hi", "theta", "drag", "lift", "contacts", "drag_fraction"}, false, 10);
  double total = 0;
  for (double d : sum.drag) total += d;
  const double n = static_cast<double>(std::max<std::int64_t>(1, sum.samples));
  for (int b = 0; b < bins; ++b) {
    const double lo = -std::numbers::pi + 2 * std::numbers::pi * b / bins, hi = lo + 2 * std::numbers::pi / bins;
    t.row({lo, hi, 0.5 * (lo + hi), sum.drag[b] / n, sum.lift[b] / n, sum.contacts[b] / n,
           total != 0 ? sum.drag[b] / total : 0.0});
  }
  t.close();
}

}  // namespace dragdem::observe

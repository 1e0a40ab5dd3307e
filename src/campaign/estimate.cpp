#include "campaign/estimate.hpp"

#include <algorithm>
#include <map>
#include <ostream>
#include <filesystem>
#include <set>
#include <tuple>

#include "campaign/database.hpp"
#include "fmt/format.h"
#include "config/time_step.hpp"
#include "run/bed.hpp"
#include "run/drag_run.hpp"
#include "scene/scene.hpp"

namespace dragdem::campaign {
namespace fs = std::filesystem;
namespace {

struct CaseCost {
  double steps_max = 0, steps_min = 0;
};

CaseCost case_cost(const Case& c) {
  const auto& in = c.config.intruder;
  const auto ts = config::choose_time_step(c.config, in.velocity + c.config.time.impact_margin);
  const double per_d = 1.0 / (in.velocity * ts.dt);
  CaseCost k;
  k.steps_max = in.travel * per_d;
  k.steps_min = (in.target_error > 0 ? std::max(in.min_travel, in.check_travel) : in.travel) * per_d;
  return k;
}

// The pour's dt is the contact time at the fall speed; the drag's at v = 1 is close enough.
double pour_dt(const Case& c) { return config::choose_time_step(c.config, 2.0 + c.config.time.impact_margin).dt; }

double bed_steps(const Case& c, const EstimateOptions& opt) { return bed_settle_time(c, opt) / pour_dt(c); }

double hours(double grain_steps, double ns) { return grain_steps * ns * 1e-9 / 3600; }

std::string settle_range(const CampaignCost& t) {
  const auto lo = fmt::format("{:.0f}", t.bed_settle_min), hi = fmt::format("{:.0f}", t.bed_settle_max);
  return lo == hi ? lo : fmt::format("{} to {}", lo, hi);
}

}  // namespace

double bed_settle_time(const Case& c, const EstimateOptions& opt) {
  const double h = scene::predicted_surface(run::bed_params(c.config), run::shape_of(c.config));
  return std::min(c.config.bed.settle_max_time, std::max(opt.settle_time_min, opt.settle_time_per_height * h));
}

double bed_grain_steps(const Case& c, const EstimateOptions& opt) { return bed_steps(c, opt) * c.config.bed.grains; }

double carve_grain_steps(const Case& c, const EstimateOptions& opt) {
  return opt.carve_settle_time / pour_dt(c) * c.config.bed.grains;
}

std::vector<std::string> done_case_dirs(const std::filesystem::path& db) {
  std::vector<std::string> dirs;
  if (!std::filesystem::exists(db)) return dirs;
  Database d(db, false);
  auto st = d.prepare("SELECT dir FROM cases WHERE status = 'done'");
  while (st.step()) dirs.push_back(st.text(0));
  return dirs;
}

Pace measured_pace(const std::filesystem::path& db) {
  Pace p;
  if (!std::filesystem::exists(db)) return p;
  Database d(db, false);
  auto st = d.prepare("SELECT count(*), total(wall_seconds), total(cost) FROM cases WHERE status = 'done' AND "
                      "wall_seconds > 0 AND cost > 0");
  if (st.step()) p = Pace{static_cast<int>(st.integer(0)), st.real(1), st.real(2)};
  return p;
}

CampaignCost estimate(const Campaign& cp, const std::vector<std::string>& done_dirs, const EstimateOptions& opt) {
  const std::set<std::string> done(done_dirs.begin(), done_dirs.end());
  CampaignCost t;
  std::set<std::string> beds, pours;  // the beds to prepare; the shared beds to pour
  std::size_t poured = 0;              // beds poured around their intruders
  for (const auto& c : cp.cases) {
    ++t.cases;
    if (done.count(c.dir)) continue;
    ++t.cases_left;
    const auto k = case_cost(c);
    const double n = c.config.bed.grains;
    t.grain_steps_max += k.steps_max * n;
    t.grain_steps_min += k.steps_min * n;
    if (k.steps_max * n > t.longest_case_grain_steps) {
      t.longest_case_grain_steps = k.steps_max * n;
      t.longest_case_steps = k.steps_max;
    }
    // A bed already in the cache costs nothing.
    if (c.bed_file.empty() || fs::exists(c.bed_file) || !beds.insert(c.bed_key).second) continue;
    const bool inserted = !c.base_bed_file.empty();
    if (inserted) {
      ++t.carvings;
      t.bed_grain_steps += carve_grain_steps(c, opt);
    }
    // An inserted bed's shared bed is poured once, for all the beds carved from it.
    if (inserted && (fs::exists(c.base_bed_file) || !pours.insert(c.base_bed_file).second)) continue;
    t.bed_grain_steps += bed_grain_steps(c, opt);
    const double ts = bed_settle_time(c, opt);
    t.bed_settle_min = pours.size() + poured == 1 ? ts : std::min(t.bed_settle_min, ts);
    t.bed_settle_max = std::max(t.bed_settle_max, ts);
    poured += !inserted;
  }
  t.beds = pours.size() + poured;
  return t;
}

void print_estimate(std::ostream& out, const Campaign& cp, const std::vector<std::string>& done_dirs,
                    const EstimateOptions& opt, const Pace& pace) {
  const std::set<std::string> done(done_dirs.begin(), done_dirs.end());
  // Per series and velocity: the cases left and their grain-steps.
  std::map<std::tuple<std::string, double>, std::tuple<int, double, double, double>> rows;
  for (const auto& c : cp.cases) {
    if (done.count(c.dir)) continue;
    const auto k = case_cost(c);
    auto& [n, gmax, gmin, travel] = rows[{c.series, c.velocity}];
    ++n;
    gmax += k.steps_max * c.config.bed.grains;
    gmin += k.steps_min * c.config.bed.grains;
    travel = std::max(travel, c.config.intruder.travel);
  }
  const double ns = opt.ns_per_grain_step;
  out << fmt::format("{}: cost estimate at {} ns per grain-step on one thread\n", cp.name, ns);
  out << fmt::format("{:<10} {:>6} {:>6} {:>11} {:>12} {:>12}\n", "series", "v", "cases", "max travel",
                     "core-h (max)", "core-h (min)");
  for (const auto& [key, r] : rows) {
    const auto& [n, gmax, gmin, travel] = r;
    out << fmt::format("{:<10} {:>6g} {:>6} {:>11g} {:>12.2f} {:>12.2f}\n", std::get<0>(key), std::get<1>(key), n,
                       travel, hours(gmax, ns), hours(gmin, ns));
  }
  const auto t = estimate(cp, done_dirs, opt);
  const int cores = std::max(1, (cp.jobs > 0 ? cp.jobs : 1) * cp.threads_per_case);
  out << fmt::format(
      "{} cases ({} left), {} beds to pour{} (about {:.2f} core-h, settling for t = {}: {} x the predicted surface "
      "height, at least {})\n"
      "drag: {:.3g} grain-steps at the maximum travel ({:.1f} core-h), {:.3g} if every run stopped at min_travel "
      "({:.1f} core-h)\n"
      "longest case: {:.3g} steps, {:.1f} core-h\n"
      "on {} cores ({} job{} x {} thread{}): {:.1f} h at most, {:.1f} h at least, beds included\n",
      t.cases, t.cases_left, t.beds,
      t.carvings > 0 ? fmt::format(" and {} to carve from them (t = {} each)", t.carvings, opt.carve_settle_time) : "",
      hours(t.bed_grain_steps, ns), settle_range(t),
      opt.settle_time_per_height, opt.settle_time_min, t.grain_steps_max,
      hours(t.grain_steps_max, ns), t.grain_steps_min, hours(t.grain_steps_min, ns), t.longest_case_steps,
      hours(t.longest_case_grain_steps, ns), cores, cp.jobs, cp.jobs == 1 ? "" : "s", cp.threads_per_case,
      cp.threads_per_case == 1 ? "" : "s",
      hours(t.grain_steps_max + t.bed_grain_steps, ns) / cores, hours(t.grain_steps_min + t.bed_grain_steps, ns) / cores);
  if (pace.cases > 0 && pace.grain_steps > 0 && t.cases_left > 0) {
    const double rate = pace.wall_seconds / pace.grain_steps;  // s per grain-step at the maximum travel
    const int jobs = std::max(1, cp.jobs);
    out << fmt::format("at the pace of the {} case{} done here ({:.1f} ns per grain-step of their maximum travel): "
                       "{:.1f} h for the cases left on {} job{}, plus {:.1f} h of beds\n",
                       pace.cases, pace.cases == 1 ? "" : "s", rate * 1e9, t.grain_steps_max * rate / 3600 / jobs,
                       jobs, jobs == 1 ? "" : "s", hours(t.bed_grain_steps, ns) / cores);
  }
}

}  // namespace dragdem::campaign

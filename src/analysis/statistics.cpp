#include "analysis/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "core/error.hpp"

namespace dragdem::analysis {
namespace {

// Plateau rule constants (see block_average in the header).
constexpr double kWindowFactor = 10.0;    // accept the first level with B >= 10 tau_k
constexpr std::size_t kMinBlocks = 32;    // SE known to ~13 % at 32 blocks

// MSER constants (see mser_truncation in the header).
constexpr std::size_t kMserMinTail = 10;  // batches a candidate must leave (end effect)

void require_samples(std::span<const double> x, std::size_t needed, const char* what) {
  if (x.size() < needed) {
    throw Error(std::string(what) + ": needs at least " + std::to_string(needed) +
                " samples, got " + std::to_string(x.size()));
  }
}

double sum_of_squared_deviations(std::span<const double> x, double centre) {
  double s = 0.0;
  for (double v : x) s += (v - centre) * (v - centre);
  return s;
}

// Standard error of the mean of y if its entries were independent.
BlockingLevel level_of(std::span<const double> y, std::size_t block_size) {
  const double m = static_cast<double>(y.size());
  BlockingLevel level;
  level.block_size = block_size;
  level.blocks = y.size();
  level.std_error = std::sqrt(variance(y) / m);
  level.std_error_uncertainty = level.std_error / std::sqrt(2.0 * (m - 1.0));
  return level;
}

// One Flyvbjerg-Petersen step: average neighbouring pairs, dropping an odd
// last element. Works in place.
void halve(std::vector<double>& y) {
  const std::size_t half = y.size() / 2;
  for (std::size_t i = 0; i < half; ++i) y[i] = 0.5 * (y[2 * i] + y[2 * i + 1]);
  y.resize(half);
}

bool is_constant(std::span<const double> x) {
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  return *lo == *hi;
}

Estimate naive_estimate(std::span<const double> x) {
  Estimate e;
  e.mean = mean(x);
  e.samples = x.size();
  e.blocks = x.size();
  const BlockingLevel level = level_of(x, 1);
  e.std_error = level.std_error;
  e.std_error_uncertainty = level.std_error_uncertainty;
  return e;
}

// Index of the plateau level in `levels` (all with >= kMinBlocks blocks), and
// whether the window rule B_k >= c tau_k was met there.
std::pair<std::size_t, bool> plateau_level(const std::vector<BlockingLevel>& levels) {
  const double se0 = levels.front().std_error;
  for (std::size_t k = 0; k < levels.size(); ++k) {
    const double ratio = levels[k].std_error / se0;
    const double tau_k = 0.5 * ratio * ratio;
    if (static_cast<double>(levels[k].block_size) >= kWindowFactor * tau_k) return {k, true};
  }
  return {levels.size() - 1, false};
}

}  // namespace

double mean(std::span<const double> x) {
  require_samples(x, 1, "mean");
  double s = 0.0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

double variance(std::span<const double> x) {
  require_samples(x, 2, "variance");
  return sum_of_squared_deviations(x, mean(x)) / static_cast<double>(x.size() - 1);
}

std::vector<BlockingLevel> blocking_curve(std::span<const double> x, std::size_t min_blocks) {
  min_blocks = std::max<std::size_t>(min_blocks, 2);
  require_samples(x, min_blocks, "blocking_curve");
  std::vector<BlockingLevel> levels;
  std::vector<double> y(x.begin(), x.end());
  std::size_t block_size = 1;
  while (y.size() >= min_blocks) {
    levels.push_back(level_of(y, block_size));
    halve(y);
    block_size *= 2;
  }
  return levels;
}

Estimate block_average(std::span<const double> x) {
  require_samples(x, 2, "block_average");
  // Too few samples to form 32 blocks even of size 1: blocking cannot tell
  // anything, so report the naive error (flagged by plateau_found = false).
  if (x.size() < kMinBlocks) return naive_estimate(x);

  Estimate e;
  e.mean = mean(x);
  e.samples = x.size();
  // No fluctuations: the error is exactly zero, and the ratio defining
  // tau_int is 0/0; keep the uncorrelated value so reports stay finite.
  if (is_constant(x)) {
    e.blocks = x.size();
    e.plateau_found = true;
    e.reliable = true;
    e.effective_samples = static_cast<double>(e.samples);
    return e;
  }

  const std::vector<BlockingLevel> levels = blocking_curve(x, kMinBlocks);
  const auto [k, found] = plateau_level(levels);
  const BlockingLevel& chosen = levels[k];
  e.std_error = chosen.std_error;
  e.std_error_uncertainty = chosen.std_error_uncertainty;
  e.block_size = chosen.block_size;
  e.blocks = chosen.blocks;
  const double ratio = chosen.std_error / levels.front().std_error;
  e.tau_int = 0.5 * ratio * ratio;
  e.plateau_found = found;
  e.reliable = found;
  e.effective_samples = static_cast<double>(e.samples) / (2.0 * e.tau_int);
  return e;
}

namespace {

double autocovariance(std::span<const double> x, double m, std::size_t lag) {
  double s = 0.0;
  for (std::size_t i = 0; i + lag < x.size(); ++i) s += (x[i] - m) * (x[i + lag] - m);
  return s / static_cast<double>(x.size());
}

}  // namespace

Estimate sequence_estimate(std::span<const double> x) {
  require_samples(x, 2, "sequence_estimate");
  Estimate e;
  e.mean = mean(x);
  e.samples = x.size();
  const double n = static_cast<double>(x.size());
  const double c0 = autocovariance(x, e.mean, 0);
  if (c0 == 0.0) {
    e.reliable = true;
    e.effective_samples = n;
    return e;
  }
  const std::size_t max_lag = x.size() / 4;
  double sum = 0.0, previous = std::numeric_limits<double>::infinity();
  std::size_t lags = 0;
  bool ended = false;
  for (std::size_t k = 0; 2 * k + 1 <= max_lag; ++k) {
    const double g = std::min(previous, autocovariance(x, e.mean, 2 * k) + autocovariance(x, e.mean, 2 * k + 1));
    if (g <= 0.0) {
      ended = true;
      break;
    }
    sum += g;
    previous = g;
    lags = 2 * k + 2;
  }
  const double var_mean = std::max(c0, 2.0 * sum - c0) / n;
  e.std_error = std::sqrt(var_mean);
  e.tau_int = 0.5 * var_mean * n / c0;
  e.std_error_uncertainty = 0.5 * e.std_error * std::sqrt(2.0 * (2.0 * static_cast<double>(lags) + 1.0) / n);
  e.effective_samples = n / (2.0 * e.tau_int);
  e.blocks = x.size();
  e.reliable = ended && e.effective_samples >= kMinEffectiveSamples;
  return e;
}

Estimate steady_mean(std::span<const double> x, std::size_t start) {
  if (start > x.size()) {
    throw Error("steady_mean: start " + std::to_string(start) + " is past the end of a series of " +
                std::to_string(x.size()) + " samples");
  }
  return block_average(x.subspan(start));
}

namespace {

std::vector<double> batch_means(std::span<const double> x, std::size_t batch) {
  std::vector<double> z(x.size() / batch);
  for (std::size_t j = 0; j < z.size(); ++j) z[j] = mean(x.subspan(j * batch, batch));
  return z;
}

// MSER statistic for every truncation d = 0 .. b - kMserMinTail, from the
// suffix mean and sum of squared deviations. Welford's update run from the
// end keeps the suffix variances accurate even when the mean dwarfs the
// fluctuations (a drag of 1000 +- 1).
std::vector<double> mser_statistic(const std::vector<double>& z) {
  const std::size_t b = z.size();
  std::vector<double> mser(b - kMserMinTail + 1);
  double suffix_mean = 0.0;
  double suffix_ss = 0.0;
  for (std::size_t i = b; i-- > 0;) {
    const double count = static_cast<double>(b - i);
    const double delta = z[i] - suffix_mean;
    suffix_mean += delta / count;
    suffix_ss += delta * (z[i] - suffix_mean);
    if (i < mser.size()) mser[i] = suffix_ss / (count * count);
  }
  return mser;
}

}  // namespace

SteadyState mser_truncation(std::span<const double> x, std::size_t batch) {
  if (batch == 0) throw Error("mser_truncation: batch size must be at least 1");
  const std::vector<double> z = batch_means(x, batch);
  const std::size_t b = z.size();
  if (b < 2 * kMserMinTail) return {0, false};

  const std::vector<double> mser = mser_statistic(z);
  // First minimum: ties (a constant series) resolve to keeping all the data.
  const auto best = std::min_element(mser.begin(), mser.end());
  const std::size_t d = static_cast<std::size_t>(best - mser.begin());
  // In the last half, the "steady state" is mostly a guess from the tail.
  return {d * batch, 2 * d < b};
}

double drift_z(std::span<const double> x) {
  require_samples(x, 20, "drift_z");
  // Geweke's fractions: a transient, if any, sits at the start, so an early
  // window is compared with the settled second half.
  const std::span<const double> early = x.first(x.size() / 10);
  const Estimate last = block_average(x.last(x.size() / 2));
  // The early window is often too short to block on its own, and blocking a
  // short window underestimates its error. Under the null hypothesis (no
  // drift) both windows share one correlation time, best measured on the
  // longer one, so the early error is the larger of its own blocked value
  // and its naive value scaled by 2 tau_int of the late half.
  const Estimate first = block_average(early);
  const double scaled = std::sqrt(2.0 * last.tau_int * variance(early) / static_cast<double>(early.size()));
  const double difference = first.mean - last.mean;
  const double error = std::hypot(std::max(first.std_error, scaled), last.std_error);
  if (error == 0.0) {
    return difference == 0.0 ? 0.0 : std::copysign(std::numeric_limits<double>::infinity(), difference);
  }
  return difference / error;
}

}  // namespace dragdem::analysis

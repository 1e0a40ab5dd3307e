// Tests of the time-series statistics: known small arrays, the blocked
// standard error against the exact standard error of AR(1) noise, and MSER
// truncation on series with a known transient, and the steady window's
// continued truncation where MSER leaves a slow transient in.
#include "analysis/statistics.hpp"
#include "analysis/steady_window.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace dragdem::analysis {
namespace {

// Box-Muller on mt19937_64 bits, so the series (and these tests) are the
// same with every standard library; std::normal_distribution is not.
class Normal {
 public:
  explicit Normal(std::uint64_t seed) : rng_(seed) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform()));
    const double angle = 2.0 * std::numbers::pi * uniform();
    spare_ = r * std::sin(angle);
    has_spare_ = true;
    return r * std::cos(angle);
  }

 private:
  double uniform() {  // in (0, 1): never 0, so the log is finite
    return (static_cast<double>(rng_() >> 11) + 0.5) * 0x1p-53;
  }
  std::mt19937_64 rng_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// Stationary AR(1), x_t = phi x_{t-1} + e_t with unit innovations; x_0 is
// drawn from the stationary law so there is no start-up transient.
std::vector<double> ar1(double phi, std::size_t n, std::uint64_t seed) {
  Normal normal(seed);
  std::vector<double> x(n);
  x[0] = normal() / std::sqrt(1.0 - phi * phi);
  for (std::size_t t = 1; t < n; ++t) x[t] = phi * x[t - 1] + normal();
  return x;
}

double ar1_sigma(double phi) { return 1.0 / std::sqrt(1.0 - phi * phi); }

// Exact standard error of the mean of n consecutive AR(1) samples:
// Var = sigma_x^2 / n [(1+phi)/(1-phi) - 2 phi (1 - phi^n) / (n (1-phi)^2)].
double ar1_true_se(double phi, std::size_t n) {
  const double m = static_cast<double>(n);
  const double s2 = ar1_sigma(phi) * ar1_sigma(phi);
  const double bracket =
      (1.0 + phi) / (1.0 - phi) - 2.0 * phi * (1.0 - std::pow(phi, m)) / (m * (1.0 - phi) * (1.0 - phi));
  return std::sqrt(s2 / m * bracket);
}

double ar1_true_tau(double phi) { return 0.5 * (1.0 + phi) / (1.0 - phi); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

// ---------------------------------------------------------------- basics

TEST(Statistics, MeanAndVarianceOfKnownArrays) {
  const std::vector<double> x{1.0, 2.0, 3.0, 4.0};
  EXPECT_DOUBLE_EQ(mean(x), 2.5);
  EXPECT_DOUBLE_EQ(variance(x), 5.0 / 3.0);  // sum of squared deviations 5, n - 1 = 3
  const std::vector<double> y{-2.0, 0.0, 2.0};
  EXPECT_DOUBLE_EQ(mean(y), 0.0);
  EXPECT_DOUBLE_EQ(variance(y), 4.0);
}

TEST(Statistics, VarianceSurvivesALargeMean) {
  // A one-pass sum of squares would lose everything to cancellation here.
  const std::vector<double> x{1e9 + 1.0, 1e9 + 2.0, 1e9 + 3.0};
  EXPECT_DOUBLE_EQ(variance(x), 1.0);
}

TEST(Statistics, TooShortSeriesThrow) {
  const std::vector<double> one{1.0};
  const std::vector<double> none;
  EXPECT_THROW(mean(none), Error);
  EXPECT_THROW(variance(one), Error);
  EXPECT_THROW(block_average(one), Error);
  EXPECT_THROW(block_average(none), Error);
  EXPECT_THROW(drift_z(std::vector<double>(19, 1.0)), Error);
  const std::vector<double> x{1.0, 2.0, 3.0};
  EXPECT_THROW(steady_mean(x, 4), Error);  // start past the end
  EXPECT_THROW(steady_mean(x, 2), Error);  // one sample left
  EXPECT_THROW(mser_truncation(x, 0), Error);
  try {
    block_average(one);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("block_average"), std::string::npos) << e.what();
  }
}

TEST(Statistics, BlockingCurveOfAKnownArray) {
  const std::vector<double> x{1, 2, 3, 4, 5, 6, 7, 8, 100};  // odd tail dropped from level 1 on
  const auto levels = blocking_curve(x);
  ASSERT_EQ(levels.size(), 3u);  // 9, 4 and 2 blocks
  EXPECT_EQ(levels[1].block_size, 2u);
  EXPECT_EQ(levels[1].blocks, 4u);
  // Level 2: block means 2.5 and 6.5, variance 8, SE sqrt(8 / 2) = 2.
  EXPECT_EQ(levels[2].block_size, 4u);
  EXPECT_DOUBLE_EQ(levels[2].std_error, 2.0);
  EXPECT_DOUBLE_EQ(levels[2].std_error_uncertainty, 2.0 / std::sqrt(2.0));
}

TEST(Statistics, ConstantSeriesHasZeroError) {
  const std::vector<double> x(1000, 3.25);
  const Estimate e = block_average(x);
  EXPECT_DOUBLE_EQ(e.mean, 3.25);
  EXPECT_EQ(e.std_error, 0.0);
  EXPECT_TRUE(std::isfinite(e.tau_int));
  EXPECT_EQ(e.samples, 1000u);
  const SteadyState s = mser_truncation(x);
  EXPECT_EQ(s.start, 0u);
  EXPECT_TRUE(s.reached);
  EXPECT_EQ(drift_z(x), 0.0);
}

TEST(Statistics, FewSamplesGiveTheNaiveErrorFlagged) {
  const std::vector<double> x{1.0, 3.0, 2.0, 5.0, 4.0, 0.0, 2.0, 1.0, 3.0, 4.0};
  const Estimate e = block_average(x);
  EXPECT_DOUBLE_EQ(e.std_error, std::sqrt(variance(x) / 10.0));
  EXPECT_EQ(e.block_size, 1u);
  EXPECT_FALSE(e.plateau_found);
}

TEST(Statistics, SteadyMeanAveragesTheTail) {
  std::vector<double> x = ar1(0.0, 4096, 11);
  std::fill(x.begin(), x.begin() + 1000, 50.0);  // a "transient" to drop
  const Estimate whole = block_average(std::vector<double>(x.begin() + 1000, x.end()));
  const Estimate tail = steady_mean(x, 1000);
  EXPECT_EQ(tail.samples, 3096u);
  EXPECT_DOUBLE_EQ(tail.mean, whole.mean);
  EXPECT_DOUBLE_EQ(tail.std_error, whole.std_error);
  EXPECT_LT(std::abs(tail.mean), 5.0 * tail.std_error);
}

// ------------------------------------------------------- blocked errors

TEST(BlockAverage, IidNoiseGivesSigmaOverRootN) {
  const std::size_t n = 1u << 15;
  Normal normal(2024);
  std::vector<double> x(n);
  for (double& v : x) v = 3.0 + 2.0 * normal();
  const Estimate e = block_average(x);
  const double truth = 2.0 / std::sqrt(static_cast<double>(n));
  EXPECT_NEAR(e.std_error / truth, 1.0, 0.15);
  EXPECT_NEAR(e.tau_int, 0.5, 0.15);
  EXPECT_TRUE(e.plateau_found);
}

// The acceptance of the issue: on AR(1) noise up to phi = 0.95 with
// n = 2^15 .. 2^17, every estimate within 30 % of the exact SE, and no
// systematic bias beyond 15 %.
class BlockAverageAr1 : public ::testing::TestWithParam<double> {};

TEST_P(BlockAverageAr1, MatchesTheExactStandardError) {
  const double phi = GetParam();
  for (std::size_t n : {std::size_t{1} << 15, std::size_t{1} << 17}) {
    std::vector<double> ratios;
    std::vector<double> tau_ratios;
    for (std::uint64_t series = 0; series < 20; ++series) {
      const std::vector<double> x = ar1(phi, n, 1000 * n + series);
      const Estimate e = block_average(x);
      EXPECT_TRUE(e.plateau_found) << "phi " << phi << " n " << n << " series " << series;
      const double ratio = e.std_error / ar1_true_se(phi, n);
      EXPECT_GT(ratio, 0.7) << "phi " << phi << " n " << n << " series " << series;
      EXPECT_LT(ratio, 1.3) << "phi " << phi << " n " << n << " series " << series;
      ratios.push_back(ratio);
      tau_ratios.push_back(e.tau_int / ar1_true_tau(phi));
    }
    const auto [lo, hi] = std::minmax_element(ratios.begin(), ratios.end());
    std::printf("phi %.2f n 2^%d: SE ratio median %.3f range [%.3f, %.3f]; tau_int ratio median %.3f\n",
                phi, static_cast<int>(std::log2(static_cast<double>(n))), median(ratios), *lo, *hi,
                median(tau_ratios));
    EXPECT_GT(median(ratios), 0.85) << "phi " << phi << " n " << n;
    EXPECT_LT(median(ratios), 1.15) << "phi " << phi << " n " << n;
    // tau_int is the square of the SE ratio (times the naive tau): 30 % on the median.
    EXPECT_NEAR(median(tau_ratios), 1.0, 0.3) << "phi " << phi << " n " << n;
  }
}

INSTANTIATE_TEST_SUITE_P(Phi, BlockAverageAr1, ::testing::Values(0.5, 0.9, 0.95));

TEST(BlockAverage, TooShortForItsCorrelationIsFlagged) {
  // tau_int ~ 100 samples but only 2048 samples: no level with 32 blocks is
  // long enough, so the error is a lower bound and must say so.
  const Estimate e = block_average(ar1(0.99, 2048, 5));
  EXPECT_FALSE(e.plateau_found);
  EXPECT_EQ(e.blocks, 32u);
}

// ------------------------------------------- autocorrelation (sequence) errors

// The study's series are short for their correlation: 100 to 1000 tau. On
// such AR(1) series the sequence estimator's error must be unbiased (median
// within 12 % of the exact SE) and never far off (each in [0.5, 1.7]), where
// blocking, short of its 32 blocks of 10 tau, falls low.
class SequenceAr1 : public ::testing::TestWithParam<double> {};

TEST_P(SequenceAr1, MatchesTheExactStandardErrorOnShortSeries) {
  const double phi = GetParam();
  const double tau = ar1_true_tau(phi);
  for (double spans : {100.0, 300.0, 1000.0}) {
    const auto n = static_cast<std::size_t>(spans * tau);
    std::vector<double> ratios, blocked;
    for (std::uint64_t series = 0; series < 40; ++series) {
      const std::vector<double> x = ar1(phi, n, 7000 * n + series);
      const Estimate e = sequence_estimate(x);
      const double ratio = e.std_error / ar1_true_se(phi, n);
      EXPECT_GT(ratio, 0.5) << "phi " << phi << " n " << n << " series " << series;
      EXPECT_LT(ratio, 1.7) << "phi " << phi << " n " << n << " series " << series;
      EXPECT_NEAR(e.effective_samples, static_cast<double>(n) / (2 * e.tau_int), 1e-9 * static_cast<double>(n));
      ratios.push_back(ratio);
      blocked.push_back(block_average(x).std_error / ar1_true_se(phi, n));
    }
    EXPECT_NEAR(median(ratios), 1.0, 0.12) << "phi " << phi << " spans " << spans << " tau";
    EXPECT_GT(median(ratios), median(blocked) - 0.02) << "phi " << phi << " spans " << spans << " tau";
  }
}

INSTANTIATE_TEST_SUITE_P(Phi, SequenceAr1, ::testing::Values(0.5, 0.9, 0.98));

TEST(SequenceEstimate, IidNoiseAndItsReliability) {
  Normal normal(77);
  std::vector<double> x(4096);
  for (double& v : x) v = 1.0 + 3.0 * normal();
  const Estimate e = sequence_estimate(x);
  EXPECT_NEAR(e.std_error / (3.0 / std::sqrt(4096.0)), 1.0, 0.1);
  EXPECT_NEAR(e.tau_int, 0.5, 0.1);
  EXPECT_TRUE(e.reliable);
  // 2000 samples of tau = 50: about 20 effective samples, too few to trust.
  const Estimate short_one = sequence_estimate(ar1(0.98, 2000, 3));
  EXPECT_LT(short_one.effective_samples, kMinEffectiveSamples);
  EXPECT_FALSE(short_one.reliable);
  const Estimate flat = sequence_estimate(std::vector<double>(100, 4.0));
  EXPECT_EQ(flat.std_error, 0.0);
  EXPECT_TRUE(flat.reliable);
  EXPECT_THROW(sequence_estimate(std::vector<double>(1, 1.0)), dragdem::Error);
}

TEST(SequenceEstimate, ADriftNeverEndsTheSequenceAndIsNotReliable) {
  std::vector<double> x(4000);
  for (std::size_t t = 0; t < x.size(); ++t) x[t] = 0.01 * static_cast<double>(t);
  EXPECT_FALSE(sequence_estimate(x).reliable);
}

// ---------------------------------------------------------------- MSER

// Bias of the mean of x[start:] that a deterministic transient leaves in.
template <class Transient>
double remaining_bias(Transient f, std::size_t start, std::size_t n) {
  double sum = 0.0;
  for (std::size_t t = start; t < n; ++t) sum += f(t);
  return sum / static_cast<double>(n - start);
}

// x_t = A exp(-t/T) + AR(1) noise, A = 10 sigma_x, T = 100, n = 2^15.
// Lower side: the mean of x[start:] keeps a transient bias below its own
// (exact) standard error. Upper side: start <= t_sigma + 4T, where
// t_sigma = T ln(A / sigma_x) is when the transient falls to the noise
// amplitude; beyond t_sigma + 4T it is under 2 % of sigma_x, so cutting
// further only throws data away. MSER's minimum is flat there and noise
// moves it by about 2T (seen over 200 seeds: -1.1T .. +3.2T about t_sigma).
TEST(Mser, FindsTheEndOfAnExponentialTransient) {
  const std::size_t n = 1u << 15;
  const double tau = 100.0;
  for (double phi : {0.0, 0.5, 0.9}) {
    const double amplitude = 10.0 * ar1_sigma(phi);
    const double t_sigma = tau * std::log(amplitude / ar1_sigma(phi));
    const auto transient = [&](std::size_t t) { return amplitude * std::exp(-static_cast<double>(t) / tau); };
    for (std::uint64_t seed = 0; seed < 10; ++seed) {
      std::vector<double> x = ar1(phi, n, 77 + seed);
      for (std::size_t t = 0; t < n; ++t) x[t] += transient(t);
      const SteadyState s = mser_truncation(x);
      EXPECT_TRUE(s.reached) << "phi " << phi << " seed " << seed;
      EXPECT_LT(remaining_bias(transient, s.start, n), ar1_true_se(phi, n - s.start))
          << "phi " << phi << " seed " << seed << " start " << s.start;
      EXPECT_LE(static_cast<double>(s.start), t_sigma + 4.0 * tau) << "phi " << phi << " seed " << seed;
    }
  }
}

// A linear ramp from A = 20 sigma_x down to 0 at t_end = 2000, then noise.
// Lower side as above (bias below the SE). Upper side: start <= t_end +
// 4 % of the steady part, which would inflate the SE by at most 2 %.
TEST(Mser, FindsTheEndOfALinearRamp) {
  const std::size_t n = 1u << 15;
  const std::size_t t_end = 2000;
  for (double phi : {0.0, 0.5, 0.9}) {
    const double amplitude = 20.0 * ar1_sigma(phi);
    const auto transient = [&](std::size_t t) {
      return t < t_end ? amplitude * (1.0 - static_cast<double>(t) / t_end) : 0.0;
    };
    for (std::uint64_t seed = 0; seed < 10; ++seed) {
      std::vector<double> x = ar1(phi, n, 555 + seed);
      for (std::size_t t = 0; t < n; ++t) x[t] += transient(t);
      const SteadyState s = mser_truncation(x);
      EXPECT_TRUE(s.reached) << "phi " << phi << " seed " << seed;
      EXPECT_LT(remaining_bias(transient, s.start, n), ar1_true_se(phi, n - s.start))
          << "phi " << phi << " seed " << seed << " start " << s.start;
      EXPECT_LE(static_cast<double>(s.start), t_end + 0.04 * static_cast<double>(n - t_end))
          << "phi " << phi << " seed " << seed;
    }
  }
}

SteadyWindow window_of(const std::vector<double>& drag);

// And the steady window keeps MSER's start: the drift test passes on it.
TEST(Mser, StationaryNoiseKeepsNearlyEverything) {
  for (double phi : {0.0, 0.9}) {
    for (std::uint64_t seed = 0; seed < 5; ++seed) {
      const std::vector<double> x = ar1(phi, 1u << 14, 31 + seed);
      const SteadyState s = mser_truncation(x);
      EXPECT_TRUE(s.reached);
      EXPECT_LT(s.start, x.size() / 20) << "phi " << phi << " seed " << seed;
      EXPECT_LT(std::abs(drift_z(x)), 3.0) << "phi " << phi << " seed " << seed;
      const SteadyWindow w = window_of(x);
      EXPECT_TRUE(w.reached);
      EXPECT_EQ(w.start, s.start) << "phi " << phi << " seed " << seed;
      EXPECT_EQ(w.mser_start, s.start);
    }
  }
}

// A drift over the whole run, 20 sigma_x from start to end: the MSER
// minimum sits in the last half, and the drift test sees it too.
TEST(Mser, ASeriesThatNeverSettlesIsNotReached) {
  const std::size_t n = 1u << 14;
  for (double phi : {0.0, 0.9}) {
    for (std::uint64_t seed = 0; seed < 5; ++seed) {
      std::vector<double> x = ar1(phi, n, 99 + seed);
      for (std::size_t t = 0; t < n; ++t) x[t] += 20.0 * ar1_sigma(phi) * (1.0 - static_cast<double>(t) / n);
      const SteadyState s = mser_truncation(x);
      EXPECT_FALSE(s.reached) << "phi " << phi << " seed " << seed << " start " << s.start;
      EXPECT_GT(std::abs(drift_z(std::span<const double>(x).subspan(s.start))), 3.0);
    }
  }
}

// White noise under a transient 20 exp(-t / 1000), 20000 samples.
std::vector<double> slow_transient() {
  std::vector<double> x = ar1(0.0, 20000, 4242);
  for (std::size_t t = 0; t < x.size(); ++t) x[t] += 20.0 * std::exp(-static_cast<double>(t) / 1000.0);
  return x;
}

// MSER cuts where a transient falls to the noise amplitude; a slow one
// (T = 1000 here) then leaves a bias of several SE. drift_z catches it.
TEST(Mser, DriftTestFlagsASlowTransientThatMserLeavesIn) {
  const std::vector<double> x = slow_transient();
  const SteadyState s = mser_truncation(x);
  EXPECT_TRUE(s.reached);
  EXPECT_GT(std::abs(drift_z(std::span<const double>(x).subspan(s.start))), 3.0);
}

TEST(Mser, TooShortSeriesIsNotReached) {
  const std::vector<double> x = ar1(0.0, 99, 3);  // 19 batches of 5
  const SteadyState s = mser_truncation(x);
  EXPECT_FALSE(s.reached);
  EXPECT_EQ(s.start, 0u);
}

// ---------------------------------------------------------------- steady window

SteadyWindow window_of(const std::vector<double>& drag) {
  const std::vector<double> zero(drag.size(), 0.0);
  const auto w = steady_window({drag, zero, drag, zero});
  EXPECT_TRUE(w.has_value());
  return *w;
}

// The slow transient above: the drift test rejects what MSER keeps, and the
// start moves on by tenths until it passes; the mean from there has lost the
// bias MSER left in.
TEST(SteadyWindow, ContinuesTheTruncationPastASlowTransient) {
  const std::vector<double> x = slow_transient();
  const std::size_t n = x.size();
  const SteadyWindow w = window_of(x);
  EXPECT_TRUE(w.reached);
  EXPECT_GT(w.start, w.mser_start);
  EXPECT_EQ(w.start % (n / 10), 0u);
  EXPECT_LE(w.start, n / 2);
  EXPECT_LE(std::abs(w.drift_z), 3.0);
  EXPECT_LT(std::abs(w.drag.mean), 3.0 * w.drag.std_error);
  const double mser_mean = mean(std::span<const double>(x).subspan(w.mser_start));
  // The bias it removed: over 2 SE in what MSER kept, less than half of that now.
  EXPECT_GT(std::abs(mser_mean), 2.0 * w.drag.std_error);
  EXPECT_LT(std::abs(w.drag.mean), 0.5 * std::abs(mser_mean)) << "start " << w.start << " MSER " << w.mser_start;
}

// A drift over the whole run passes from no start up to half the series:
// not reached, and MSER's start and drift z are what is reported.
TEST(SteadyWindow, ADriftToTheEndIsNotReachedByTheContinuation) {
  const std::size_t n = 1u << 14;
  std::vector<double> x = ar1(0.0, n, 7);
  for (std::size_t t = 0; t < n; ++t) x[t] += 20.0 * (1.0 - static_cast<double>(t) / n);
  const SteadyWindow w = window_of(x);
  EXPECT_FALSE(w.reached);
  EXPECT_EQ(w.start, w.mser_start);
}

}  // namespace
}  // namespace dragdem::analysis

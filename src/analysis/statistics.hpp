#pragma once
// Statistics of sampled time series (drag, lift, contact number): where the
// start-up transient ends, and the steady-state mean with an honest standard
// error for autocorrelated data. DESIGN.md section 7: never a mean without
// its error.
//
// Methods
// - Transient: MSER-m truncation (White 1997, "An effective truncation
//   heuristic for bias reduction in simulation output", Simulation 69:323;
//   batched variant MSER-5: White, Cobb & Spratt 2000, Proc. Winter Sim. Conf.).
// - Standard error: blocking by repeated halving (Flyvbjerg & Petersen 1989,
//   "Error estimates on averages of correlated data", J. Chem. Phys. 91:461),
//   with the plateau level chosen automatically by a self-consistent window
//   rule, the blocking analogue of Sokal's automatic windowing (A. Sokal 1997,
//   "Monte Carlo methods in statistical mechanics", Cargese lectures, sec. 3).
//   The rule is documented at block_average below.
#include <cstddef>
#include <span>
#include <vector>

namespace dragdem::analysis {

// Arithmetic mean. Throws dragdem::Error on an empty series.
double mean(std::span<const double> x);

// Unbiased sample variance (denominator n - 1), computed in two passes so a
// large mean does not cancel away the fluctuations. Throws dragdem::Error
// when n < 2.
double variance(std::span<const double> x);

// A mean with its standard error.
struct Estimate {
  double mean = 0.0;
  double std_error = 0.0;              // standard error of the mean
  double std_error_uncertainty = 0.0;  // one-sigma uncertainty of std_error itself
  std::size_t samples = 0;             // length of the series averaged
  std::size_t block_size = 1;          // samples per block at the chosen level
  std::size_t blocks = 0;              // number of blocks at the chosen level
  // Integrated autocorrelation time in samples, from
  // (std_error / naive standard error)^2 = 2 tau_int; 0.5 for uncorrelated
  // data. The number of effectively independent samples is samples/(2 tau_int).
  double tau_int = 0.5;
  // True when the plateau rule was satisfied. False when the series is too
  // short to block or too short for its own correlation time: std_error is
  // then likely an underestimate, and callers should say so.
  bool plateau_found = false;
  // True when the error can be relied on: for block_average, plateau_found;
  // for sequence_estimate, the series holds at least kMinEffectiveSamples
  // effectively independent samples and the sequence ended before n / 4 lags.
  bool reliable = false;
  double effective_samples = 0;  // samples / (2 tau_int)
};

// One level of the blocking curve: the series averaged in non-overlapping
// blocks of block_size samples (the trailing remainder dropped), and the
// standard error those block means would imply if they were independent.
struct BlockingLevel {
  std::size_t block_size = 1;
  std::size_t blocks = 0;
  double std_error = 0.0;
  double std_error_uncertainty = 0.0;  // std_error / sqrt(2 (blocks - 1))
};

// The Flyvbjerg-Petersen curve: levels with block sizes 1, 2, 4, ... while at
// least min_blocks (>= 2) blocks remain. Useful for plotting and diagnostics.
// Throws dragdem::Error when the series has fewer than max(2, min_blocks)
// samples.
std::vector<BlockingLevel> blocking_curve(std::span<const double> x,
                                          std::size_t min_blocks = 2);

// Mean and blocked standard error with automatic choice of the plateau level.
//
// Plateau rule. Level k (block size B_k = 2^k) implies an integrated
// autocorrelation time tau_k = (SE_k / SE_0)^2 / 2. For correlations that
// decay fast, the blocked variance falls short of its limit by about tau/B,
// so the first level with B_k >= 10 tau_k is accepted; its standard error is
// low by about tau / (2 B) <= 5 % (on AR(1) noise the median ratio to the
// exact SE is 0.95-0.96; a larger factor would cut that bias but leave fewer
// blocks and so more scatter). Because tau_k grows towards tau as B grows,
// the first level that satisfies the condition is self-consistent, as in
// Sokal's windowing W >= c tau(W). Only levels with at least 32 blocks are
// considered, so the standard error itself is known to about 13 % or better.
// If none satisfies the rule, the last level with at least 32 blocks is
// returned with plateau_found = false.
//
// Fewer than 32 samples: too few to block, so the naive standard error
// sqrt(variance / n) is returned with plateau_found = false; it is an
// underestimate for correlated data. A constant series gives std_error 0.
// Throws dragdem::Error when n < 2.
Estimate block_average(std::span<const double> x);

// Mean and standard error from the autocorrelation function, summed by
// Geyer's initial monotone sequence estimator (C. J. Geyer 1992, "Practical
// Markov chain Monte Carlo", Statistical Science 7:473, sec. 3.3): with the
// autocovariances C_t (denominator n), the pair sums G_k = C_2k + C_2k+1 are
// summed while positive, each capped at the one before, and
// var(mean) = (2 sum G_k - C_0) / n, tau_int = var(mean) n / (2 C_0).
// Unlike blocking it needs no plateau: on AR(1) series of only 100 to 1000
// correlation times its errors are unbiased to about 10 % (test_statistics),
// where the blocking of block_average, short of 32 blocks of 10 tau, falls
// low. The one-sigma uncertainty of the error follows Sokal's
// sqrt(2 (2M + 1) / n) for tau over the M lags summed, halved.
// reliable: at least kMinEffectiveSamples effective samples and the sequence
// ended before n / 4 lags. A constant series gives 0 (reliable). Throws
// dragdem::Error when n < 2.
inline constexpr double kMinEffectiveSamples = 50;
Estimate sequence_estimate(std::span<const double> x);

// block_average of x[start:], the steady state found by mser_truncation.
// Throws dragdem::Error when start > x.size() or fewer than 2 samples remain.
Estimate steady_mean(std::span<const double> x, std::size_t start);

// Where the steady state begins.
struct SteadyState {
  std::size_t start = 0;  // first index of the steady state
  // False when the truncation point lies in the last half of the series (it
  // never settled, or the run is too short for its transient) or the series
  // is too short to judge; start is then still the MSER minimiser (0 when
  // too short), for diagnostics only.
  bool reached = false;
};

// MSER-m truncation. The series is cut into consecutive batches of `batch`
// samples (trailing remainder ignored); for each candidate truncation d (in
// batches) MSER(d) = sum_{j >= d} (Z_j - Zbar_d)^2 / (b - d)^2 over the b
// batch means Z_j, i.e. the squared naive standard error of the truncated
// mean, which trades bias (kept transient) against variance (discarded
// data). start = batch * argmin MSER. Candidates leave at least 10 batches,
// because with only a handful of batches left MSER is tiny by chance (the
// known end effect of MSER). Fewer than 20 batches: reached = false.
// Throws dragdem::Error when batch == 0.
SteadyState mser_truncation(std::span<const double> x, std::size_t batch = 5);

// Drift diagnostic for a supposedly steady series (Geweke 1992, "Evaluating
// the accuracy of sampling-based approaches to the calculation of posterior
// moments", Bayesian Statistics 4): z = (mean of the first 10 % - mean of the
// last 50 %) / sqrt(SE_first^2 + SE_last^2), SEs from block_average (the
// early one never below its naive SE scaled by the late half's 2 tau_int).
// |z| > 3 says x still drifts beyond its noise: a transient that MSER left
// in (MSER cuts where a transient falls to about the noise amplitude, which
// for a slow transient leaves a bias of several standard errors) or a run
// that never settled. On stationary AR(1) data the false-alarm rate of
// |z| > 3 is about 0.5 %, rising to a few % when x spans fewer than ~100
// correlation times. 0 when the windows are constant and equal, +-infinity
// when constant and different. Throws dragdem::Error when n < 20.
double drift_z(std::span<const double> x);

}  // namespace dragdem::analysis

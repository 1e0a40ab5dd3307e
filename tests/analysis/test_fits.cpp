// Tests of the least-squares fits of the paper's drag model: known parameters
// recovered from synthetic noisy data (fixed seeds), R^2 = 1 on exact data,
// weights that behave like weights, exact error propagation, and bad input
// rejected with dragdem::Error.
#include "analysis/fits.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "core/error.hpp"

namespace dragdem::analysis {
namespace {

// Box-Muller on mt19937_64 bits, so the data (and these tests) are the same
// with every standard library; std::normal_distribution is not.
class Normal {
 public:
  explicit Normal(std::uint64_t seed) : rng_(seed) {}
  double operator()() {
    const double r = std::sqrt(-2.0 * std::log(uniform()));
    return r * std::cos(2.0 * std::numbers::pi * uniform());
  }

 private:
  double uniform() { return (static_cast<double>(rng_() >> 11) + 0.5) * 0x1p-53; }
  std::mt19937_64 rng_;
};

std::vector<double> linspace(double a, double b, int n) {
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = a + (b - a) * i / (n - 1);
  return x;
}

// Multiplicative noise of relative size rel; errors rel * value.
void add_noise(std::vector<double>& y, std::vector<double>& err, double rel, std::uint64_t seed) {
  Normal g(seed);
  err.resize(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) {
    err[i] = rel * y[i];
    y[i] *= 1.0 + rel * g();
  }
}

constexpr std::uint64_t kSeeds[] = {1, 7, 42, 2024, 31337};

// ---------------------------------------------------------------- lines

TEST(FitLine, ExactLineGivesItsCoefficientsAndR2One) {
  const auto h = linspace(15, 170, 6);
  std::vector<double> f;
  for (double x : h) f.push_back(3.5 + 0.75 * x);
  const auto r = fit_depth(h, f);
  EXPECT_NEAR(r.intercept, 3.5, 1e-10);
  EXPECT_NEAR(r.slope, 0.75, 1e-12);
  EXPECT_DOUBLE_EQ(r.r2, 1.0);
  EXPECT_NEAR(r.slope_err, 0.0, 1e-12);
  EXPECT_EQ(r.n, 6u);
  EXPECT_FALSE(r.weighted);
}

TEST(FitLine, UnweightedMatchesClosedForm) {
  const std::vector<double> x{1, 2, 3, 4, 5}, y{2.1, 3.9, 6.2, 7.8, 10.1};
  const auto r = fit_line(x, y);
  // closed form: slope = Sxy/Sxx, intercept = ybar - slope xbar
  double xb = 3, yb = 0;
  for (double v : y) yb += v / 5;
  double sxy = 0, sxx = 0, ss_tot = 0, ss_res = 0;
  for (int i = 0; i < 5; ++i) {
    sxy += (x[i] - xb) * (y[i] - yb);
    sxx += (x[i] - xb) * (x[i] - xb);
  }
  const double b = sxy / sxx, a = yb - b * xb;
  for (int i = 0; i < 5; ++i) {
    ss_res += (y[i] - a - b * x[i]) * (y[i] - a - b * x[i]);
    ss_tot += (y[i] - yb) * (y[i] - yb);
  }
  EXPECT_NEAR(r.slope, b, 1e-12);
  EXPECT_NEAR(r.intercept, a, 1e-12);
  EXPECT_NEAR(r.r2, 1 - ss_res / ss_tot, 1e-12);
  const double s2 = ss_res / 3;
  EXPECT_NEAR(r.slope_err, std::sqrt(s2 / sxx), 1e-12);
  EXPECT_NEAR(r.intercept_err, std::sqrt(s2 * (1.0 / 5 + xb * xb / sxx)), 1e-12);
}

TEST(FitLine, EqualErrorsGiveTheUnweightedLine) {
  const std::vector<double> x{1, 2, 3, 4, 5, 6}, y{1.0, 2.9, 5.2, 6.8, 9.3, 11.0};
  const std::vector<double> e(6, 0.5);
  const auto u = fit_line(x, y), w = fit_line(x, y, e);
  EXPECT_NEAR(u.slope, w.slope, 1e-12);
  EXPECT_NEAR(u.intercept, w.intercept, 1e-12);
  EXPECT_NEAR(u.r2, w.r2, 1e-12);
  EXPECT_TRUE(w.weighted);
}

TEST(FitLine, WeightsDiscountAPointWithALargeError) {
  std::vector<double> x{0, 1, 2, 3, 4}, y{1, 3, 5, 7, 100}, e{0.1, 0.1, 0.1, 0.1, 1e4};
  const auto w = fit_line(x, y, e);
  EXPECT_NEAR(w.slope, 2.0, 1e-4);
  EXPECT_NEAR(w.intercept, 1.0, 1e-4);
  const auto u = fit_line(x, y);
  EXPECT_GT(u.slope, 10.0);
}

TEST(FitLine, WeightedErrorsAreNotScaledDownButAreScaledUp) {
  // Exact data with errors: chi^2 = 0, so the errors come from the given
  // sigmas alone: slope error = sigma / sqrt(Sxx).
  const std::vector<double> x{0, 1, 2, 3}, y{1, 2, 3, 4}, e{0.2, 0.2, 0.2, 0.2};
  const auto r = fit_line(x, y, e);
  EXPECT_NEAR(r.slope_err, 0.2 / std::sqrt(5.0), 1e-12);
  // Scatter 10x the claimed errors: the errors scale up by sqrt(chi2/dof).
  const std::vector<double> y2{1, 3, 2, 4}, e2{0.01, 0.01, 0.01, 0.01};
  const auto s = fit_line(x, y2, e2), u = fit_line(x, y2);
  EXPECT_NEAR(s.slope_err, u.slope_err, 1e-12);
}

TEST(FitLine, RejectsBadInput) {
  const std::vector<double> x2{1, 2}, y2{1, 2};
  EXPECT_THROW(fit_line(x2, y2), Error);  // 2 points for 2 parameters
  const std::vector<double> x{1, 1, 1}, y{1, 2, 3};
  EXPECT_THROW(fit_line(x, y), Error);  // degenerate
  const std::vector<double> x3{1, 2, 3}, y3{1, NAN, 3};
  EXPECT_THROW(fit_line(x3, y3), Error);
  const std::vector<double> ok{1, 2, 3}, bad_err{0.1, 0.0, 0.1};
  EXPECT_THROW(fit_line(ok, ok, bad_err), Error);
  const std::vector<double> short_y{1, 2};
  EXPECT_THROW(fit_line(ok, short_y), Error);
  const std::vector<double> short_e{0.1, 0.1};
  EXPECT_THROW(fit_line(ok, ok, short_e), Error);
}

TEST(LinearLeastSquares, RecoversAThreeParameterModel) {
  const auto v = linspace(1, 8, 12);
  std::vector<double> c0(v.size(), 1.0), c1, c2, y;
  for (double x : v) {
    c1.push_back(std::log(x));
    c2.push_back(x);
    y.push_back(0.3 + 1.2 * std::log(x) - 0.11 * x);
  }
  const auto f = linear_least_squares({c0, c1, c2}, y);
  ASSERT_EQ(f.coef.size(), 3u);
  EXPECT_NEAR(f.coef[0], 0.3, 1e-10);
  EXPECT_NEAR(f.coef[1], 1.2, 1e-10);
  EXPECT_NEAR(f.coef[2], -0.11, 1e-10);
  EXPECT_NEAR(f.r2, 1.0, 1e-12);
  EXPECT_EQ(f.dof, 9u);
  const std::vector<double> y3(3, 1.0);
  EXPECT_THROW(linear_least_squares({{1, 1, 1}, {1, 2, 3}, {1, 4, 9}}, y3), Error);  // n = p
}

// ---------------------------------------------------------------- contacts: eps

TEST(FitExponential, ExactDataGiveParametersAndR2One) {
  const auto v = linspace(0.1, 8, 9);
  std::vector<double> n;
  for (double x : v) n.push_back(62.0 * std::exp(-0.12 * x));
  const auto r = fit_exponential(v, n);
  EXPECT_NEAR(r.n0, 62.0, 1e-9);
  EXPECT_NEAR(r.eps, -0.12, 1e-12);
  EXPECT_NEAR(r.r2, 1.0, 1e-12);
  EXPECT_NEAR(r.r2_linear, 1.0, 1e-12);
}

TEST(FitExponential, RecoversEpsToOnePercentFromNoisyData) {
  for (auto seed : kSeeds) {
    const auto v = linspace(0.1, 8, 30);
    std::vector<double> n, e;
    for (double x : v) n.push_back(55.0 * std::exp(-0.115 * x));
    add_noise(n, e, 0.005, seed);
    for (bool weighted : {false, true}) {
      const auto r = weighted ? fit_exponential(v, n, e) : fit_exponential(v, n);
      EXPECT_NEAR(r.eps, -0.115, 0.01 * 0.115) << "seed " << seed;
      EXPECT_NEAR(r.n0, 55.0, 0.01 * 55.0) << "seed " << seed;
      EXPECT_LT(std::fabs(r.eps + 0.115), 4 * r.eps_err) << "seed " << seed << ": error bar too small";
      EXPECT_GT(r.r2, 0.99);
      EXPECT_LT(r.r2, 1.0);
      EXPECT_EQ(r.weighted, weighted);
    }
  }
}

TEST(FitExponential, RejectsNonPositiveCountsAndTooFewPoints) {
  const std::vector<double> v{1, 2, 3}, n{5, 0, 3};
  EXPECT_THROW(fit_exponential(v, n), Error);
  const std::vector<double> v2{1, 2}, n2{5, 3};
  EXPECT_THROW(fit_exponential(v2, n2), Error);
}

// ---------------------------------------------------------------- regime II: zeta1

TEST(FitPowerLawExp, ExactDataGiveParametersAndR2One) {
  const auto v = linspace(1.5, 8, 6);
  std::vector<double> f;
  for (double x : v) f.push_back(4.2 * std::exp(-0.12 * x) * std::pow(x, 1.3));
  const auto r = fit_power_law_exp(v, f, -0.12);
  EXPECT_NEAR(r.exponent, 1.3, 1e-10);
  EXPECT_NEAR(r.prefactor, 4.2, 1e-9);
  EXPECT_NEAR(r.r2, 1.0, 1e-12);
  EXPECT_NEAR(r.r2_linear, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.eps, -0.12);
}

TEST(FitPowerLawExp, RecoversZeta1ToOnePercentFromNoisyData) {
  for (auto seed : kSeeds) {
    const auto v = linspace(1.5, 8, 20);
    std::vector<double> f, e;
    for (double x : v) f.push_back(6.0 * std::exp(-0.1 * x) * std::pow(x, 1.25));
    add_noise(f, e, 0.01, seed);
    for (bool weighted : {false, true}) {
      const auto r = weighted ? fit_power_law_exp(v, f, -0.1, e) : fit_power_law_exp(v, f, -0.1);
      EXPECT_NEAR(r.exponent, 1.25, 0.01 * 1.25) << "seed " << seed;
      EXPECT_NEAR(r.prefactor, 6.0, 0.05 * 6.0) << "seed " << seed;
      EXPECT_LT(std::fabs(r.exponent - 1.25), 4 * r.exponent_err) << "seed " << seed;
      EXPECT_GT(r.r2, 0.99);
    }
  }
}

TEST(FitPowerLawExp, EpsErrorIsPropagatedExactly) {
  // The fit is linear in eps, so refitting with eps + d shifts zeta by
  // exactly -c d; the propagated error must be |c| eps_err.
  const auto v = linspace(1.5, 8, 7);
  std::vector<double> f;
  for (double x : v) f.push_back(3.0 * std::exp(-0.12 * x) * std::pow(x, 1.1) * (1 + 0.01 * std::sin(7 * x)));
  const double d = 0.01;
  const auto a = fit_power_law_exp(v, f, -0.12), b = fit_power_law_exp(v, f, -0.12 + d);
  const double c = -(b.exponent - a.exponent) / d;
  const auto p = fit_power_law_exp(v, f, -0.12, {}, d);
  EXPECT_NEAR(p.exponent, a.exponent, 1e-14);
  EXPECT_NEAR(p.exponent_err, std::hypot(a.exponent_err_fit, c * d), 1e-12);
  EXPECT_GT(p.exponent_err, p.exponent_err_fit);
  EXPECT_NEAR(p.exponent_err_fit, a.exponent_err, 1e-14);
}

// ---------------------------------------------------------------- regime III: zeta2

TEST(FitPowerLaw, ExactDataGiveParametersAndR2One) {
  const std::vector<double> v{10, 12, 14, 16, 20};
  std::vector<double> f;
  for (double x : v) f.push_back(0.08 * std::pow(x, 2.1));
  const auto r = fit_power_law(v, f);
  EXPECT_NEAR(r.exponent, 2.1, 1e-10);
  EXPECT_NEAR(r.prefactor, 0.08, 1e-10);
  EXPECT_NEAR(r.r2, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.eps, 0.0);
}

TEST(FitPowerLaw, RecoversZeta2ToOnePercentFromNoisyData) {
  for (auto seed : kSeeds) {
    const auto v = linspace(10, 20, 20);
    std::vector<double> f, e;
    for (double x : v) f.push_back(0.3 * 0.25 * std::pow(x, 2.0));
    add_noise(f, e, 0.005, seed);
    for (bool weighted : {false, true}) {
      const auto r = weighted ? fit_power_law(v, f, e) : fit_power_law(v, f);
      EXPECT_NEAR(r.exponent, 2.0, 0.01 * 2.0) << "seed " << seed;
      EXPECT_LT(std::fabs(r.exponent - 2.0), 4 * r.exponent_err) << "seed " << seed;
      EXPECT_NEAR(r.prefactor, 0.075, 0.05 * 0.075) << "seed " << seed;
    }
  }
}

TEST(FitPowerLaw, RejectsBadInput) {
  const std::vector<double> v{1, 2, 3}, f{1, -1, 2};
  EXPECT_THROW(fit_power_law(v, f), Error);  // negative F_K
  const std::vector<double> v0{0, 2, 3}, f0{1, 1, 2};
  EXPECT_THROW(fit_power_law(v0, f0), Error);  // log 0
  const std::vector<double> v2{1, 2}, f2{1, 2};
  EXPECT_THROW(fit_power_law(v2, f2), Error);  // too few
  const std::vector<double> f3{1, 2, 3};
  EXPECT_THROW(fit_power_law_exp(v, f3, -0.1, {}, -1.0), Error);  // negative eps error
}

// ---------------------------------------------------------------- depth

TEST(FitDepth, RecoversSlopeFromNoisyData) {
  const std::vector<double> h{15, 45, 70, 105, 140, 170};
  for (auto seed : kSeeds) {
    std::vector<double> f, e;
    for (double x : h) f.push_back(20 + 1.5 * x);
    add_noise(f, e, 0.005, seed);
    const auto r = fit_depth(h, f, e);
    EXPECT_NEAR(r.slope, 1.5, 0.01 * 1.5);
    EXPECT_GT(r.r2, 0.99);
    EXPECT_TRUE(r.weighted);
  }
}

// ---------------------------------------------------------------- means

TEST(WeightedMean, InverseVarianceAndPlainMeans) {
  const std::vector<double> y{1.0, 3.0}, e{1.0, 1.0};
  const auto m = weighted_mean(y, e);
  EXPECT_DOUBLE_EQ(m.mean, 2.0);
  // chi^2 = 2 for 1 dof: the error is scaled up by sqrt(2).
  EXPECT_NEAR(m.err, std::sqrt(2.0 / 2.0), 1e-12);
  const std::vector<double> y2{10.0, 10.0, 10.0}, e2{1.0, 2.0, 2.0};
  const auto m2 = weighted_mean(y2, e2);
  EXPECT_DOUBLE_EQ(m2.mean, 10.0);
  EXPECT_NEAR(m2.err, 1.0 / std::sqrt(1.0 + 0.25 + 0.25), 1e-12);
  const auto p = weighted_mean(y);
  EXPECT_DOUBLE_EQ(p.mean, 2.0);
  EXPECT_NEAR(p.err, std::sqrt(2.0) / std::sqrt(2.0), 1e-12);
  const std::vector<double> one{4.0};
  EXPECT_TRUE(std::isnan(weighted_mean(one).err));
  EXPECT_THROW(weighted_mean(std::vector<double>{}), Error);
}

}  // namespace
}  // namespace dragdem::analysis

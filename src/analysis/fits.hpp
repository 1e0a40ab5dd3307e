#pragma once
// Least-squares fits of the paper's section 3 (DESIGN.md section 8):
//
//   contacts       N   = N0 exp(eps v)                   log-linear:  log N = log N0 + eps v
//   regime II      F_K = alpha exp(eps v) v^zeta1        eps fixed:   log F_K - eps v = log alpha + zeta1 log v
//   regime III     F_K = beta' v^zeta2                   log-log:     log F_K = log beta' + zeta2 log v
//                  (the paper's beta = beta' / (l_cs/S); the caller divides)
//   depth          F_D = a + b h                         linear
//
// Every fit is a linear least-squares problem, solved through the normal
// equations (at most three parameters, well conditioned after the data are
// centred; see fits.cpp).
//
// Weights. When errors are given (one per point, each finite and > 0) the fit
// minimises chi^2 = sum w_i (y_i - yhat_i)^2 with w_i = 1/sigma_i^2, where
// sigma_i is the error of the fitted quantity: for the log fits that is the
// relative error sigma_F / F of the data, the first-order error of log F.
// Without errors (an empty span) every w_i = 1.
//
// Parameter errors. cov = (X^T W X)^-1 * s2. Unweighted: s2 = chi^2/(n-p), the
// residual variance. Weighted: s2 = max(1, chi^2/(n-p)): the given errors are
// trusted unless the scatter about the fit shows that they are too small, in
// which case they are scaled up (never down). With n == p there is no residual
// information, so every fit needs n >= p + 1 points (3 for every fit here).
//
// R^2 (coefficient of determination), always in the space the fit works in
// and with its weights: R^2 = 1 - sum w (y - yhat)^2 / sum w (y - ybar_w)^2,
// ybar_w the weighted mean of y. For the log fits that is the R^2 of log N or
// log F_K (for regime II: of log F_K itself, the eps v term counted as part of
// the model, not of the transformed y). Each log fit also reports
// r2_linear, the same formula applied to the data and the back-transformed
// model in linear space (weights 1/sigma_F^2, or 1 without errors), which is
// what a nonlinear fitting program would print. R^2 = 1 on exact data.
//
// Every function throws dragdem::Error for too few points, mismatched
// lengths, non-finite values, non-positive errors, non-positive values in a
// log fit, or a degenerate design (all abscissae equal).
#include <cstddef>
#include <span>
#include <vector>

namespace dragdem::analysis {

// General weighted linear least squares y ~ sum_j beta_j X_j.
struct LinearFit {
  std::vector<double> coef;               // beta_j
  std::vector<double> err;                // standard errors sqrt(cov_jj)
  std::vector<std::vector<double>> cov;   // parameter covariance (scaled by s2)
  double r2 = 0.0;       // coefficient of determination (with the fit's weights)
  double chi2 = 0.0;     // sum w (y - yhat)^2
  double scale = 1.0;    // s2 applied to (X^T W X)^-1
  std::size_t n = 0;     // points
  std::size_t dof = 0;   // n - p
  bool weighted = false;
};

// Fits y on the given columns (each of length n; include a column of ones for
// an intercept: r2 is only meaningful with one). yerr empty = unweighted.
// Needs n >= columns.size() + 1.
LinearFit linear_least_squares(const std::vector<std::vector<double>>& columns, std::span<const double> y,
                               std::span<const double> yerr = {});

// A straight line y = intercept + slope x.
struct LineFit {
  double intercept = 0.0, intercept_err = 0.0;
  double slope = 0.0, slope_err = 0.0;
  double cov = 0.0;  // covariance of intercept and slope
  double r2 = 0.0;
  double chi2 = 0.0;
  std::size_t n = 0;
  bool weighted = false;
};
LineFit fit_line(std::span<const double> x, std::span<const double> y, std::span<const double> yerr = {});

// F_D = a + b h (the paper's depth law): a LineFit with intercept a and slope b.
inline LineFit fit_depth(std::span<const double> h, std::span<const double> drag,
                         std::span<const double> drag_err = {}) {
  return fit_line(h, drag, drag_err);
}

// N = N0 exp(eps v), fitted as log N = log N0 + eps v.
struct ExponentialFit {
  double n0 = 0.0, n0_err = 0.0;    // N0 = exp(intercept), error N0 * sigma(intercept)
  double eps = 0.0, eps_err = 0.0;
  double r2 = 0.0;         // of log N
  double r2_linear = 0.0;  // of N
  std::size_t n = 0;
  bool weighted = false;
};
ExponentialFit fit_exponential(std::span<const double> v, std::span<const double> y,
                               std::span<const double> yerr = {});

// y = prefactor * exp(eps v) * v^exponent. Used with eps = 0 for the plain
// power law (regime III) and with eps from the contact fit for regime II.
struct PowerLawFit {
  double prefactor = 0.0, prefactor_err = 0.0;  // exp(intercept), its error
  double exponent = 0.0, exponent_err = 0.0;    // error includes the eps error (below)
  double exponent_err_fit = 0.0;                // error with eps taken as exact
  double eps = 0.0;                             // the fixed eps used
  double r2 = 0.0;         // of log y
  double r2_linear = 0.0;  // of y
  std::size_t n = 0;
  bool weighted = false;
};

// Plain power law y = beta' v^zeta (log-log). v must be > 0.
PowerLawFit fit_power_law(std::span<const double> v, std::span<const double> y,
                          std::span<const double> yerr = {});

// y = alpha exp(eps v) v^zeta with eps fixed: log y - eps v = log alpha + zeta log v.
// eps_err (>= 0), the error of eps from the contact fit, is propagated
// exactly (the fit is linear in eps): d zeta / d eps = -c, c the slope of the
// same weighted regression of v on log v, and likewise for log alpha; it is
// added in quadrature to the fit's own errors.
PowerLawFit fit_power_law_exp(std::span<const double> v, std::span<const double> y, double eps,
                              std::span<const double> yerr = {}, double eps_err = 0.0);

// Weighted mean of values with errors (inverse-variance weights when every
// error is finite and > 0, the error then 1/sqrt(sum w) scaled up by
// sqrt(chi^2/(n-1)) when the scatter exceeds the errors); otherwise the plain
// mean with the standard error sd/sqrt(n) (NaN for n = 1). Throws on n = 0.
struct MeanValue {
  double mean = 0.0, err = 0.0;
};
MeanValue weighted_mean(std::span<const double> y, std::span<const double> yerr = {});

}  // namespace dragdem::analysis

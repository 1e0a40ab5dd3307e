#include "analysis/fits.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"

namespace dragdem::analysis {
namespace {

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

void check_inputs(const char* what, std::size_t n, std::size_t p, std::span<const double> y,
                  std::span<const double> yerr) {
  if (y.size() != n)
    throw Error(std::string(what) + ": " + std::to_string(y.size()) + " values for " + std::to_string(n) + " points");
  if (!yerr.empty() && yerr.size() != n)
    throw Error(std::string(what) + ": " + std::to_string(yerr.size()) + " errors for " + std::to_string(n) +
                " points");
  if (n < p + 1)
    throw Error(std::string(what) + ": " + std::to_string(n) + " point(s) for " + std::to_string(p) +
                " parameters; at least " + std::to_string(p + 1) + " are needed");
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(y[i])) throw Error(std::string(what) + ": value " + std::to_string(i) + " is " + num(y[i]));
    if (!yerr.empty() && !(std::isfinite(yerr[i]) && yerr[i] > 0))
      throw Error(std::string(what) + ": error " + std::to_string(i) + " is " + num(yerr[i]) +
                  "; errors must be finite and > 0 (or give none for an unweighted fit)");
  }
}

// In-place Cholesky of a symmetric positive definite p x p matrix (lower
// triangle), then its inverse. Throws when the matrix is (numerically) singular.
std::vector<std::vector<double>> spd_inverse(std::vector<std::vector<double>> a, const char* what) {
  const std::size_t p = a.size();
  for (std::size_t j = 0; j < p; ++j) {
    double d = a[j][j];
    for (std::size_t k = 0; k < j; ++k) d -= a[j][k] * a[j][k];
    if (!(d > 1e-12)) throw Error(std::string(what) + ": degenerate fit (the abscissae do not vary enough)");
    a[j][j] = std::sqrt(d);
    for (std::size_t i = j + 1; i < p; ++i) {
      double s = a[i][j];
      for (std::size_t k = 0; k < j; ++k) s -= a[i][k] * a[j][k];
      a[i][j] = s / a[j][j];
    }
  }
  // inverse of L, then (L L^T)^-1 = L^-T L^-1
  std::vector<std::vector<double>> li(p, std::vector<double>(p, 0.0));
  for (std::size_t i = 0; i < p; ++i) {
    li[i][i] = 1.0 / a[i][i];
    for (std::size_t j = 0; j < i; ++j) {
      double s = 0;
      for (std::size_t k = j; k < i; ++k) s += a[i][k] * li[k][j];
      li[i][j] = -s / a[i][i];
    }
  }
  std::vector<std::vector<double>> inv(p, std::vector<double>(p, 0.0));
  for (std::size_t i = 0; i < p; ++i)
    for (std::size_t j = 0; j < p; ++j) {
      double s = 0;
      for (std::size_t k = std::max(i, j); k < p; ++k) s += li[k][i] * li[k][j];
      inv[i][j] = s;
    }
  return inv;
}

double r2_of(std::span<const double> y, std::span<const double> yhat, std::span<const double> w) {
  double sw = 0, swy = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    const double wi = w.empty() ? 1.0 : w[i];
    sw += wi;
    swy += wi * y[i];
  }
  const double ybar = swy / sw;
  double ss_res = 0, ss_tot = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    const double wi = w.empty() ? 1.0 : w[i];
    ss_res += wi * (y[i] - yhat[i]) * (y[i] - yhat[i]);
    ss_tot += wi * (y[i] - ybar) * (y[i] - ybar);
  }
  if (ss_tot == 0) return ss_res == 0 ? 1.0 : 0.0;
  return 1.0 - ss_res / ss_tot;
}

LinearFit solve(const char* what, const std::vector<std::vector<double>>& columns, std::span<const double> y,
                std::span<const double> yerr) {
  const std::size_t p = columns.size();
  if (p == 0) throw Error(std::string(what) + ": no parameters to fit");
  const std::size_t n = columns[0].size();
  for (const auto& c : columns) {
    if (c.size() != n) throw Error(std::string(what) + ": columns of different lengths");
    for (double x : c)
      if (!std::isfinite(x)) throw Error(std::string(what) + ": abscissa is " + num(x));
  }
  check_inputs(what, n, p, y, yerr);
  std::vector<double> w(n, 1.0);
  if (!yerr.empty())
    for (std::size_t i = 0; i < n; ++i) w[i] = 1.0 / (yerr[i] * yerr[i]);
  // Columns scaled to unit weighted rms for conditioning; undone afterwards.
  std::vector<double> cs(p, 1.0);
  for (std::size_t j = 0; j < p; ++j) {
    double s = 0, sw = 0;
    for (std::size_t i = 0; i < n; ++i) {
      s += w[i] * columns[j][i] * columns[j][i];
      sw += w[i];
    }
    cs[j] = s > 0 ? std::sqrt(s / sw) : 1.0;
  }
  std::vector<std::vector<double>> a(p, std::vector<double>(p, 0.0));
  std::vector<double> b(p, 0.0);
  double sw = 0;
  for (std::size_t i = 0; i < n; ++i) sw += w[i];
  for (std::size_t j = 0; j < p; ++j) {
    for (std::size_t k = 0; k <= j; ++k) {
      double s = 0;
      for (std::size_t i = 0; i < n; ++i) s += w[i] * columns[j][i] * columns[k][i];
      a[j][k] = a[k][j] = s / (cs[j] * cs[k] * sw);
    }
    double s = 0;
    for (std::size_t i = 0; i < n; ++i) s += w[i] * columns[j][i] * y[i];
    b[j] = s / (cs[j] * sw);
  }
  const auto inv = spd_inverse(a, what);  // of the scaled, sw-normalised normal matrix
  LinearFit f;
  f.n = n;
  f.dof = n - p;
  f.weighted = !yerr.empty();
  f.coef.assign(p, 0.0);
  for (std::size_t j = 0; j < p; ++j) {
    double s = 0;
    for (std::size_t k = 0; k < p; ++k) s += inv[j][k] * b[k];
    f.coef[j] = s / cs[j];
  }
  std::vector<double> yhat(n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < p; ++j) yhat[i] += f.coef[j] * columns[j][i];
  f.chi2 = 0;
  for (std::size_t i = 0; i < n; ++i) f.chi2 += w[i] * (y[i] - yhat[i]) * (y[i] - yhat[i]);
  const double red = f.chi2 / static_cast<double>(f.dof);
  f.scale = f.weighted ? std::max(1.0, red) : red;
  f.cov.assign(p, std::vector<double>(p, 0.0));
  f.err.assign(p, 0.0);
  for (std::size_t j = 0; j < p; ++j)
    for (std::size_t k = 0; k < p; ++k) f.cov[j][k] = inv[j][k] / (cs[j] * cs[k] * sw) * f.scale;
  for (std::size_t j = 0; j < p; ++j) f.err[j] = std::sqrt(std::max(0.0, f.cov[j][j]));
  f.r2 = r2_of(y, yhat, f.weighted ? std::span<const double>(w) : std::span<const double>());
  return f;
}

// log of positive data and the first-order errors of the logs.
void to_log(const char* what, std::span<const double> y, std::span<const double> yerr, std::vector<double>& ly,
            std::vector<double>& lerr) {
  ly.resize(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (!(y[i] > 0) || !std::isfinite(y[i]))
      throw Error(std::string(what) + ": value " + std::to_string(i) + " is " + num(y[i]) +
                  "; a log fit needs values > 0");
    ly[i] = std::log(y[i]);
  }
  lerr.clear();
  if (!yerr.empty()) {
    if (yerr.size() != y.size())
      throw Error(std::string(what) + ": " + std::to_string(yerr.size()) + " errors for " + std::to_string(y.size()) +
                  " points");
    for (std::size_t i = 0; i < y.size(); ++i) {
      if (!(std::isfinite(yerr[i]) && yerr[i] > 0))
        throw Error(std::string(what) + ": error " + std::to_string(i) + " is " + num(yerr[i]) +
                    "; errors must be finite and > 0 (or give none for an unweighted fit)");
      lerr.push_back(yerr[i] / y[i]);
    }
  }
}

double linear_space_r2(std::span<const double> y, std::span<const double> model, std::span<const double> yerr) {
  std::vector<double> w;
  if (!yerr.empty())
    for (double e : yerr) w.push_back(1.0 / (e * e));
  return r2_of(y, model, w);
}

}  // namespace

LinearFit linear_least_squares(const std::vector<std::vector<double>>& columns, std::span<const double> y,
                               std::span<const double> yerr) {
  return solve("linear fit", columns, y, yerr);
}

namespace {

LineFit line_named(const char* what, std::span<const double> x, std::span<const double> y,
                   std::span<const double> yerr) {
  if (x.size() != y.size())
    throw Error(std::string(what) + ": " + std::to_string(x.size()) + " abscissae for " + std::to_string(y.size()) +
                " values");
  // Centred abscissa for conditioning; the intercept is shifted back.
  double xm = 0;
  for (double xi : x) xm += xi;
  xm = x.empty() ? 0.0 : xm / static_cast<double>(x.size());
  std::vector<std::vector<double>> cols{std::vector<double>(x.size(), 1.0), std::vector<double>(x.size())};
  for (std::size_t i = 0; i < x.size(); ++i) cols[1][i] = x[i] - xm;
  const auto f = solve(what, cols, y, yerr);
  LineFit r;
  r.slope = f.coef[1];
  r.slope_err = f.err[1];
  r.intercept = f.coef[0] - f.coef[1] * xm;
  const double var_i = f.cov[0][0] - 2 * xm * f.cov[0][1] + xm * xm * f.cov[1][1];
  r.intercept_err = std::sqrt(std::max(0.0, var_i));
  r.cov = f.cov[0][1] - xm * f.cov[1][1];
  r.r2 = f.r2;
  r.chi2 = f.chi2;
  r.n = f.n;
  r.weighted = f.weighted;
  return r;
}

}  // namespace

LineFit fit_line(std::span<const double> x, std::span<const double> y, std::span<const double> yerr) {
  return line_named("line fit", x, y, yerr);
}

ExponentialFit fit_exponential(std::span<const double> v, std::span<const double> y, std::span<const double> yerr) {
  std::vector<double> ly, lerr;
  to_log("exponential fit", y, yerr, ly, lerr);
  const LineFit l = line_named("exponential fit", v, ly, lerr);
  ExponentialFit r;
  r.eps = l.slope;
  r.eps_err = l.slope_err;
  r.n0 = std::exp(l.intercept);
  r.n0_err = r.n0 * l.intercept_err;
  r.r2 = l.r2;
  r.n = l.n;
  r.weighted = l.weighted;
  std::vector<double> model(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) model[i] = r.n0 * std::exp(r.eps * v[i]);
  r.r2_linear = linear_space_r2(y, model, yerr);
  return r;
}

PowerLawFit fit_power_law_exp(std::span<const double> v, std::span<const double> y, double eps,
                              std::span<const double> yerr, double eps_err) {
  const char* what = eps == 0.0 ? "power-law fit" : "power-law fit with exp(eps v)";
  if (v.size() != y.size())
    throw Error(std::string(what) + ": " + std::to_string(v.size()) + " velocities for " + std::to_string(y.size()) +
                " values");
  if (!std::isfinite(eps)) throw Error(std::string(what) + ": eps is " + num(eps));
  if (!(eps_err >= 0) || !std::isfinite(eps_err)) throw Error(std::string(what) + ": eps error is " + num(eps_err));
  std::vector<double> ly, lerr;
  to_log(what, y, yerr, ly, lerr);
  std::vector<double> lv(v.size()), yt(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!(v[i] > 0) || !std::isfinite(v[i]))
      throw Error(std::string(what) + ": velocity " + std::to_string(i) + " is " + num(v[i]) + "; it must be > 0");
    lv[i] = std::log(v[i]);
    yt[i] = ly[i] - eps * v[i];
  }
  const LineFit l = line_named(what, lv, yt, lerr);
  // Sensitivity to eps: the same regression applied to v itself.
  const LineFit c = line_named(what, lv, v, lerr);
  PowerLawFit r;
  r.eps = eps;
  r.exponent = l.slope;
  r.exponent_err_fit = l.slope_err;
  r.exponent_err = std::hypot(l.slope_err, c.slope * eps_err);
  r.prefactor = std::exp(l.intercept);
  r.prefactor_err = r.prefactor * std::hypot(l.intercept_err, c.intercept * eps_err);
  r.n = l.n;
  r.weighted = l.weighted;
  std::vector<double> lmodel(v.size()), model(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    lmodel[i] = l.intercept + l.slope * lv[i] + eps * v[i];
    model[i] = std::exp(lmodel[i]);
  }
  std::vector<double> w;
  for (double e : lerr) w.push_back(1.0 / (e * e));
  r.r2 = r2_of(ly, lmodel, w);
  r.r2_linear = linear_space_r2(y, model, yerr);
  return r;
}

PowerLawFit fit_power_law(std::span<const double> v, std::span<const double> y, std::span<const double> yerr) {
  return fit_power_law_exp(v, y, 0.0, yerr, 0.0);
}

MeanValue weighted_mean(std::span<const double> y, std::span<const double> yerr) {
  const std::size_t n = y.size();
  if (n == 0) throw Error("weighted mean of no values");
  for (double x : y)
    if (!std::isfinite(x)) throw Error("weighted mean: value is " + num(x));
  bool weighted = !yerr.empty() && yerr.size() == n;
  if (weighted)
    for (double e : yerr)
      if (!(std::isfinite(e) && e > 0)) weighted = false;
  MeanValue m;
  if (weighted) {
    double sw = 0, swy = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double w = 1.0 / (yerr[i] * yerr[i]);
      sw += w;
      swy += w * y[i];
    }
    m.mean = swy / sw;
    double chi2 = 0;
    for (std::size_t i = 0; i < n; ++i) chi2 += (y[i] - m.mean) * (y[i] - m.mean) / (yerr[i] * yerr[i]);
    const double scale = n > 1 ? std::max(1.0, chi2 / static_cast<double>(n - 1)) : 1.0;
    m.err = std::sqrt(scale / sw);
    return m;
  }
  double s = 0;
  for (double x : y) s += x;
  m.mean = s / static_cast<double>(n);
  if (n < 2) {
    m.err = std::numeric_limits<double>::quiet_NaN();
    return m;
  }
  double ss = 0;
  for (double x : y) ss += (x - m.mean) * (x - m.mean);
  m.err = std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n));
  return m;
}

}  // namespace dragdem::analysis

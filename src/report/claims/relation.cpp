#include "report/claims/relation.hpp"

#include <algorithm>
#include <cmath>

namespace dragdem::report {
namespace {

double err0(const Value& v) { return v.has_err() ? v.err : 0.0; }

// (a - b) / s, or +-inf (0 for a = b) when there is no error to divide by.
double ratio_or_inf(double d, double s) { return s > 0 ? d / s : (d > 0 ? INFINITY : (d < 0 ? -INFINITY : 0.0)); }

Relation base(std::string label, RelationOp op, const Value& a, const Value& b, std::vector<std::string> shapes) {
  Relation r;
  r.label = std::move(label);
  r.op = op;
  r.a = a;
  r.b = b;
  r.shapes = std::move(shapes);
  const double d = a.mean - b.mean, m = std::max(std::fabs(a.mean), std::fabs(b.mean));
  r.z = ratio_or_inf(d, std::hypot(err0(a), err0(b)));
  r.rel = m > 0 ? d / m : 0.0;
  return r;
}

// The equivalence (TOST) and one-sided-bound outcome from the margin toward
// "yes" in errors: yes beyond +sigma, no beyond -sigma, else unresolved. The
// contradiction's one-sided p-value is Phi(margin).
void judge_margin(Relation& r, double margin, double sigma) {
  r.margin = margin;
  r.status = margin > sigma ? RelationStatus::yes : (margin < -sigma ? RelationStatus::no : RelationStatus::unresolved);
  r.p_no = normal_cdf(margin);
}

// Regularized lower incomplete gamma P(a, x) by its series (x < a + 1) and
// upper Q(a, x) by its continued fraction (Lentz), as in Numerical Recipes.
double gamma_p_series(double a, double x) {
  double sum = 1.0 / a, term = sum;
  for (int n = 1; n < 500; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::fabs(term) < std::fabs(sum) * 1e-15) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

double gamma_q_fraction(double a, double x) {
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 500; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < 1e-15) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

}  // namespace

double normal_cdf(double z) {
  if (std::isinf(z)) return z > 0 ? 1.0 : 0.0;
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

double chi2_sf(double x, int k) {
  if (!(x > 0) || k <= 0) return 1.0;
  const double a = 0.5 * k, h = 0.5 * x;
  return h < a + 1 ? 1.0 - gamma_p_series(a, h) : gamma_q_fraction(a, h);
}

std::string to_string(RelationStatus s) {
  switch (s) {
    case RelationStatus::yes: return "yes";
    case RelationStatus::weak: return "weak";
    case RelationStatus::against: return "against";
    case RelationStatus::unresolved: return "unresolved";
    case RelationStatus::no: return "no";
  }
  return "?";
}

std::string to_string(CheckVerdict v) {
  switch (v) {
    case CheckVerdict::holds: return "holds";
    case CheckVerdict::consistent: return "consistent";
    case CheckVerdict::fails: return "fails";
    case CheckVerdict::no_data: return "no data";
  }
  return "?";
}

Relation greater(std::string label, const Value& a, const Value& b, double sigma, std::vector<std::string> shapes) {
  Relation r = base(std::move(label), RelationOp::greater, a, b, std::move(shapes));
  r.margin = r.z;
  if (r.z > sigma)
    r.status = RelationStatus::yes;
  else if (r.z > 0)
    r.status = RelationStatus::weak;
  else if (r.z >= -sigma)
    r.status = RelationStatus::against;
  else
    r.status = RelationStatus::no;
  // A > B is contradicted by a low z: P(Z <= z) when A = B.
  r.p_no = normal_cdf(r.z);
  return r;
}

Relation approx(std::string label, const Value& a, const Value& b, double tol, double sigma,
                std::vector<std::string> shapes) {
  Relation r = base(std::move(label), RelationOp::approx, a, b, std::move(shapes));
  r.tol = tol * std::max(std::fabs(a.mean), std::fabs(b.mean));
  judge_margin(r, ratio_or_inf(r.tol - std::fabs(a.mean - b.mean), std::hypot(err0(a), err0(b))), sigma);
  return r;
}

Relation near_zero(std::string label, const Value& x, double tol, double sigma, std::vector<std::string> shapes) {
  Relation r = base(std::move(label), RelationOp::approx, x, Value{0.0, 0.0}, std::move(shapes));
  r.tol = tol;
  r.rel = kNaN;  // no scale to divide by: the effect is x itself against tol
  judge_margin(r, ratio_or_inf(tol - std::fabs(x.mean), err0(x)), sigma);
  return r;
}

Relation at_most(std::string label, const Value& x, double bound, double sigma, std::vector<std::string> shapes) {
  Relation r = base(std::move(label), RelationOp::at_most, x, Value{bound, 0.0}, std::move(shapes));
  r.tol = bound;
  judge_margin(r, ratio_or_inf(bound - x.mean, err0(x)), sigma);
  return r;
}

Relation test(std::string label, bool ok, std::string text, std::vector<std::string> shapes) {
  Relation r;
  r.label = std::move(label);
  r.op = RelationOp::test;
  r.status = ok ? RelationStatus::yes : RelationStatus::no;
  r.margin = ok ? INFINITY : -INFINITY;
  r.p_no = ok ? 1.0 : 0.0;
  r.text = std::move(text);
  r.shapes = std::move(shapes);
  return r;
}

Relation count_of(std::string label, int established, int contradicted, int n, int need, std::string text,
                  std::vector<std::string> shapes) {
  Relation r = test(std::move(label), true, std::move(text), std::move(shapes));
  if (established >= need) return r;
  const bool no = n - contradicted < need;
  r.status = no ? RelationStatus::no : RelationStatus::unresolved;
  r.margin = no ? -INFINITY : 0.0;
  r.p_no = no ? 0.0 : 1.0;
  return r;
}

CheckVerdict verdict_of(const std::vector<Relation>& rels) {
  if (rels.empty()) return CheckVerdict::no_data;
  bool all_yes = true, any_no = false;
  for (const auto& r : rels) {
    all_yes = all_yes && r.status == RelationStatus::yes;
    any_no = any_no || r.status == RelationStatus::no;
  }
  return all_yes ? CheckVerdict::holds : (any_no ? CheckVerdict::fails : CheckVerdict::consistent);
}

}  // namespace dragdem::report

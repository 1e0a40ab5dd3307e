#pragma once
// One relation between measured values that a claim of the paper states
// (A > B, A ≈ B within a tolerance, x ≤ a bound, a yes/no test), how it came
// out, and the check that gathers the relations of one condition (friction,
// velocity, depth). Every relation carries what the claim-level verdict
// needs: z, an effect size, the one-sided p-value of its contradiction (for
// the Holm correction over a claim's relations) and the shapes it involves
// (so that one shape failing several claims shows as one cause).
// docs/analysis.md, "The claims", gives the rules.
#include <string>
#include <vector>

#include "report/campaign_data.hpp"

namespace dragdem::report {

// What a relation states; the value is the character of orderings.csv's op column.
enum class RelationOp : char { greater = '>', approx = '~', at_most = '<', test = 'b' };

// How a relation came out at the significance threshold sigma, before any
// family-wise correction: yes established; weak (">" only) the right sign
// within sigma; against (">" only) the wrong sign within sigma; unresolved
// (≈, ≤) the interval straddles the tolerance; no contradicted beyond sigma.
enum class RelationStatus { yes, weak, against, unresolved, no };
std::string to_string(RelationStatus s);  // "yes", "weak", "against", "unresolved", "no"

// A check's verdict after the claim's Holm correction: holds (every relation
// yes), fails (a relation contradicted after Holm), consistent otherwise, or
// no data (no relation to judge).
enum class CheckVerdict { holds, consistent, fails, no_data };
std::string to_string(CheckVerdict v);  // "holds", "consistent", "fails", "no data"

struct Relation {
  std::string label;  // "S1 > S5", "v=12: S7 > S6", "peak at v = 12 in [10, 14]"
  RelationOp op = RelationOp::greater;
  Value a, b;          // the two sides (greater, approx); at_most: a the value, b the bound
  double tol = kNaN;   // approx, at_most: the tolerance in the units of a (absolute)
  double z = kNaN;     // (a - b) / sqrt(ea^2 + eb^2)
  double rel = kNaN;   // effect size: (a - b) / max(|a|, |b|), signed
  double margin = kNaN;  // how far toward "yes", in errors: > z; ≈ (tol - |d|) / s; ≤ (b - a) / s
  double p_no = 1.0;   // one-sided p-value of the contradiction (0 for a failed test without errors)
  bool holm_no = false;  // contradicted after the Holm correction over the claim's relations
  RelationStatus status = RelationStatus::no;
  std::vector<std::string> shapes;  // the shapes whose values enter the relation
  std::string text;    // extra words (tests)
};

struct Check {
  std::string id;         // the claim: drag_high, drag_low, yield_drag, ...
  std::string statement;  // what is tested, in words
  std::string condition;  // "mu = 0.1, v = 12"
  double mu = kNaN, velocity = kNaN, depth = kNaN;
  std::string values;     // the numbers compared, in the statement's order
  std::vector<Relation> relations;
  CheckVerdict verdict = CheckVerdict::no_data;
  std::string note;
  std::vector<std::string> missing;  // shapes the claim names that have no value here
};

// A > B: yes when z > sigma, weak when 0 < z <= sigma, against when
// -sigma <= z <= 0, no when z < -sigma.
Relation greater(std::string label, const Value& a, const Value& b, double sigma, std::vector<std::string> shapes = {});

// A ≈ B within tol (relative to the larger magnitude), as an equivalence test
// (TOST): yes when the sigma interval of A - B lies inside +-tol max(|A|,|B|),
// no when |A - B| exceeds the tolerance by more than sigma errors, unresolved
// otherwise (the interval is wider than what it must fit into).
Relation approx(std::string label, const Value& a, const Value& b, double tol, double sigma,
                std::vector<std::string> shapes = {});

// x ≈ 0 within an absolute tolerance tol (a slope, a change): the same TOST.
Relation near_zero(std::string label, const Value& x, double tol, double sigma, std::vector<std::string> shapes = {});

// x <= bound: yes when x + sigma err <= bound, no when x - sigma err > bound, else unresolved.
Relation at_most(std::string label, const Value& x, double bound, double sigma, std::vector<std::string> shapes = {});

// A yes/no test without errors (p_no 0 when false).
Relation test(std::string label, bool ok, std::string text, std::vector<std::string> shapes = {});

// A count over items of one claim's words ("almost all", "most"): yes when at
// least `need` of `n` items are established, no when so many are
// contradicted that fewer than `need` can hold, unresolved otherwise.
Relation count_of(std::string label, int established, int contradicted, int n, int need, std::string text,
                  std::vector<std::string> shapes = {});

// The verdict of a check from its relations (before Holm: no at sigma fails).
CheckVerdict verdict_of(const std::vector<Relation>& rels);

// The standard normal distribution function.
double normal_cdf(double z);
// The upper tail of chi^2 with k degrees of freedom: P(X > x).
double chi2_sf(double x, int k);

}  // namespace dragdem::report

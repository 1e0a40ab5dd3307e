#pragma once
// The pieces the claims are made of: a check opened for a claim and a
// condition, shape orderings in chain notation, the paper's open velocity
// ranges, and short number formats. Internal to src/report/claims.
#include <map>
#include <string>
#include <vector>

#include "report/claims/claim.hpp"

namespace dragdem::report::kit {

extern const std::vector<std::string> kAllShapes;

std::string vlabel(double v);   // a velocity or depth, 4 digits
std::string fmt_mu(double mu);  // a friction, 3 digits

// The paper prints its velocity ranges as open intervals ("0.1<v<4", l. 203);
// an end that is the end of the paper's own velocity range (0.1 or 20, l. 24)
// is included, since the paper ran it and counts it in the regime.
bool in_open(double v, const Range& r);

Check open_check(const ClaimDef& def, std::string condition, double mu, double v, double h);
void finish_check(Check& ch, const std::vector<std::string>& vals, std::vector<Check>& out);

// A shape ordering: "a ~ b > c" (a, b about equal within tol, both above c),
// "{a,b} > {c,d}" (every cross pair, members not compared). Shapes without
// a value are dropped and named in `missing`.
std::vector<Relation> chain_relations(const std::string& spec, const ShapeValues& vals, double tol, double sigma,
                                      std::string& missing, const std::string& prefix = "");
// The chain as printed ("~" as "≈").
std::string printed(const std::string& chain);
// "S1 123 ± 4; S2 ..." in the chain's order.
std::string chain_values(const std::string& spec, const ShapeValues& vals,
                         const std::map<std::string, std::string>& extra = {});
void add_chain_check(std::vector<Check>& out, const ClaimDef& def, const std::string& condition,
                     const std::string& spec, const ShapeValues& vals, double tol, double sigma, double mu, double v,
                     double h, const std::map<std::string, std::string>& extra = {});

// The steady velocity points of one (shape, mu) at the main depth, by v.
std::vector<std::pair<double, Value>> series_of(const std::map<double, ShapeValues>& byv, const std::string& shape);

// The FitRow of (shape, mu) at the main depth, nullptr when none.
const FitRow* fit_of(const ClaimInput& in, const std::vector<FitRow>& fits, const std::string& shape, double mu);

// "F_L does not change with x" as an equivalence test: the change of a line
// fitted over the points, slope x (x_last - x_first), ≈ 0 within tol of the
// larger fitted end. `val` gets the numbers in words.
Relation flat_relation(const std::string& shape, const char* x, const std::vector<std::pair<double, Value>>& pts,
                       double tol, double sigma, std::string& val);

// The largest value (and its v) of a series whose v satisfies keep(v).
template <class Keep>
bool max_where(const std::vector<std::pair<double, Value>>& s, Keep keep, double& at, Value& best) {
  bool any = false;
  for (const auto& [v, x] : s)
    if (keep(v) && x.ok() && (!any || x.mean > best.mean)) {
      best = x;
      at = v;
      any = true;
    }
  return any;
}

}  // namespace dragdem::report::kit

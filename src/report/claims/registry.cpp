// claims(): the families' lists in the report's order, and evaluate_claims(),
// which runs them and applies the Holm correction per claim.
#include <algorithm>

#include "core/error.hpp"
#include "report/claims/claim.hpp"
#include "report/claims/verdict.hpp"

namespace dragdem::report {

std::string to_string(Family f) {
  switch (f) {
    case Family::drag: return "drag";
    case Family::contacts: return "contacts and Table 1";
    case Family::lift: return "lift";
    case Family::depth: return "depth";
    case Family::profile: return "force profiles and flow";
  }
  return "?";
}

Index build_index(const Campaign& c) {
  Index ix;
  for (const auto& p : c.velocity) {
    if (!p.steady || p.depth != c.main_depth) continue;
    ix.drag[p.mu][p.velocity][p.shape] = p.F_D;
    ix.lift[p.mu][p.velocity][p.shape] = p.F_L;
    ix.vdirs[{p.mu, p.velocity, p.depth, p.shape}] = p.dirs;
  }
  for (const auto& p : c.depth) {
    if (!p.steady) continue;
    ix.ddrag[{p.mu, p.velocity}][p.depth][p.shape] = p.F_D;
    ix.dlift[{p.mu, p.velocity}][p.depth][p.shape] = p.F_L;
    ix.ddirs[{p.mu, p.velocity, p.depth, p.shape}] = p.dirs;
  }
  return ix;
}

const std::vector<ClaimDef>& claims() {
  static const std::vector<ClaimDef> all = [] {
    std::vector<ClaimDef> v;
    for (auto family : {drag_claims, contact_claims, lift_claims, depth_claims, profile_claims})
      for (auto& d : family()) v.push_back(d);
    return v;
  }();
  return all;
}

const ClaimDef& claim(const std::string& id) {
  for (const auto& d : claims())
    if (id == d.id) return d;
  throw Error("internal: no claim '" + id + "'");
}

std::vector<Check> evaluate_claims(const ClaimInput& in) {
  std::vector<Check> out;
  for (const auto& d : claims()) {
    if (!d.evaluate) continue;
    std::vector<Check> mine;
    d.evaluate(d, in, mine);
    std::vector<Check*> ptrs;
    for (auto& ch : mine) ptrs.push_back(&ch);
    apply_holm(ptrs, in.c.settings.sigma);
    for (auto& ch : mine) out.push_back(std::move(ch));
  }
  return out;
}

}  // namespace dragdem::report

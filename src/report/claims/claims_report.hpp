#pragma once
// The claims section of REPRODUCTION.md: per claim its verdict in words
// (with the scale), the relation that decides it with its effect size and z,
// the shape behind several failing claims, and per claim the paper's
// sentence, the test and the conditions.
#include <string>
#include <vector>

#include "report/claims/claim.hpp"
#include "report/claims/verdict.hpp"

namespace dragdem::report {

// One campaign's claims as the report sees them.
struct ClaimsView {
  const Analysis& a;
  double sigma = 2;
  std::string scale_velocity, scale_depth;  // "W = 100, h = 30", for "not reproduced at this scale (...)"
  std::string name;                         // "quick (h = 10)": the column head when beside another
};

struct ClaimOutcome {
  const ClaimDef* def = nullptr;
  ClaimJudgement j;
  std::string words;  // verdict_words with the scale of the claim's family
};
std::vector<ClaimOutcome> claim_outcomes(const ClaimsView& v);

// "## The paper's claims on our data" and everything under it.
std::string claims_markdown(const ClaimsView& ours, const ClaimsView* beside, const std::string& beside_db);

}  // namespace dragdem::report

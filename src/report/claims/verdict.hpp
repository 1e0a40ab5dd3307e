#pragma once
// A claim's verdict from the relations of all its conditions, in the words
// the report uses: "reproduced" (every relation established at sigma: an
// intersection-union test, which needs no correction for their number),
// "not reproduced at this scale" (a relation contradicted after Holm's
// family-wise correction over the claim's relations), "consistent, not
// resolved" otherwise, "not testable" without a relation. With the deciding
// relation and its effect size, and the shape behind the contradictions.
#include <string>
#include <vector>

#include "report/claims/relation.hpp"

namespace dragdem::report {

// reproduced_in_part: every relation established, but some of the shapes or
// frictions the sentence speaks of are not in the campaign.
enum class ClaimVerdict { reproduced, reproduced_in_part, unresolved, not_reproduced, not_testable };

// Holm's step-down over one-sided p-values at family level alpha: which are rejected.
std::vector<bool> holm(const std::vector<double>& p, double alpha);
// The family level that sigma stands for: one-sided Phi(-sigma) (0.023 at 2).
double family_alpha(double sigma);

// Sets holm_no on every relation of one claim's checks and their verdicts from it.
void apply_holm(const std::vector<Check*>& checks, double sigma);

struct ClaimJudgement {
  ClaimVerdict verdict = ClaimVerdict::not_testable;
  int conditions = 0, tested = 0;  // checks, and checks with a relation
  int relations = 0, yes = 0, no_single = 0, no_holm = 0;
  const Relation* deciding = nullptr;  // the strongest contradiction, else the least established relation
  const Check* deciding_check = nullptr;
  // Among the contradicted relations (after Holm): the shape in most of them,
  // and the verdict with that shape's relations left out.
  std::string cause;
  int cause_count = 0;
  ClaimVerdict without_cause = ClaimVerdict::not_testable;
  // What the sentence speaks of that the campaign lacks: shapes in none of
  // the relations, shapes some tested check names but has no value for, and
  // frictions (of the claim's) with no tested check.
  std::vector<std::string> missing_shapes, shapes_missing_somewhere;
  std::vector<double> missing_frictions;
};
// `frictions`, `shapes`: those the claim's sentence speaks of (ClaimDef's).
ClaimJudgement judge_claim(const std::vector<const Check*>& checks, double sigma,
                           const std::vector<double>& frictions = {}, const std::vector<std::string>& shapes = {});
// "no data for S2, S4; S5 missing at some conditions; none at mu = 0, 0.5", or "" when nothing is missing.
std::string coverage_text(const ClaimJudgement& j);

// "reproduced", "reproduced where tested", "consistent, not resolved",
// "not reproduced at this scale (W = 100, h = 30)", "not testable".
std::string verdict_words(ClaimVerdict v, const std::string& scale = "");
// The deciding relation in words: condition, label, values, effect and z.
std::string deciding_text(const ClaimJudgement& j);
// A relation's effect size in words ("differ 13 %", "0.8 below the bound").
std::string effect_text(const Relation& r);

}  // namespace dragdem::report

#include "report/claims/claims_report.hpp"

#include <fmt/format.h>

#include <map>

#include "report/analysis_files.hpp"

namespace dragdem::report {
namespace {

using Rows = std::vector<std::vector<std::string>>;

std::vector<const Check*> checks_of(const Analysis& a, const std::string& id) {
  std::vector<const Check*> out;
  for (const auto& ch : a.checks)
    if (ch.id == id) out.push_back(&ch);
  return out;
}

std::string counts_s(const ClaimJudgement& j) {
  if (j.relations == 0) return "";
  return fmt::format("{} of {} relations established; {} contradicted at 2 errors, {} after Holm", j.yes, j.relations,
                     j.no_single, j.no_holm);
}

std::string condition_rows(const std::vector<const Check*>& cs) {
  const std::size_t shown_max = 12;
  Rows rows;
  for (std::size_t i = 0; i < cs.size() && i < shown_max; ++i) {
    std::vector<std::string> bad;
    for (const auto& r : cs[i]->relations)
      if (r.status != RelationStatus::yes && bad.size() < 3)
        bad.push_back(fmt::format("{} ({}{}, z = {})", r.label, to_string(r.status), r.holm_no ? ", after Holm" : "",
                                  num(r.z, 3)));
    rows.push_back({cs[i]->condition, to_string(cs[i]->verdict), cs[i]->values, fmt::format("{}", fmt::join(bad, "; ")),
                    cs[i]->note});
  }
  std::string md =
      markdown_table({"condition", "verdict", "what we measured", "relations not established (first 3)", "note"}, rows);
  if (cs.size() > shown_max) md += fmt::format("\nand {} more conditions (tables/orderings_summary.csv)\n", cs.size() - shown_max);
  return md;
}

// Shapes whose relations alone make several claims fail: one cause, said once.
std::string causes_paragraph(const std::vector<ClaimOutcome>& os) {
  std::map<std::string, std::vector<std::string>> by;
  for (const auto& o : os)
    if (o.j.verdict == ClaimVerdict::not_reproduced && !o.j.cause.empty() &&
        o.j.without_cause != ClaimVerdict::not_reproduced && o.j.without_cause != ClaimVerdict::not_testable)
      by[o.j.cause].push_back(fmt::format("`{}` ({} of {} contradictions; without it: {})", o.def->id, o.j.cause_count,
                                          o.j.no_holm, verdict_words(o.j.without_cause)));
  if (by.empty()) return "No single shape is behind the failure of a claim: each failing claim fails without any one shape too.\n\n";
  std::string md = "One cause behind several verdicts: the claims below fail only through one shape's relations "
                   "(left out, the claim is no longer contradicted; a claim about one shape alone is not listed).\n\n";
  for (const auto& [shape, list] : by) md += fmt::format("- {}: {}.\n", shape, fmt::join(list, "; "));
  return md + "\n";
}

std::string intro(double sigma) {
  return fmt::format(
      "Each claim is one unit of `src/report/claims/` (its sentence, line and test; docs/analysis.md, \"The claims\"). "
      "A > B is established when z = (A - B) / sqrt(err_A^2 + err_B^2) > {0}. \"≈ within X %\" is an equivalence "
      "test: established when the {0}-error interval of A - B lies inside +-X % of the larger, contradicted when "
      "|A - B| exceeds the tolerance by more than {0} errors, unresolved otherwise. A claim is **reproduced** when "
      "every relation of every condition is established (**reproduced where tested** when the campaign lacks some "
      "of the shapes or frictions the sentence speaks of), **not reproduced at this scale** when one is contradicted "
      "after Holm's correction over all the claim's relations (family level Phi(-{0}) one-sided), and **consistent, "
      "not resolved** otherwise. The deciding relation is the strongest contradiction, or else the least "
      "established relation, with its effect size and z.\n\n",
      num(sigma));
}

}  // namespace

std::vector<ClaimOutcome> claim_outcomes(const ClaimsView& v) {
  std::vector<ClaimOutcome> out;
  for (const auto& d : claims()) {
    ClaimOutcome o;
    o.def = &d;
    o.j = judge_claim(checks_of(v.a, d.id), v.sigma, d.frictions, d.shapes);
    const bool depth = d.family == Family::depth;
    if (!d.evaluate)
      o.words = "not testable yet";
    else if (o.j.verdict == ClaimVerdict::not_testable)
      o.words = "not testable on this campaign";
    else
      o.words = verdict_words(o.j.verdict, depth ? v.scale_depth : v.scale_velocity);
    if (const auto missing = coverage_text(o.j); !missing.empty() && o.j.verdict != ClaimVerdict::not_testable)
      o.words += " (" + missing + ")";
    out.push_back(std::move(o));
  }
  return out;
}

std::string claims_markdown(const ClaimsView& ours, const ClaimsView* beside, const std::string& beside_db) {
  std::string md = "## The paper's claims on our data\n\n" + intro(ours.sigma);
  std::vector<std::string> head{"claim", "tex", "verdict", "deciding relation", "relations"};
  if (beside) {
    head.push_back("on " + beside->name);
    md += fmt::format("The last column is the verdict on campaign {} (`{}`), tested the same way.\n\n", beside->name,
                      beside_db);
  }
  const auto os = claim_outcomes(ours);
  std::vector<ClaimOutcome> other;
  if (beside) other = claim_outcomes(*beside);
  Rows summary;
  std::string detail;
  Family last = Family::profile;
  for (std::size_t i = 0; i < os.size(); ++i) {
    const auto& o = os[i];
    summary.push_back({"`" + std::string(o.def->id) + "`", fmt::format("l. {}", o.def->line), "**" + o.words + "**",
                       deciding_text(o.j), counts_s(o.j)});
    if (beside) summary.back().push_back(other[i].words);
    if (i == 0 || o.def->family != last) detail += fmt::format("### The {} claims\n\n", to_string(o.def->family));
    last = o.def->family;
    detail += fmt::format("#### `{}` (l. {}): {}\n\nPaper: {}\n\nTested: {}\n\n", o.def->id, o.def->line, o.words,
                          o.def->sentence, o.def->tested);
    if (!o.def->evaluate || o.j.verdict == ClaimVerdict::not_testable) detail += fmt::format("Needs {}.\n\n", o.def->needs);
    if (o.j.deciding) detail += fmt::format("Deciding: {}.\n\n", deciding_text(o.j));
    const auto cs = checks_of(ours.a, o.def->id);
    if (!cs.empty()) detail += condition_rows(cs) + "\n";
  }
  md += markdown_table(head, summary) + "\n" + causes_paragraph(os) + detail;
  return md;
}

}  // namespace dragdem::report

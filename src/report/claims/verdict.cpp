#include "report/claims/verdict.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "report/tables.hpp"

namespace dragdem::report {

double family_alpha(double sigma) { return normal_cdf(-sigma); }

std::vector<bool> holm(const std::vector<double>& p, double alpha) {
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  std::vector<bool> rejected(p.size(), false);
  const std::size_t m = p.size();
  for (std::size_t k = 0; k < m; ++k) {
    if (!(p[order[k]] <= alpha / static_cast<double>(m - k))) break;  // step-down: stop at the first kept
    rejected[order[k]] = true;
  }
  return rejected;
}

void apply_holm(const std::vector<Check*>& checks, double sigma) {
  std::vector<Relation*> rels;
  for (Check* c : checks)
    for (auto& r : c->relations) rels.push_back(&r);
  std::vector<double> p;
  for (const Relation* r : rels) p.push_back(r->p_no);
  const auto rej = holm(p, family_alpha(sigma));
  for (std::size_t i = 0; i < rels.size(); ++i) rels[i]->holm_no = rej[i] && rels[i]->status == RelationStatus::no;
  for (Check* c : checks) {
    if (c->relations.empty()) {
      c->verdict = CheckVerdict::no_data;
      continue;
    }
    bool all_yes = true, any_no = false;
    for (const auto& r : c->relations) {
      all_yes = all_yes && r.status == RelationStatus::yes;
      any_no = any_no || r.holm_no;
    }
    c->verdict = all_yes ? CheckVerdict::holds : (any_no ? CheckVerdict::fails : CheckVerdict::consistent);
  }
}

namespace {

struct Rel {
  const Relation* r;
  const Check* c;
};

// The verdict of a set of relations, Holm applied over exactly this set.
ClaimVerdict verdict_over(const std::vector<Rel>& rels, double sigma) {
  if (rels.empty()) return ClaimVerdict::not_testable;
  std::vector<double> p;
  for (const auto& x : rels) p.push_back(x.r->p_no);
  const auto rej = holm(p, family_alpha(sigma));
  bool all_yes = true;
  for (std::size_t i = 0; i < rels.size(); ++i) {
    if (rej[i] && rels[i].r->status == RelationStatus::no) return ClaimVerdict::not_reproduced;
    all_yes = all_yes && rels[i].r->status == RelationStatus::yes;
  }
  return all_yes ? ClaimVerdict::reproduced : ClaimVerdict::unresolved;
}

// The shape named in most contradicted relations, and the verdict without it.
void find_cause(ClaimJudgement& j, const std::vector<Rel>& rels, double sigma) {
  std::map<std::string, int> k;
  for (const auto& x : rels)
    if (x.r->holm_no)
      for (const auto& s : x.r->shapes) k[s]++;
  for (const auto& [s, n] : k)
    if (n > j.cause_count) {
      j.cause = s;
      j.cause_count = n;
    }
  if (j.cause.empty()) return;
  std::vector<Rel> rest;
  for (const auto& x : rels)
    if (std::find(x.r->shapes.begin(), x.r->shapes.end(), j.cause) == x.r->shapes.end()) rest.push_back(x);
  j.without_cause = verdict_over(rest, sigma);
}

// What the claim speaks of and the checks lack: every relation established
// on part of it reproduces it only in part.
void find_missing(ClaimJudgement& j, const std::vector<const Check*>& checks, const std::vector<double>& frictions,
                  const std::vector<std::string>& shapes) {
  std::set<std::string> missing, seen;
  std::set<double> tested;
  for (const Check* c : checks) {
    if (c->relations.empty()) continue;  // a condition with nothing measured: its friction may be missing
    missing.insert(c->missing.begin(), c->missing.end());
    tested.insert(c->mu);
    for (const auto& r : c->relations) seen.insert(r.shapes.begin(), r.shapes.end());
  }
  for (const auto& s : shapes)
    if (!seen.count(s)) missing.insert(s);
  for (const auto& s : missing) (seen.count(s) ? j.shapes_missing_somewhere : j.missing_shapes).push_back(s);
  for (double mu : frictions)
    if (std::none_of(tested.begin(), tested.end(), [mu](double t) { return std::fabs(t - mu) < 1e-9; }))
      j.missing_frictions.push_back(mu);
  if (j.verdict == ClaimVerdict::reproduced &&
      (!j.missing_shapes.empty() || !j.shapes_missing_somewhere.empty() || !j.missing_frictions.empty()))
    j.verdict = ClaimVerdict::reproduced_in_part;
}

}  // namespace

std::string coverage_text(const ClaimJudgement& j) {
  std::vector<std::string> parts;
  if (!j.missing_shapes.empty()) parts.push_back(fmt::format("no data for {}", fmt::join(j.missing_shapes, ", ")));
  if (!j.shapes_missing_somewhere.empty())
    parts.push_back(fmt::format("{} missing at some conditions", fmt::join(j.shapes_missing_somewhere, ", ")));
  if (!j.missing_frictions.empty()) {
    std::vector<std::string> mus;
    for (double mu : j.missing_frictions) mus.push_back(num(mu));
    parts.push_back(fmt::format("none at mu = {}", fmt::join(mus, ", ")));
  }
  return fmt::format("{}", fmt::join(parts, "; "));
}

ClaimJudgement judge_claim(const std::vector<const Check*>& checks, double sigma, const std::vector<double>& frictions,
                           const std::vector<std::string>& shapes) {
  ClaimJudgement j;
  std::vector<Rel> rels;
  for (const Check* c : checks) {
    ++j.conditions;
    j.tested += !c->relations.empty();
    for (const auto& r : c->relations) rels.push_back({&r, c});
  }
  j.relations = static_cast<int>(rels.size());
  j.verdict = verdict_over(rels, sigma);
  for (const auto& x : rels) {
    j.yes += x.r->status == RelationStatus::yes;
    j.no_single += x.r->status == RelationStatus::no;
    j.no_holm += x.r->holm_no;
  }
  // Deciding: the contradiction with the smallest p when the claim fails,
  // else the relation least far toward "yes".
  const Rel* best = nullptr;
  for (const auto& x : rels) {
    if (j.verdict == ClaimVerdict::not_reproduced) {
      if (x.r->holm_no && (!best || x.r->p_no < best->r->p_no)) best = &x;
    } else if (!best || x.r->margin < best->r->margin) {
      best = &x;
    }
  }
  if (best) {
    j.deciding = best->r;
    j.deciding_check = best->c;
  }
  if (j.verdict == ClaimVerdict::not_reproduced) find_cause(j, rels, sigma);
  if (j.verdict != ClaimVerdict::not_testable) find_missing(j, checks, frictions, shapes);
  return j;
}

std::string verdict_words(ClaimVerdict v, const std::string& scale) {
  switch (v) {
    case ClaimVerdict::reproduced: return "reproduced";
    case ClaimVerdict::reproduced_in_part: return "reproduced where tested";
    case ClaimVerdict::unresolved: return "consistent, not resolved";
    case ClaimVerdict::not_reproduced:
      return scale.empty() ? "not reproduced at this scale" : fmt::format("not reproduced at this scale ({})", scale);
    case ClaimVerdict::not_testable: return "not testable";
  }
  return "?";
}

std::string effect_text(const Relation& r) {
  switch (r.op) {
    case RelationOp::greater:
      return fmt::format("A - B = {} ({} % of the larger)", num(r.a.mean - r.b.mean, 3), num(100 * r.rel, 3));
    case RelationOp::approx:
      return std::isfinite(r.rel) ? fmt::format("differ {} % (tolerance {} %)", num(100 * std::fabs(r.rel), 3),
                                                num(100 * r.tol / std::max(std::fabs(r.a.mean), std::fabs(r.b.mean)), 3))
                                  : fmt::format("{} against a tolerance of {}", num(r.a.mean, 3), num(r.tol, 3));
    case RelationOp::at_most:
      return fmt::format("{} against the bound {}", num(r.a.mean, 3), num(r.tol, 3));
    case RelationOp::test: return r.text;
  }
  return "";
}

std::string deciding_text(const ClaimJudgement& j) {
  if (!j.deciding) return "";
  const Relation& r = *j.deciding;
  const std::string where = j.deciding_check ? j.deciding_check->condition + ": " : "";
  if (r.op == RelationOp::test) return fmt::format("{}{} ({})", where, r.label, r.text);
  const std::string vals = r.op == RelationOp::at_most || std::isnan(r.rel) ? pm(r.a) : pm(r.a) + " vs " + pm(r.b);
  return fmt::format("{}{}: {}, {}, z = {}", where, r.label, vals, effect_text(r), num(r.z, 3));
}

}  // namespace dragdem::report

#include "report/claims/kit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "analysis/fits.hpp"
#include "report/paper_reference.hpp"

namespace dragdem::report::kit {

const std::vector<std::string> kAllShapes{"S1", "S2", "S3", "S4", "S5", "S6", "S7"};

std::string vlabel(double v) { return num(v, 4); }
std::string fmt_mu(double mu) { return num(mu, 3); }

bool in_open(double v, const Range& r) {
  const auto& p = paper::scale();
  const bool lo = v > r[0] + 1e-9 || (std::fabs(r[0] - p.v_lo) < 1e-9 && std::fabs(v - r[0]) < 1e-9);
  const bool hi = v < r[1] - 1e-9 || (std::fabs(r[1] - p.v_hi) < 1e-9 && std::fabs(v - r[1]) < 1e-9);
  return lo && hi;
}

Check open_check(const ClaimDef& def, std::string condition, double mu, double v, double h) {
  Check ch;
  ch.id = def.id;
  ch.statement = def.tested;
  ch.condition = std::move(condition);
  ch.mu = mu;
  ch.velocity = v;
  ch.depth = h;
  return ch;
}

void finish_check(Check& ch, const std::vector<std::string>& vals, std::vector<Check>& out) {
  if (!vals.empty()) ch.values = fmt::format("{}", fmt::join(vals, "; "));
  ch.verdict = verdict_of(ch.relations);
  out.push_back(std::move(ch));
}

namespace {

struct Group {
  std::vector<std::string> members;
  bool approx = true;  // "a ~ b ~ c" (members compared); false: "{a,b,c}" (not compared)
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i)
    if (i == s.size() || s[i] == sep) {
      out.push_back(s.substr(start, i - start));
      start = i + 1;
    }
  return out;
}

std::vector<Group> parse_chain(const std::string& spec) {
  std::vector<Group> gs;
  for (const auto& part : split(spec, '>')) {
    std::string t;
    for (char ch : part)
      if (ch != ' ') t += ch;
    Group g;
    if (!t.empty() && t.front() == '{') {
      g.approx = false;
      g.members = split(t.substr(1, t.size() - 2), ',');
    } else {
      g.members = split(t, '~');
    }
    gs.push_back(g);
  }
  return gs;
}

}  // namespace

std::vector<Relation> chain_relations(const std::string& spec, const ShapeValues& vals, double tol, double sigma,
                                      std::string& missing, const std::string& prefix) {
  auto gs = parse_chain(spec);
  std::set<std::string> miss;
  for (auto& g : gs) {
    std::vector<std::string> keep;
    for (const auto& m : g.members)
      if (vals.count(m) && vals.at(m).ok())
        keep.push_back(m);
      else
        miss.insert(m);
    g.members = keep;
  }
  gs.erase(std::remove_if(gs.begin(), gs.end(), [](const Group& g) { return g.members.empty(); }), gs.end());
  std::vector<Relation> rels;
  for (std::size_t k = 0; k < gs.size(); ++k) {
    if (gs[k].approx)
      for (std::size_t i = 0; i < gs[k].members.size(); ++i)
        for (std::size_t j = i + 1; j < gs[k].members.size(); ++j) {
          const auto &a = gs[k].members[i], &b = gs[k].members[j];
          rels.push_back(approx(prefix + a + " ≈ " + b, vals.at(a), vals.at(b), tol, sigma, {a, b}));
        }
    if (k + 1 < gs.size())
      for (const auto& a : gs[k].members)
        for (const auto& b : gs[k + 1].members)
          rels.push_back(greater(prefix + a + " > " + b, vals.at(a), vals.at(b), sigma, {a, b}));
  }
  missing.clear();
  for (const auto& m : miss) missing += (missing.empty() ? "" : ", ") + m;
  return rels;
}

std::string printed(const std::string& chain) {
  std::string out;
  for (char ch : chain) out += ch == '~' ? std::string("≈") : std::string(1, ch);
  return out;
}

std::string chain_values(const std::string& spec, const ShapeValues& vals,
                         const std::map<std::string, std::string>& extra) {
  std::vector<std::string> out;
  for (const auto& g : parse_chain(spec))
    for (const auto& m : g.members)
      if (vals.count(m) && vals.at(m).ok())
        out.push_back(m + " " + pm(vals.at(m)) + (extra.count(m) ? " " + extra.at(m) : ""));
  return fmt::format("{}", fmt::join(out, "; "));
}

void add_chain_check(std::vector<Check>& out, const ClaimDef& def, const std::string& condition,
                     const std::string& spec, const ShapeValues& vals, double tol, double sigma, double mu, double v,
                     double h, const std::map<std::string, std::string>& extra) {
  Check ch = open_check(def, condition, mu, v, h);
  std::string missing;
  ch.relations = chain_relations(spec, vals, tol, sigma, missing);
  ch.values = chain_values(spec, vals, extra);
  if (!missing.empty()) ch.note = "no data for " + missing;
  for (const auto& g : parse_chain(spec))
    for (const auto& m : g.members)
      if (!vals.count(m) || !vals.at(m).ok()) ch.missing.push_back(m);
  finish_check(ch, {}, out);
}

std::vector<std::pair<double, Value>> series_of(const std::map<double, ShapeValues>& byv, const std::string& shape) {
  std::vector<std::pair<double, Value>> s;
  for (const auto& [v, vals] : byv)
    if (vals.count(shape) && vals.at(shape).ok()) s.push_back({v, vals.at(shape)});
  return s;
}

const FitRow* fit_of(const ClaimInput& in, const std::vector<FitRow>& fits, const std::string& shape, double mu) {
  for (const auto& f : fits)
    if (f.shape == shape && std::fabs(f.mu - mu) < 1e-12 && f.depth == in.c.main_depth) return &f;
  return nullptr;
}

Relation flat_relation(const std::string& shape, const char* x, const std::vector<std::pair<double, Value>>& pts,
                       double tol, double sigma, std::string& val) {
  std::vector<double> v, l, e;
  for (const auto& [vv, y] : pts) {
    v.push_back(vv);
    l.push_back(y.mean);
    if (y.has_err()) e.push_back(y.err);
  }
  const auto f = analysis::fit_line(v, l, e.size() == v.size() ? e : std::vector<double>{});
  const double span = v.back() - v.front();
  const double ends = std::max(std::fabs(f.intercept + f.slope * v.front()), std::fabs(f.intercept + f.slope * v.back()));
  const Value change{f.slope * span, f.slope_err * span};
  val = fmt::format("{} change {} over {} = {}..{} (slope {})", shape, pm(change), x, vlabel(v.front()),
                    vlabel(v.back()), pm(f.slope, f.slope_err));
  return near_zero(fmt::format("{}: change of F_L ≈ 0", shape), change, tol * ends, sigma, {shape});
}

}  // namespace dragdem::report::kit

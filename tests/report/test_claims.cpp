// Each claim's encoding on a small synthetic table where the verdict is
// known: a model built to satisfy the paper's statement (reproduced), the
// same with the statement broken beyond the errors (not reproduced), and
// where the rule says so, with errors too large to tell (consistent, not
// resolved). Also the pieces: the equivalence test, Holm's correction, the
// open ranges, the one-cause analysis, and that every claim is a unit with
// its sentence and line.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "body/shapes.hpp"
#include "report/claims/claim.hpp"
#include "report/claims/kit.hpp"
#include "report/claims/verdict.hpp"
#include "report/tables.hpp"

namespace dragdem::report {
namespace {

const std::vector<std::string> kShapes{"S1", "S2", "S3", "S4", "S5", "S6", "S7"};
const std::vector<double> kVels{0.1, 0.5, 1, 2, 4, 8, 12, 16, 20};
const std::vector<double> kDepths{15, 30, 45, 60};
int si(const std::string& s) { return s[1] - '1'; }

using Fn = std::function<double(const std::string&, double mu, double v)>;
using DFn = std::function<double(const std::string&, double v, double h)>;

// ---------------------------------------------------------------- a model that satisfies the paper

double fy(const std::string& s, double mu) {
  static const std::map<std::string, double> b{{"S1", 350}, {"S2", 420}, {"S3", 300}, {"S4", 305},
                                               {"S5", 302}, {"S6", 298}, {"S7", 301}};
  return b.at(s) * (1 + mu);
}
double kin(const std::string& s) {
  static const std::map<std::string, double> k{{"S1", 30}, {"S2", 30}, {"S3", 19.5}, {"S4", 15},
                                               {"S5", 24}, {"S6", 30}, {"S7", 19.5}};
  return k.at(s);
}
// Constant to v = 4 with friction, rising from the start without; then + k v^2.
double paper_drag(const std::string& s, double mu, double v) {
  const double base = mu > 0 ? fy(s, mu) : fy(s, mu) * (1 + 0.2 * (std::min(v, 4.0) - 0.1));
  return v <= 4 ? base : base + kin(s) * v * v;
}
double paper_contacts(const std::string& s, double, double v) {
  const double n0 = 40 + si(s);
  return v <= 10 ? n0 * std::exp(-0.1 * v) : n0 * std::exp(-1.0);
}
// Lift: S2 peaking at 12 with the mid-regime order of l. 203; S6 negative at low v; S7 above S6.
double paper_lift(const std::string& s, double, double v) {
  static const std::map<std::string, double> top{{"S2", 700}, {"S1", 600}, {"S4", 500}, {"S7", 400},
                                                 {"S3", 300}, {"S5", 200}, {"S6", 100}};
  const double bump = std::exp(-4 * std::pow(std::log(v / 12), 2));  // 1 at v = 12, 0.72 at 16, 0.52 at 8
  return top.at(s) * bump + (s == "S6" && v < 4 ? -150 : 0.0) + (s == "S7" ? 50 : 0.0);
}

struct Model {
  Fn drag = paper_drag, lift = paper_lift, contacts = paper_contacts;
  double rel_err = 0.005, lift_err = 5;
  std::vector<double> mus{0.0, 0.1, 0.5};
  DFn ddrag = [](const std::string& s, double v, double h) { return (s == "S2" ? 12 : s == "S1" ? 11 : 10) * (1 + 0.1 * v) * h; };
  // v = 1: S3, S4, S5 flat, S1 and S2 rising, S7 rising then saturating; S6 lowest, falling at v = 5.
  DFn dlift = [](const std::string& s, double v, double h) {
    if (s == "S7") return 500 - 300 * std::exp(-h / 10);
    if (s == "S6") return v == 5.0 ? -100 - 2 * h : -100.0;
    if (s == "S1" || s == "S2") return 100 + 3 * h;
    return 100.0;
  };
  double depth_err = 0.005, depth_lift_err = 1;
  bool with_depth = true;
};

Campaign make(const Model& m) {
  Campaign c;
  c.main_depth = 30;
  for (const auto& s : kShapes)
    for (double mu : m.mus)
      for (double v : kVels) {
        Point p;
        p.shape = s, p.mu = mu, p.velocity = v, p.depth = 30, p.h = 30;
        const double d = m.drag(s, mu, v), n = m.contacts(s, mu, v);
        p.F_D = {d, m.rel_err * std::fabs(d)};
        p.F_L = {m.lift(s, mu, v), m.lift_err};
        p.N = {n, m.rel_err * n};
        p.replicas = 1;
        c.velocity.push_back(p);
      }
  if (m.with_depth)
    for (const auto& s : kShapes)
      for (double v : {1.0, 5.0})
        for (double h : kDepths) {
          Point p;
          p.shape = s, p.mu = 0.1, p.velocity = v, p.depth = h, p.h = h;
          const double d = m.ddrag(s, v, h);
          p.F_D = {d, m.depth_err * d};
          p.F_L = {m.dlift(s, v, h), m.depth_lift_err};
          p.N = {10, 0.1};
          p.replicas = 1;
          c.depth.push_back(p);
        }
  return c;
}

// The verdict of one claim on a campaign (and profiles, for the profile claims).
ClaimJudgement judge(const std::string& id, const Campaign& c, const std::vector<Profile>& profiles = {},
                     std::vector<Check>* keep = nullptr) {
  static std::vector<Check> store;
  const Analysis a = analyze_campaign(c);
  const Index ix = build_index(c);
  std::vector<Check> checks;
  const ClaimDef& d = claim(id);
  d.evaluate(d, ClaimInput{c, ix, a.fits, a.fits_paper, a.depth, profiles}, checks);
  std::vector<Check*> ptrs;
  for (auto& ch : checks) ptrs.push_back(&ch);
  apply_holm(ptrs, c.settings.sigma);
  std::vector<Check>& dst = keep ? *keep : store;
  dst = std::move(checks);
  std::vector<const Check*> cp;
  for (const auto& ch : dst) cp.push_back(&ch);
  return judge_claim(cp, c.settings.sigma, d.frictions, d.shapes);
}

ClaimVerdict verdict(const std::string& id, const Model& m) { return judge(id, make(m)).verdict; }

#define EXPECT_VERDICT(id, model, v) EXPECT_EQ(verdict(id, model), ClaimVerdict::v) << id

// ---------------------------------------------------------------- the pieces

// A campaign that lacks some of the shapes or frictions a sentence speaks of
// reproduces it only where it was tested, and says what it lacks.
TEST(ClaimCoverage, AClaimTestedOnPartOfWhatItSpeaksOfIsReproducedOnlyThere) {
  const Model paper;
  EXPECT_VERDICT("drag_low", paper, reproduced);
  Model one_mu = paper;
  one_mu.mus = {0.1};
  const auto j = judge("drag_low", make(one_mu));
  EXPECT_EQ(j.verdict, ClaimVerdict::reproduced_in_part);
  EXPECT_EQ(j.missing_frictions, (std::vector<double>{0.0, 0.5}));
  EXPECT_EQ(coverage_text(j), "none at mu = 0, 0.5");
  // A claim about mu = 0.1 alone is whole on a campaign of mu = 0.1.
  EXPECT_VERDICT("depth_linear", one_mu, reproduced);
  Campaign no_s2 = make(paper);
  std::erase_if(no_s2.velocity, [](const Point& p) { return p.shape == "S2"; });
  const auto k = judge("drag_low", no_s2);
  EXPECT_EQ(k.verdict, ClaimVerdict::reproduced_in_part);
  EXPECT_EQ(k.missing_shapes, (std::vector<std::string>{"S2"}));
  EXPECT_EQ(verdict_words(k.verdict), "reproduced where tested");
  // A contradiction on part of the shapes is a contradiction.
  Model broken = one_mu;
  broken.drag = [](const std::string& s, double mu, double v) { return paper_drag(s, mu, v) * (s == "S2" ? 0.5 : 1.0); };
  EXPECT_VERDICT("drag_low", broken, not_reproduced);
}

TEST(ClaimPieces, EquivalenceIsEstablishedOnlyWhenTheIntervalFitsTheTolerance) {
  // 2 % apart with 0.5 % errors inside 7 %: established.
  EXPECT_EQ(approx("", {102, 0.5}, {100, 0.5}, 0.07, 2).status, RelationStatus::yes);
  // 13 % apart with 7 % errors: formerly "≈" at |z| <= 2; now not resolved.
  EXPECT_EQ(approx("", {1137, 79}, {986, 75}, 0.07, 2).status, RelationStatus::unresolved);
  // 30 % apart with 1 % errors: beyond the tolerance by many errors.
  const Relation r = approx("", {130, 1.3}, {100, 1}, 0.07, 2);
  EXPECT_EQ(r.status, RelationStatus::no);
  EXPECT_LT(r.p_no, 1e-6);
  EXPECT_NEAR(r.rel, 30.0 / 130.0, 1e-12);
  // Within the tolerance but errors wider than it: unresolved, never "yes" by large errors.
  EXPECT_EQ(approx("", {100, 20}, {100, 20}, 0.07, 2).status, RelationStatus::unresolved);
}

TEST(ClaimPieces, HolmKeepsOneMarginalContradictionAmongManyAndRejectsAStrongOne) {
  const double alpha = family_alpha(2);
  EXPECT_NEAR(alpha, 0.02275, 1e-4);
  // One p of 0.01 among 90: significant alone, not after Holm.
  std::vector<double> p(90, 0.5);
  p[3] = 0.01;
  EXPECT_FALSE(holm(p, alpha)[3]);
  p[3] = 1e-5;
  EXPECT_TRUE(holm(p, alpha)[3]);
  // Step-down: the second smallest is compared with alpha / (m - 1).
  const auto r = holm({0.001, 0.011, 0.5}, 0.03);
  EXPECT_TRUE(r[0]);   // 0.001 <= 0.03 / 3
  EXPECT_TRUE(r[1]);   // 0.011 <= 0.03 / 2
  EXPECT_FALSE(r[2]);
  const auto q = holm({0.001, 0.02, 0.5}, 0.03);
  EXPECT_TRUE(q[0]);
  EXPECT_FALSE(q[1]);  // 0.02 > 0.015: and everything after it is kept
}

TEST(ClaimPieces, ChiSquareTailAndNormal) {
  EXPECT_NEAR(chi2_sf(3.841, 1), 0.05, 1e-3);
  EXPECT_NEAR(chi2_sf(18.307, 10), 0.05, 1e-3);
  EXPECT_NEAR(chi2_sf(2, 2), std::exp(-1.0), 1e-9);
  EXPECT_NEAR(normal_cdf(-2), 0.02275, 1e-5);
}

TEST(ClaimPieces, OpenRangesIncludeOnlyThePapersOwnEnds) {
  const Range low{0.1, 4};
  EXPECT_TRUE(kit::in_open(0.1, low));  // the paper's lowest velocity (l. 24)
  EXPECT_TRUE(kit::in_open(2, low));
  EXPECT_FALSE(kit::in_open(4, low));   // "0.1<v<4" (l. 203)
  EXPECT_FALSE(kit::in_open(14, Range{6, 14}));
  EXPECT_TRUE(kit::in_open(20, Range{14, 20}));
}

TEST(ClaimPieces, EveryClaimIsOneUnitWithItsSentenceAndLine) {
  std::set<std::string> ids;
  for (const auto& d : claims()) {
    EXPECT_TRUE(ids.insert(d.id).second) << d.id << " twice";
    EXPECT_GT(d.line, 20) << d.id;
    EXPECT_LT(d.line, 250) << d.id;
    EXPECT_NE(std::string(d.sentence).find('"'), std::string::npos) << d.id << ": the paper's words are quoted";
    EXPECT_FALSE(std::string(d.tested).empty()) << d.id;
    EXPECT_FALSE(std::string(d.needs).empty()) << d.id;
  }
  EXPECT_GE(ids.size(), 30u);
}

// ---------------------------------------------------------------- drag (l. 94-98)

TEST(DragClaims, OrderingsAndYieldDrag) {
  const Model paper;
  for (const char* id : {"drag_low", "drag_high", "yield_drag"}) EXPECT_VERDICT(id, paper, reproduced);
  Model swapped;  // S1 above S2 at low v by far more than the errors
  swapped.drag = [](const std::string& s, double mu, double v) {
    return paper_drag(s == "S1" ? "S2" : s == "S2" ? "S1" : s, mu, v);
  };
  EXPECT_VERDICT("drag_low", swapped, not_reproduced);
  EXPECT_VERDICT("yield_drag", swapped, not_reproduced);
  Model s4_high;  // S4 20 % above the rest at low v: "≈ within 7 %" contradicted, through S4 alone
  s4_high.drag = [](const std::string& s, double mu, double v) { return paper_drag(s, mu, v) * (s == "S4" && v < 1.23 ? 1.2 : 1.0); };
  const auto j = judge("drag_low", make(s4_high));
  EXPECT_EQ(j.verdict, ClaimVerdict::not_reproduced);
  EXPECT_EQ(j.cause, "S4");
  EXPECT_EQ(j.without_cause, ClaimVerdict::reproduced);
  Model noisy = paper;  // 10 % errors: nothing resolved, nothing contradicted
  noisy.rel_err = 0.10;
  EXPECT_VERDICT("drag_low", noisy, unresolved);
  EXPECT_VERDICT("drag_high", noisy, unresolved);
}

TEST(DragClaims, DragLowLeavesTheYieldVelocityToYieldDrag) {
  std::vector<Check> cs;
  judge("drag_low", make(Model{}), {}, &cs);
  for (const auto& c : cs) EXPECT_NE(c.velocity, 0.1) << c.condition;
  EXPECT_EQ(cs.size(), 3u * 2u);  // v = 0.5 and 1 at each mu
}

TEST(DragClaims, ConstantDragRegime) {
  EXPECT_VERDICT("constant_drag", Model{}, reproduced);
  Model rising;  // with friction too the drag rises 20 % per unit v from the start
  rising.drag = [](const std::string& s, double mu, double v) { return paper_drag(s, 0.0, v) * (1 + mu); };
  EXPECT_VERDICT("constant_drag", rising, not_reproduced);
  Model flat0;  // without friction a plateau
  flat0.drag = [](const std::string& s, double mu, double v) { return paper_drag(s, mu > 0 ? mu : 0.1, v); };
  EXPECT_VERDICT("constant_drag", flat0, not_reproduced);
}

TEST(DragClaims, AlphaAndPowerLaw) {
  EXPECT_VERDICT("alpha_constant", Model{}, reproduced);
  EXPECT_VERDICT("drag_no_power_law", Model{}, reproduced);
  Model power;  // F_D = 100 v^1.5 exactly: alpha keeps falling, one power law fits
  power.drag = [](const std::string&, double, double v) { return 100 * std::pow(v, 1.5); };
  EXPECT_VERDICT("alpha_constant", power, not_reproduced);
  EXPECT_VERDICT("drag_no_power_law", power, unresolved);  // a fitting law is no contradiction of "not valid"
}

// ---------------------------------------------------------------- contacts and Table 1 (l. 139, 194)

TEST(ContactClaims, EpsAndSaturation) {
  EXPECT_VERDICT("table1_eps", Model{}, reproduced);  // eps = -0.1 exactly
  EXPECT_VERDICT("n_saturation", Model{}, reproduced);
  Model steep;  // eps = -0.25 everywhere, no saturation
  steep.contacts = [](const std::string& s, double, double v) { return (40 + si(s)) * std::exp(-0.25 * v); };
  EXPECT_VERDICT("table1_eps", steep, not_reproduced);
  EXPECT_VERDICT("n_saturation", steep, unresolved);  // the same slope: not above eps, not resolved below
}

TEST(ContactClaims, TheToleranceIsThePapersOwnSpread) {
  std::vector<Check> cs;
  judge("table1_eps", make(Model{}), {}, &cs);
  ASSERT_FALSE(cs.empty());
  EXPECT_NE(cs.front().note.find("within 0.033"), std::string::npos) << cs.front().note;
  judge("table1_zeta1", make(Model{}), {}, &cs);
  for (const auto& c : cs) EXPECT_GT(c.mu, 0) << "zeta1 ≈ 1 is claimed for mu > 0 (l. 194)";
  if (!cs.empty()) {
    EXPECT_NE(cs.front().note.find("within 0.44"), std::string::npos) << cs.front().note;
  }
  judge("table1_zeta2", make(Model{}), {}, &cs);
  if (!cs.empty()) {
    EXPECT_NE(cs.front().note.find("within 0.591"), std::string::npos) << cs.front().note;
  }
  judge("table2_phi", make(Model{}), {}, &cs);
  ASSERT_FALSE(cs.empty());
  EXPECT_NE(cs.front().note.find("within 31.2 %"), std::string::npos) << cs.front().note;
}

TEST(ContactClaims, PhiAgainstLcsOverS) {
  Model m;  // N_inf / N_0 = l_cs / S of each shape exactly
  m.contacts = [](const std::string& s, double, double v) {
    const auto sh = body::default_shape(s);
    const double phi = body::cross_section(sh) / body::perimeter(sh);
    return v <= 10 ? 40 * std::exp(-0.1 * v) : 40 * phi * (1 + 0 * v);
  };
  // N0 comes from the fit over [0.1, 8]: exactly 40.
  EXPECT_VERDICT("table2_phi", m, reproduced);
  Model half = m;
  half.contacts = [&](const std::string& s, double mu, double v) { return v <= 10 ? m.contacts(s, mu, v) : m.contacts(s, mu, v) / 2; };
  EXPECT_VERDICT("table2_phi", half, not_reproduced);
}

// ---------------------------------------------------------------- lift (l. 203-220)

TEST(LiftClaims, OrderingsPeakAndSign) {
  const Model paper;
  for (const char* id : {"lift_mid_order", "lift_s2_max", "lift_mid_group", "lift_s7_s6", "lift_s6_negative",
                         "lift_s2_peak", "lift_decline"})
    EXPECT_VERDICT(id, paper, reproduced);
  Model s6_up = paper;  // S6 lifts up at low v
  s6_up.lift = [](const std::string& s, double mu, double v) { return s == "S6" ? 150.0 : paper_lift(s, mu, v); };
  EXPECT_VERDICT("lift_s6_negative", s6_up, not_reproduced);
  Model peak8 = paper;  // S2 peaks at v = 8, well above its lift at 12
  peak8.lift = [](const std::string& s, double mu, double v) {
    return s == "S2" ? 700 * std::exp(-4 * std::pow(std::log(v / 8), 2)) : paper_lift(s, mu, v);
  };
  EXPECT_VERDICT("lift_s2_peak", peak8, not_reproduced);
  Model mono = paper;  // S1, S2, S4 lift rising to the end: no maximum in the intermediate regime, no decline
  mono.lift = [](const std::string& s, double mu, double v) {
    return (s == "S1" || s == "S2" || s == "S4") ? 40 * v : paper_lift(s, mu, v);
  };
  EXPECT_VERDICT("lift_mid_order", mono, not_reproduced);
  EXPECT_VERDICT("lift_decline", mono, not_reproduced);
}

TEST(LiftClaims, S6NegativeIsTestedOnTheOpenLowRange) {
  Model m;  // negative below 4, positive at v = 4 itself (the paper's "0.1<v<4" leaves it out)
  m.lift = [](const std::string& s, double mu, double v) {
    return s == "S6" ? (v < 4 ? -150.0 : 200.0) : paper_lift(s, mu, v);
  };
  EXPECT_VERDICT("lift_s6_negative", m, reproduced);
}

TEST(LiftClaims, FlatAndSaturatingLifts) {
  Model flat;  // 300 at every v for every shape
  flat.lift = [](const std::string&, double, double) { return 300.0; };
  flat.lift_err = 1;
  for (const char* id : {"lift_flat_mu0", "lift_little_variation_mu0", "lift_saturates"}) EXPECT_VERDICT(id, flat, reproduced);
  Model rising = flat;  // +50 per unit v
  rising.lift = [](const std::string&, double, double v) { return 300 + 50 * v; };
  for (const char* id : {"lift_flat_mu0", "lift_little_variation_mu0", "lift_saturates"})
    EXPECT_VERDICT(id, rising, not_reproduced);
}

TEST(LiftClaims, S7AtMu01AndS3S5AtMu05) {
  Model m;  // high at low v, low at high v for every shape
  m.lift = [](const std::string&, double, double v) { return v < 4 ? 500.0 : 100.0; };
  EXPECT_VERDICT("lift_s7_low_max", m, reproduced);
  EXPECT_VERDICT("lift_mu05_low_high", m, reproduced);
  Model r;
  r.lift = [](const std::string&, double, double v) { return v < 4 ? 100.0 : 500.0; };
  EXPECT_VERDICT("lift_s7_low_max", r, not_reproduced);
  EXPECT_VERDICT("lift_mu05_low_high", r, not_reproduced);
}

// ---------------------------------------------------------------- depth (l. 225-227)

TEST(DepthClaims, DragAgainstDepth) {
  const Model paper;
  for (const char* id : {"depth_drag_order", "depth_spread", "depth_linear", "depth_proportional"})
    EXPECT_VERDICT(id, paper, reproduced);
  Model offset = paper;  // F_D = 400 + 10 h: linear, not proportional; S2 60 % above the rest
  offset.ddrag = [](const std::string& s, double, double h) { return (s == "S2" ? 1.6 : 1.0) * (400 + 10 * h); };
  EXPECT_VERDICT("depth_linear", offset, reproduced);
  EXPECT_VERDICT("depth_proportional", offset, not_reproduced);
  EXPECT_VERDICT("depth_spread", offset, not_reproduced);
  Model curved = paper;  // F_D = 10 h^1.5: a line is rejected
  curved.ddrag = [](const std::string&, double, double h) { return 10 * std::pow(h, 1.5); };
  EXPECT_VERDICT("depth_linear", curved, not_reproduced);
}

TEST(DepthClaims, LiftAgainstDepth) {
  const Model paper;
  for (const char* id : {"depth_lift_extremes", "depth_lift_s6", "depth_lift_v1"}) EXPECT_VERDICT(id, paper, reproduced);
  Model swapped = paper;  // S6 on top at every depth
  swapped.dlift = [base = paper.dlift](const std::string& s, double v, double h) {
    return s == "S6" ? 1000.0 + (v == 5.0 ? 5 * h : 0.0) : base(s, v, h);
  };
  EXPECT_VERDICT("depth_lift_extremes", swapped, not_reproduced);
  EXPECT_VERDICT("depth_lift_s6", swapped, not_reproduced);  // rising at v = 5
  Model one_off = paper;  // S7 below S1 at one depth only: "almost at all the depths" still holds
  one_off.dlift = [base = paper.dlift](const std::string& s, double v, double h) {
    return (s == "S7" && h == 60) ? 0.0 : base(s, v, h);
  };
  const auto j = judge("depth_lift_extremes", make(one_off));
  EXPECT_EQ(j.verdict, ClaimVerdict::reproduced);
}

// ---------------------------------------------------------------- profiles (l. 246-248)

// A profile of 72 bins with drag, lift and contacts given per angle.
Profile profile(const std::string& shape, double v, const std::function<double(double)>& drag,
                const std::function<double(double)>& lift, const std::function<double(double)>& contacts) {
  Profile p;
  p.shape = shape, p.mu = 0.1, p.velocity = v, p.depth = 30, p.replicas = 1;
  const int bins = 72;
  for (int b = 0; b < bins; ++b) {
    const double lo = -std::numbers::pi + 2 * std::numbers::pi * b / bins, hi = lo + 2 * std::numbers::pi / bins;
    const double t = 0.5 * (lo + hi);
    p.theta_lo.push_back(lo), p.theta_hi.push_back(hi), p.theta.push_back(t);
    p.drag.push_back(drag(t)), p.lift.push_back(lift(t)), p.contacts.push_back(contacts(t));
  }
  return p;
}

TEST(ProfileClaims, OnProfilesBuiltToTheStatements) {
  const double pi = std::numbers::pi;
  auto front = [](double t) { return std::max(0.0, std::cos(t)); };
  auto s7_lift = [pi](double t) { return t < 0 && t > -2 * pi / 3 ? 2.0 : (t > 0 && t < 2 * pi / 3 ? -1.0 : 0.0); };
  auto below = [](double t) { return t < 0 ? 2.0 : 1.0; };
  std::vector<Profile> good, bad;
  for (const auto& s : kShapes)
    for (double v : {1.0, 18.0}) {
      // The front share of the contacts rises with v, the back ones fall.
      auto contacts = [v, below](double t) { return below(t) * (std::fabs(t) < std::numbers::pi / 2 ? 1.0 : 2.0 / v); };
      good.push_back(profile(s, v, front, s7_lift, contacts));
      // Drag peaked at the back, lift of the wrong sign, contacts above.
      bad.push_back(profile(s, v, [](double t) { return std::max(0.0, -std::cos(t)); },
                            [&](double t) { return -s7_lift(t); }, [v](double t) { return (t > 0 ? 2.0 : 1.0) * v; }));
    }
  const Campaign c = make(Model{});
  for (const char* id : {"profile_contacts", "profile_blunt_front", "profile_front_peak", "profile_s7_faces",
                         "profile_curved_lower"}) {
    EXPECT_EQ(judge(id, c, good).verdict, ClaimVerdict::reproduced) << id;
    EXPECT_EQ(judge(id, c, bad).verdict, ClaimVerdict::not_reproduced) << id;
  }
  EXPECT_EQ(judge("profile_contacts", c, {}).verdict, ClaimVerdict::not_testable);
}

TEST(ProfileClaims, WhatNeedsNewMeasurementsSaysSo) {
  for (const char* id : {"flow_detachment", "n_inf_packing"}) {
    const ClaimDef& d = claim(id);
    EXPECT_EQ(d.evaluate, nullptr) << id;
    EXPECT_NE(std::string(d.needs).find("issue 35"), std::string::npos) << id;
  }
}

}  // namespace
}  // namespace dragdem::report

// The force-profile claims (section 3.5, l. 246-248, Fig. 9) on the angular
// profiles (profile_theta.csv) of Fig. 9's cases, and the flow statements of
// Fig. 6 (l. 203), which need fields no run records yet (issue 35).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "report/claims/kit.hpp"

namespace dragdem::report {
namespace {
using namespace kit;
constexpr double kPi = std::numbers::pi;

// The sum of one column of a profile over the bins whose centre satisfies keep(theta).
template <class Keep>
double sum_where(const Profile& p, const std::vector<double>& col, Keep keep) {
  double s = 0;
  for (std::size_t b = 0; b < p.theta.size() && b < col.size(); ++b)
    if (keep(p.theta[b])) s += col[b];
  return s;
}

std::vector<const Profile*> of_shape(const ClaimInput& in, const std::string& shape) {
  std::vector<const Profile*> v;
  for (const auto& p : in.profiles)
    if (p.shape == shape && !p.theta.empty()) v.push_back(&p);
  std::sort(v.begin(), v.end(), [](const Profile* a, const Profile* b) { return a->velocity < b->velocity; });
  return v;
}

std::string cond(const Profile& p) { return fmt::format("{}, mu = {}, v = {}", p.shape, fmt_mu(p.mu), vlabel(p.velocity)); }
constexpr const char* kNoErrors = "the profiles carry no error (one run each): tested on the means";

// l. 246: the share of the contacts at the front (|theta| < pi/2) rises and
// the contacts at the back fall from the lowest to the highest v. The share,
// since N itself falls with v (l. 139, eps < 0): "more at the front" cannot
// be a rise in number while the total falls as exp(eps v).
void profile_contacts(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  for (const auto& shape : kAllShapes) {
    const auto ps = of_shape(in, shape);
    if (ps.size() < 2) continue;
    const Profile &lo = *ps.front(), &hi = *ps.back();
    Check ch = open_check(d, fmt::format("{}, mu = {}, v = {} .. {}", shape, fmt_mu(lo.mu), vlabel(lo.velocity),
                                         vlabel(hi.velocity)),
                          lo.mu, kNaN, lo.depth);
    auto front = [](double t) { return std::fabs(t) < kPi / 2; };
    auto back = [](double t) { return std::fabs(t) > kPi / 2; };
    const double f0 = sum_where(lo, lo.contacts, front), f1 = sum_where(hi, hi.contacts, front);
    const double b0 = sum_where(lo, lo.contacts, back), b1 = sum_where(hi, hi.contacts, back);
    const double s0 = f0 / (f0 + b0), s1 = f1 / (f1 + b1);
    ch.relations.push_back(test("front share rises", s1 > s0, fmt::format("{} -> {}", num(s0, 3), num(s1, 3)), {shape}));
    ch.relations.push_back(test("back contacts fall", b1 < b0, fmt::format("{} -> {}", num(b0, 3), num(b1, 3)), {shape}));
    ch.note = kNoErrors;
    finish_check(ch, {fmt::format("front {} -> {}, back {} -> {}", num(f0, 3), num(f1, 3), num(b0, 3), num(b1, 3))}, out);
  }
}

// l. 246: S1, S2, S6 (blunt): more drag per unit angle on |theta| < pi/3 than elsewhere.
void profile_blunt_front(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  for (const char* shape : {"S1", "S2", "S6"})
    for (const Profile* p : of_shape(in, shape)) {
      Check ch = open_check(d, cond(*p), p->mu, p->velocity, p->depth);
      auto face = [](double t) { return std::fabs(t) < kPi / 3; };
      auto rest = [](double t) { return std::fabs(t) >= kPi / 3; };
      const double in_face = sum_where(*p, p->drag, face) / (2 * kPi / 3);
      const double elsewhere = sum_where(*p, p->drag, rest) / (4 * kPi / 3);
      ch.relations.push_back(test("drag per radian on |theta| < pi/3 above the rest", in_face > elsewhere,
                                  fmt::format("{} against {}", num(in_face, 3), num(elsewhere, 3)), {shape}));
      ch.note = kNoErrors;
      finish_check(ch, {}, out);
    }
}

// l. 246: S3, S5 (curved) and S4, S7 (pointed) have their largest drag at theta = 0:
// the bin of the largest drag touches theta = 0.
void profile_front_peak(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  for (const char* shape : {"S3", "S4", "S5", "S7"})
    for (const Profile* p : of_shape(in, shape)) {
      std::size_t k = 0;
      for (std::size_t b = 1; b < p->drag.size(); ++b)
        if (p->drag[b] > p->drag[k]) k = b;
      Check ch = open_check(d, cond(*p), p->mu, p->velocity, p->depth);
      const bool touches = p->theta_lo[k] <= 1e-9 && p->theta_hi[k] >= -1e-9;  // the bin holds or ends at 0
      ch.relations.push_back(test("largest drag at theta = 0", touches,
                                  fmt::format("largest in [{}, {}] pi", num(p->theta_lo[k] / kPi, 3),
                                              num(p->theta_hi[k] / kPi, 3)),
                                  {shape}));
      ch.note = kNoErrors;
      finish_check(ch, {}, out);
    }
}

// l. 248: S7 lifts up on its lower leading face (-2pi/3 < theta < 0), down on
// the upper one (0 < theta < 2pi/3), the upper weaker.
void profile_s7_faces(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  for (const Profile* p : of_shape(in, "S7")) {
    Check ch = open_check(d, cond(*p), p->mu, p->velocity, p->depth);
    const double lower = sum_where(*p, p->lift, [](double t) { return t > -2 * kPi / 3 && t < 0; });
    const double upper = sum_where(*p, p->lift, [](double t) { return t > 0 && t < 2 * kPi / 3; });
    ch.relations.push_back(test("lower leading face lifts up", lower > 0, num(lower, 3), {"S7"}));
    ch.relations.push_back(test("upper leading face pushes down", upper < 0, num(upper, 3), {"S7"}));
    ch.relations.push_back(test("the upper weaker", std::fabs(upper) < std::fabs(lower),
                                fmt::format("|{}| against |{}|", num(upper, 3), num(lower, 3)), {"S7"}));
    ch.note = kNoErrors;
    finish_check(ch, {fmt::format("lift lower face {}, upper face {}", num(lower, 3), num(upper, 3))}, out);
  }
}

// l. 248: S3, S4, S5 have more contacts on their lower surface than on their upper one.
void profile_curved_lower(const ClaimDef& d, const ClaimInput& in, std::vector<Check>& out) {
  for (const char* shape : {"S3", "S4", "S5"})
    for (const Profile* p : of_shape(in, shape)) {
      Check ch = open_check(d, cond(*p), p->mu, p->velocity, p->depth);
      const double lower = sum_where(*p, p->contacts, [](double t) { return t < 0; });
      const double upper = sum_where(*p, p->contacts, [](double t) { return t > 0; });
      ch.relations.push_back(test("more contacts below than above", lower > upper,
                                  fmt::format("{} against {}", num(lower, 3), num(upper, 3)), {shape}));
      ch.note = kNoErrors;
      finish_check(ch, {}, out);
    }
}

}  // namespace

std::vector<ClaimDef> profile_claims() {
  return {
      {"profile_contacts", Family::profile, 246,
       "\"The number of particles in contact is more at the front of the intruder with an increase in v while on "
       "the backside there is a decrease\"",
       "per shape, Fig. 9's lowest against its highest v: the share of the contacts on |theta| < pi/2 rises (N itself "
       "falls with v, l. 139), the contacts on |theta| > pi/2 fall",
       "profiles (profile_theta.csv) at two velocities or more", profile_contacts, {}},
      {"profile_blunt_front", Family::profile, 246,
       "\"The shapes S1, S2 and S6, having a blunt face to the moving direction has higher drag for theta value, "
       "pi/3 to -pi/3\"",
       "S1, S2, S6 at each of Fig. 9's v: the drag per radian on |theta| < pi/3 above that on the rest",
       "profiles of S1, S2, S6", profile_blunt_front, {}, {"S1", "S2", "S6"}},
      {"profile_front_peak", Family::profile, 246,
       "\"The curved intruders S3 and S5 have a maximum drag force for theta=0. The shapes S4 and S7 which have a "
       "pointed edge to its direction of motion, experiences a higher drag at theta=0\"",
       "S3, S4, S5, S7 at each of Fig. 9's v: the angular bin of the largest drag touches theta = 0",
       "profiles of S3, S4, S5, S7", profile_front_peak, {}, {"S3", "S4", "S5", "S7"}},
      {"profile_s7_faces", Family::profile, 248,
       "\"the S7 experiences strong positive lift forces on its lower leading face -2pi/3<theta<0 and a weaker "
       "negative lift force on its upper leading face, 0<theta<2pi/3\"",
       "S7 at each of Fig. 9's v: the lift summed over -2pi/3 < theta < 0 positive, over 0 < theta < 2pi/3 "
       "negative and smaller in size",
       "profiles of S7", profile_s7_faces, {}, {"S7"}},
      {"profile_curved_lower", Family::profile, 248,
       "\"The curved intruders S3, S4 and S5 exhibit a higher positive lift force suggesting a larger number of "
       "particle contacts on their lower surface\"",
       "S3, S4, S5 at each of Fig. 9's v: more contacts on theta < 0 than on theta > 0", "profiles of S3, S4, S5",
       profile_curved_lower, {}, {"S3", "S4", "S5"}},
      {"profile_back_zero", Family::profile, 246, "\"Thus the force is almost zero for pi/2<|theta|<pi\"",
       "not testable as printed", "a scale for \"almost zero\", which the paper does not give", nullptr, {}},
      {"profile_blunt_lift", Family::profile, 248,
       "\"The shapes S1, S2 and S6 exhibit similar lift force profiles for |theta|<pi/4\"; \"S2 (rectangle) "
       "experiences high lift force for pi/4<theta<2pi/3\"; S6 \"experiences essentially zero lift on its trailing "
       "sides (|theta|>pi/3)\"",
       "not testable as printed", "a scale for \"similar\", \"high\" and \"essentially zero\", which the paper does not give",
       nullptr, {}},
      {"flow_detachment", Family::profile, 203,
       "\"At v/sqrt(dg)=8 flow detachment from the upper surface of the intruder is evident ... Beyond v/sqrt(dg)=12 "
       "... flow detachment from both the upper and lower surfaces of the intruder as shown in Fig. 6 (d) for "
       "v/sqrt(dg)=18\"; \"There are more particle contacts at the backside of the intruder at low velocities ... "
       "The empty wake created at high v\" (l. 246)",
       "not testable yet",
       "the area of the void behind the body and its extent above and below the centre line (issue 35's "
       "coarse-grained packing); the contacts at the back are tested by profile_contacts",
       nullptr, {}},
  };
}

}  // namespace dragdem::report

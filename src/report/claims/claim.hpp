#pragma once
// A claim of the paper as one unit: its sentence and tex line, how we test
// it, what a campaign needs for it, and the function that tests it. Each
// family (drag, contacts, lift, depth, profile) lists its claims in its own
// file (claims/<family>.cpp); claims() gathers them in the report's order,
// so adding a claim is one entry in one file. docs/analysis.md, "The
// claims", has every claim's sentence, line and test.
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "report/campaign_data.hpp"
#include "report/claims/relation.hpp"
#include "report/tables.hpp"

namespace dragdem::report {

// Steady points at the main depth by [mu][v][shape], and of the depth series
// by [(mu, v)][h nominal][shape].
using ShapeValues = std::map<std::string, Value>;
struct Index {
  std::map<double, std::map<double, ShapeValues>> drag, lift;
  std::map<std::pair<double, double>, std::map<double, ShapeValues>> ddrag, dlift;
  // The case directories behind each value, to see where two claims test the same runs.
  std::map<std::tuple<double, double, double, std::string>, std::vector<std::filesystem::path>> vdirs, ddirs;
};
Index build_index(const Campaign& c);

// What a claim is tested on.
struct ClaimInput {
  const Campaign& c;
  const Index& ix;
  const std::vector<FitRow>& fits;        // velocity-series fits over our ranges (Settings)
  const std::vector<FitRow>& fits_paper;  // the same over the paper's printed ranges (l. 184)
  const std::vector<DepthRow>& depth;
  const std::vector<Profile>& profiles;   // Fig. 9's profiles (profile_mu, profile_velocities)
};

enum class Family { drag, contacts, lift, depth, profile };
std::string to_string(Family f);

struct ClaimDef;
using Evaluate = void (*)(const ClaimDef&, const ClaimInput&, std::vector<Check>&);

struct ClaimDef {
  const char* id;
  Family family;
  int line;              // tex line of the sentence
  const char* sentence;  // the paper's words, quoted
  const char* tested;    // how it is tested here
  const char* needs;     // what a campaign must hold to test it (or, untestable: what must be measured)
  Evaluate evaluate;     // nullptr: not testable with what a campaign records yet
  // The frictions the sentence speaks of (the paper ran 0, 0.1 and 0.5): a
  // campaign without one of them can reproduce the claim only in part. Empty:
  // a figure's own friction (the profiles), not a range of them.
  std::vector<double> frictions = {0.0, 0.1, 0.5};
  // The shapes it speaks of: any of them in none of the claim's relations is
  // missing, as is a shape a check names but has no value for.
  std::vector<std::string> shapes = {"S1", "S2", "S3", "S4", "S5", "S6", "S7"};
};

// Every claim, in the report's order (drag, contacts, lift, depth, profile).
const std::vector<ClaimDef>& claims();
// The claim of `id`; throws for an unknown id.
const ClaimDef& claim(const std::string& id);

// The families' lists (claims/drag.cpp, contacts.cpp, lift.cpp, depth.cpp, profile.cpp).
std::vector<ClaimDef> drag_claims();
std::vector<ClaimDef> contact_claims();
std::vector<ClaimDef> lift_claims();
std::vector<ClaimDef> depth_claims();
std::vector<ClaimDef> profile_claims();

// Runs every claim's test on a campaign; the checks come grouped by claim, in
// claims()' order, with the Holm correction applied over each claim's relations.
std::vector<Check> evaluate_claims(const ClaimInput& in);

}  // namespace dragdem::report

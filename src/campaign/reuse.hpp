#pragma once
// Finished cases of other campaigns that are a campaign's own cases
// ([campaign] reuse = ["../finite-size/data/campaign.sqlite"]): the same
// resolved configuration key for key, but for the run's name and where the
// beds are cached, neither of which touches the physics. A sweep records such
// a case done from the other campaign's summary and files instead of running
// it again: the engine is deterministic, so the run would repeat it bit for
// bit. See docs/campaigns.md.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "campaign/campaign.hpp"
#include "campaign/records.hpp"

namespace dragdem::campaign {

struct Reusable {
  std::filesystem::path database;  // the other campaign's database
  std::filesystem::path dir;       // the finished case's directory in that campaign
  std::string summary;             // its summary.json text, as that database recorded it
  double started = 0, finished = 0;
};

// A case.toml reduced to what decides its physics: no comments or blank
// lines, no run.name, no bed.cache.
std::string physics_of(const std::string& case_toml);
// The physics of a case.toml file as this dragdem resolves it: a key added
// since that case ran comes in with its default, as it would for the case
// here. "" when it no longer loads (a key since removed): no case's.
std::string resolved_physics(const std::filesystem::path& case_toml);

// For each case of `cp`, the first finished identical case in the databases
// of cp.reuse, in their order; nullopt where there is none. Throws, naming
// the key, when a listed database does not exist or is the campaign's own.
std::vector<std::optional<Reusable>> find_reusable(const Campaign& cp);

// Records done each case that `found` has and `may_take` allows (a pending
// case, not one running or queued elsewhere): a copy of the other case's
// directory becomes its directory, its summary is recorded, and the event
// 'reused' names where it came from. A case whose files cannot be copied is
// left pending, to run.
struct Taken {
  std::vector<std::size_t> taken;  // case indices
  std::set<std::string> sources;   // the databases they came from
};
Taken take_reusable(Database& db, const Campaign& cp, const std::vector<std::optional<Reusable>>& found,
                    const std::map<std::string, Row>& rows, const std::function<bool(std::size_t)>& may_take);

// "[sweep] NAME: 3 cases taken from identical finished cases of DB", for a local sweep and --slurm alike.
std::string taken_message(const Campaign& cp, const Taken& t);

}  // namespace dragdem::campaign

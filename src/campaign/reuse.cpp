#include "campaign/reuse.hpp"

#include <cstdio>
#include <sstream>

#include "campaign/database.hpp"
#include "config/config.hpp"
#include "core/error.hpp"
#include "fmt/format.h"
#include "fmt/ranges.h"
#include "nlohmann/json.hpp"

namespace fs = std::filesystem;

namespace dragdem::campaign {

std::string physics_of(const std::string& case_toml) {
  std::istringstream in(case_toml);
  std::string out, section;
  for (std::string line; std::getline(in, line);) {
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    if (line[first] == '[') section = line.substr(first);
    const std::string key = line.substr(first, line.find_first_of(" =", first) - first);
    if ((section == "[run]" && key == "name") || (section == "[bed]" && key == "cache")) continue;
    out += line.substr(first) + '\n';
  }
  return out;
}

std::string resolved_physics(const fs::path& case_toml) {
  try {
    return physics_of(config::to_toml(config::load_config(case_toml)));
  } catch (const std::exception&) {
    return {};
  }
}

namespace {

void check_source(const Campaign& cp, const fs::path& file) {
  std::error_code ec;
  // Its own database first: before the first sweep it does not exist yet, and
  // "no such campaign database" would send the user looking for the wrong file.
  const bool own = fs::weakly_canonical(file, ec) == fs::weakly_canonical(cp.database(), ec) ||
                   fs::equivalent(file, cp.database(), ec);
  if (own)
    throw Error(fmt::format("{}: campaign.reuse: '{}' is this campaign's own database (campaign.output/campaign.sqlite); "
                            "list other campaigns' databases there",
                            cp.file.string(), file.string()));
  if (!fs::is_regular_file(file))
    throw Error(fmt::format("{}: campaign.reuse: '{}': no such campaign database (expected the campaign.sqlite of "
                            "a campaign whose finished cases this one may take)",
                            cp.file.string(), file.string()));
}

// The other case's directory copied to `dir` (through a temporary beside it);
// false, with a warning, when it cannot be.
bool copy_case(const fs::path& from, const fs::path& dir) {
  const fs::path tmp = dir.string() + ".reuse";
  std::error_code ec;
  fs::remove_all(tmp, ec);
  try {
    fs::create_directories(tmp.parent_path());
    fs::copy(from, tmp, fs::copy_options::recursive);
    fs::remove_all(dir);
    fs::rename(tmp, dir);
    return true;
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(tmp, ec);
    fmt::print(stderr, "[sweep] cannot copy {} to {} ({}); the case runs instead\n", from.string(), dir.string(),
               e.what());
    return false;
  }
}

}  // namespace

std::vector<std::optional<Reusable>> find_reusable(const Campaign& cp) {
  std::vector<std::optional<Reusable>> found(cp.cases.size());
  if (cp.reuse.empty()) return found;
  std::map<std::string, std::vector<std::size_t>> wanted;  // physics -> the cases that have it
  for (std::size_t i = 0; i < cp.cases.size(); ++i) wanted[physics_of(cp.cases[i].config_toml)].push_back(i);
  for (const auto& file : cp.reuse) {
    check_source(cp, file);
    Database db(file, false);
    if (!db.has_table("cases")) continue;
    auto st = db.prepare("SELECT dir, summary, started, finished FROM cases WHERE status = 'done' AND summary IS NOT "
                         "NULL ORDER BY id");
    while (st.step()) {
      const fs::path dir = file.parent_path() / st.text(0);
      if (!fs::is_regular_file(dir / "case.toml") || !fs::is_regular_file(dir / "summary.json")) continue;
      const auto it = wanted.find(resolved_physics(dir / "case.toml"));
      if (it == wanted.end()) continue;
      const Reusable r{file, dir, st.text(1), st.is_null(2) ? 0 : st.real(2), st.is_null(3) ? 0 : st.real(3)};
      for (std::size_t i : it->second)
        if (!found[i]) found[i] = r;
    }
  }
  return found;
}

Taken take_reusable(Database& db, const Campaign& cp, const std::vector<std::optional<Reusable>>& found,
                    const std::map<std::string, Row>& rows, const std::function<bool(std::size_t)>& may_take) {
  Taken t;
  for (std::size_t i = 0; i < cp.cases.size(); ++i) {
    const auto& r = found[i];
    if (!r || !may_take(i)) continue;
    nlohmann::json summary;
    try {
      summary = nlohmann::json::parse(r->summary);
    } catch (const nlohmann::json::exception&) {
      continue;  // not a summary that can be recorded: the case runs
    }
    const Case& c = cp.cases[i];
    if (!copy_case(r->dir, cp.output / c.dir)) continue;
    record_done(db, cp, c, rows.at(c.dir).id, r->summary, summary, r->started, r->finished, 0, "reused",
                fmt::format("from {} ({}): the same configuration but for run.name and bed.cache",
                            r->database.string(), r->dir.string()));
    t.taken.push_back(i);
    t.sources.insert(r->database.string());
  }
  return t;
}

std::string taken_message(const Campaign& cp, const Taken& t) {
  return fmt::format("[sweep] {}: {} case{} taken from identical finished cases of {}", cp.name, t.taken.size(),
                     t.taken.size() == 1 ? "" : "s", fmt::join(t.sources, ", "));
}

}  // namespace dragdem::campaign

#include "campaign/adopt.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <sstream>

#include "campaign/records.hpp"
#include "campaign/reuse.hpp"
#include "core/error.hpp"
#include "fmt/format.h"

namespace fs = std::filesystem;

namespace dragdem::campaign {
namespace {

// --rerun-unsteady took the case back from done: its old directory is to
// go, not to be taken again (a sweep killed before it removed it).
bool rerun_asked(Database& db, std::int64_t id) {
  auto st = db.prepare("SELECT event FROM events WHERE case_id = ? AND event IN ('done', 'adopted', 'reused', "
                       "'rerun') ORDER BY id DESC LIMIT 1");
  st.bind(1, id);
  return st.step() && st.text(0) == "rerun";
}

// "section.key = value" of each line of a physics_of() text.
std::vector<std::string> keyed_lines(const std::string& physics) {
  std::vector<std::string> out;
  std::istringstream in(physics);
  std::string section;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.front() == '[') section = line.substr(1, line.find(']') - 1);
    else out.push_back(section.empty() ? line : section + "." + line);
  }
  return out;
}

// The first line of `there` that `here` lacks, as the refusal names it.
std::string first_difference(const std::string& there, const std::string& here) {
  const auto a = keyed_lines(there), b = keyed_lines(here);
  for (const auto& l : a)
    if (std::find(b.begin(), b.end(), l) == b.end()) {
      const std::string key = l.substr(0, l.find(" ="));
      for (const auto& m : b)
        if (m.rfind(key + " =", 0) == 0) return fmt::format("{} there, {} in the campaign", l, m.substr(key.size() + 3));
      return fmt::format("{} there, not set in the campaign", l);
    }
  for (const auto& m : b)
    if (std::find(a.begin(), a.end(), m) == a.end()) return fmt::format("{} in the campaign, not set there", m);
  return "they differ";
}

// Throws unless the finished run in `dir` is case `c`'s.
void check_is_the_case(const Campaign& cp, const Case& c, const fs::path& dir) {
  const auto refuse = [&](const std::string& why) {
    return Error(fmt::format("{} holds a finished run (summary.json) that the database {} does not record as done, "
                             "and {}: refusing to run case {} over it. Move the directory elsewhere (or remove it), "
                             "then run the command again",
                             dir.string(), cp.database().string(), why, case_label(c)));
  };
  const fs::path toml = dir / "case.toml";
  if (!fs::is_regular_file(toml)) throw refuse("it has no case.toml to tell which case it ran");
  const std::string there = resolved_physics(toml), here = physics_of(c.config_toml);
  if (there.empty()) throw refuse(fmt::format("its {} does not load as a configuration", toml.string()));
  if (there != here) throw refuse(fmt::format("its case.toml is another case's ({})", first_difference(there, here)));
}

// When the run finished, as its summary's file says (Unix time).
double modified_time(const fs::path& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) return epoch_now();
  return static_cast<double>(st.st_mtim.tv_sec) + 1e-9 * static_cast<double>(st.st_mtim.tv_nsec);
}

}  // namespace

std::vector<std::size_t> adopt_finished_dirs(Database& db, const Campaign& cp) {
  const auto rows = read_rows(db);
  std::vector<std::size_t> adopted;
  for (std::size_t i = 0; i < cp.cases.size(); ++i) {
    const Case& c = cp.cases[i];
    const Row& row = rows.at(c.dir);
    if (case_status(row.status) == CaseStatus::Done) continue;
    const fs::path dir = cp.output / c.dir;
    const auto s = read_summary(dir);
    if (!s || rerun_asked(db, row.id)) continue;
    check_is_the_case(cp, c, dir);
    const double finished = modified_time(dir / "summary.json"), wall = numbers_of(s->second).wall;
    record_done(db, cp, c, row.id, s->first, s->second, finished - wall, finished, wall, "adopted",
                fmt::format("{:.3f} s; found finished in {} (its case.toml is this case's) but not recorded done in "
                            "the database (a sweep killed before it recorded it, or a database emptied or replaced)",
                            wall, dir.string()));
    adopted.push_back(i);
  }
  return adopted;
}

}  // namespace dragdem::campaign

#pragma once
// What a local sweep and a cluster's collect step both do to the campaign
// database: check that the campaign file still matches it, insert the cases
// it lacks, read a finished run's summary back, and record a case done (with
// its replica-combined results row) or failed, each in one transaction. Also
// whether an interrupted run's directory can be continued from its checkpoint.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "campaign/campaign.hpp"
#include "campaign/database.hpp"
#include "io/file_lock.hpp"
#include "nlohmann/json.hpp"

namespace dragdem::campaign {

// <output>/campaign.lock held (flock) for the life of the object: one
// process at a time writes a campaign's database. Throws Error if another holds it.
class CampaignLock {
 public:
  explicit CampaignLock(const std::filesystem::path& file);

 private:
  io::FileLock lock_;
};

// A case's state; the database holds it as text (its CHECK names the four).
enum class CaseStatus { Pending, Running, Done, Failed };
const char* to_string(CaseStatus s);
CaseStatus case_status(const std::string& text);  // throws on an unknown name

double epoch_now();  // Unix time, seconds

// The numbers of a run's summary that the cases table keeps.
struct SummaryNumbers {
  std::optional<double> F_D, F_D_err, F_L, F_L_err, N, N_err, torque, torque_err, depth;
  std::optional<std::int64_t> steady;
  double wall = 0;
};
SummaryNumbers numbers_of(const nlohmann::json& summary);

// A finished run directory's summary.json (text and parsed), or nothing if it
// is not a complete, successful run (`why` says what is wrong).
std::optional<std::pair<std::string, nlohmann::json>> read_summary(const std::filesystem::path& dir,
                                                                    std::string* why = nullptr);

struct Row {
  std::int64_t id = 0;
  std::string status, spec;  // status as the database writes it (messages quote it)
  std::int64_t attempts = 0, submitted = 0;  // starts, and Slurm submissions (events)
  std::string new_spec;  // set by check_compatible: observation keys changed before the case started
};

// The database's cases by directory ({} when there is no database or no
// cases table yet). Throws, naming the file and the first difference, when
// the campaign file's cases differ from the database's or lack some of them;
// but a case that never started (pending, no attempt, never submitted, no
// directory) may change its `fields.*` keys, which observe and change no
// bit of the run: its row gets new_spec, which insert_cases records.
std::map<std::string, Row> check_compatible(const Campaign& cp);

// Creates the schema if needed, writes meta from the campaign and inserts
// the cases the database lacks as pending (one transaction). Returns how
// many were added.
int insert_cases(Database& db, const Campaign& cp, const std::map<std::string, Row>& existing);

// The database's cases by directory.
std::map<std::string, Row> read_rows(Database& db);

void add_event(Database& db, std::optional<std::int64_t> case_id, const std::string& ev, const std::string& detail);

// --rerun-unsteady: a done case whose run found no steady state (steady = 0)
// goes back to pending, its summary kept in the events table, its results
// row recomputed without it. False (and nothing changed) for any other case.
bool requeue_unsteady_case(Database& db, const Campaign& cp, const Case& c, std::int64_t id);

// The case's row set to done with its summary, and its results row
// recomputed from every done replica, in one transaction; then the WAL is
// folded into the database file.
void record_done(Database& db, const Campaign& cp, const Case& c, std::int64_t id, const std::string& text,
                 const nlohmann::json& summary, double started, double finished, double wall, const std::string& ev,
                 const std::string& detail);
void record_failed(Database& db, std::int64_t id, const std::string& error, double finished, double wall);

// The case.toml a case is run from (a comment naming the case, then its configuration).
std::string case_toml(const Campaign& cp, const Case& c);

// An interrupted case whose run directory holds a checkpoint of this very
// case (its case.toml resolves to the case's configuration).
bool resumable(const Case& c, const std::filesystem::path& partial);

}  // namespace dragdem::campaign

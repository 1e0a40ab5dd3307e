#include "campaign/records.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <chrono>
#include <set>

#include "config/config.hpp"
#include "core/clock.hpp"
#include "core/error.hpp"
#include "fmt/format.h"
#include "io/atomic_file.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dragdem::campaign {

CampaignLock::CampaignLock(const fs::path& file)
    : lock_(file, io::FileLock::Mode::Try, [&] {
        return fmt::format("another `dragdem sweep` is running this campaign (it holds {}); wait for it, or stop "
                           "it and run the same command again",
                           file.string());
      }) {}

const char* to_string(CaseStatus s) {
  switch (s) {
    case CaseStatus::Pending: return "pending";
    case CaseStatus::Running: return "running";
    case CaseStatus::Done: return "done";
    case CaseStatus::Failed: return "failed";
  }
  return "?";
}

CaseStatus case_status(const std::string& text) {
  for (auto s : {CaseStatus::Pending, CaseStatus::Running, CaseStatus::Done, CaseStatus::Failed})
    if (text == to_string(s)) return s;
  throw Error(fmt::format("internal: case status '{}' in the database", text));
}

double epoch_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

SummaryNumbers numbers_of(const json& s) {
  SummaryNumbers n;
  auto est = [&](const char* key, std::optional<double>& mean, std::optional<double>& err) {
    if (!s.contains("means") || !s["means"].is_object() || !s["means"].contains(key)) return;
    const auto& e = s["means"][key];
    if (e.contains("mean") && e["mean"].is_number()) mean = e["mean"].get<double>();
    if (e.contains("stderr") && e["stderr"].is_number()) err = e["stderr"].get<double>();
  };
  est("F_D", n.F_D, n.F_D_err);
  est("F_L", n.F_L, n.F_L_err);
  est("N", n.N, n.N_err);
  est("torque", n.torque, n.torque_err);
  if (s.contains("depth") && s["depth"].is_number()) n.depth = s["depth"].get<double>();
  if (s.contains("steady_state") && s["steady_state"].is_object() && s["steady_state"].contains("reached"))
    n.steady = s["steady_state"]["reached"].get<bool>() ? 1 : 0;
  if (s.contains("wall_seconds") && s["wall_seconds"].is_number()) n.wall = s["wall_seconds"].get<double>();
  return n;
}

std::optional<std::pair<std::string, json>> read_summary(const fs::path& dir, std::string* why) {
  const fs::path f = dir / "summary.json";
  try {
    if (!fs::exists(f)) {
      if (why) *why = fmt::format("{} is missing", f.string());
      return std::nullopt;
    }
    std::string text = io::read_file(f);
    json j = json::parse(text);
    if (j.value("status", "") != "ok") {
      if (why) *why = fmt::format("{} has status \"{}\"", f.string(), j.value("status", ""));
      return std::nullopt;
    }
    return std::make_pair(std::move(text), std::move(j));
  } catch (const std::exception& e) {
    if (why) *why = fmt::format("cannot read {}: {}", f.string(), e.what());
    return std::nullopt;
  }
}

std::map<std::string, Row> read_rows(Database& db) {
  std::map<std::string, Row> rows;
  const bool events = db.has_table("events");
  auto st = db.prepare(std::string("SELECT id, dir, status, case_spec, attempts, ") +
                       (events ? "(SELECT count(*) FROM events WHERE case_id = cases.id AND event = 'submitted')"
                               : "0") +
                       " FROM cases");
  while (st.step()) rows[st.text(1)] = Row{st.integer(0), st.text(2), st.text(3), st.integer(4), st.integer(5), {}};
  return rows;
}

namespace {

// Only `fields.*` keys differ, and the case has never run nor been handed to Slurm.
bool may_respecify(const Row& row, const Case& c, const Campaign& cp) {
  if (row.status != to_string(CaseStatus::Pending) || row.attempts > 0 || row.submitted > 0 ||
      fs::exists(cp.output / c.dir))
    return false;
  const auto keys = spec_differing_keys(row.spec, c.spec);
  return std::all_of(keys.begin(), keys.end(), [](const std::string& k) { return k.rfind("fields.", 0) == 0; });
}

}  // namespace

// A resume may add cases (a new velocity, more replicas) but must not drop
// any, nor change what one runs.
std::map<std::string, Row> check_compatible(const Campaign& cp) {
  const fs::path file = cp.database();
  if (!fs::exists(file)) return {};
  Database db(file, false);
  if (!db.has_table("cases")) return {};  // created but never filled (killed at once): start afresh
  auto rows = read_rows(db);
  std::set<std::string> in_file;
  for (const auto& c : cp.cases) {
    in_file.insert(c.dir);
    auto it = rows.find(c.dir);
    if (it == rows.end() || it->second.spec == c.spec) continue;
    if (may_respecify(it->second, c, cp)) {
      it->second.new_spec = c.spec;
      continue;
    }
    throw Error(fmt::format(
        "{}: the campaign file no longer matches its database {}: case {} ({}) was set up differently: {}. Restore "
        "the campaign file, or give the changed campaign its own campaign.output",
        cp.file.string(), file.string(), case_label(c), it->second.status, spec_difference(it->second.spec, c.spec)));
  }
  std::vector<std::string> gone;
  for (const auto& [dir, row] : rows)
    if (!in_file.count(dir)) gone.push_back(fmt::format("{} ({})", dir, row.status));
  if (!gone.empty())
    throw Error(fmt::format("{}: the campaign file no longer matches its database {}: {} case{} of the database {} "
                            "not in the file, e.g. {}. Restore the campaign file (a resume may add cases, not remove "
                            "them), or give the changed campaign its own campaign.output",
                            cp.file.string(), file.string(), gone.size(), gone.size() == 1 ? "" : "s",
                            gone.size() == 1 ? "is" : "are", gone.front()));
  return rows;
}

int insert_cases(Database& db, const Campaign& cp, const std::map<std::string, Row>& existing) {
  int added = 0;
  db.transaction([&] {
    create_schema(db);
    // A value written only where it differs: a sweep of a finished campaign
    // (tools/reproduce on a committed one) leaves the database file as it was.
    auto meta = db.prepare(
        "INSERT INTO meta(key, value) VALUES(?, ?) ON CONFLICT(key) DO UPDATE SET value = excluded.value "
        "WHERE value IS NOT excluded.value");
    auto put = [&](const std::string& k, const std::string& v) {
      meta.reset();
      meta.bind(1, k).bind(2, v).run();
    };
    put("campaign_toml", cp.text);
    put("name", cp.name);
    put("analysis", analysis_json(cp.analysis));
    put("campaign_file", fs::absolute(cp.file).lexically_normal().string());
    put("replicas", std::to_string(cp.replicas));
    put("schema_version", "1");
    db.exec(fmt::format("INSERT OR IGNORE INTO meta(key, value) VALUES('created', '{}')", iso_utc_now()));
    auto ins = db.prepare(
        "INSERT INTO cases(series, shape, mu, velocity, depth, replica, status, dir, case_spec, bed_key, cost) "
        "VALUES(?, ?, ?, ?, ?, ?, 'pending', ?, ?, ?, ?)");
    auto respec = db.prepare("UPDATE cases SET case_spec = ? WHERE id = ?");
    for (const auto& c : cp.cases) {
      if (const auto it = existing.find(c.dir); it != existing.end()) {
        if (it->second.new_spec.empty()) continue;
        respec.reset();
        respec.bind(1, it->second.new_spec).bind(2, it->second.id).run();
        add_event(db, it->second.id, "respecified",
                  "fields keys changed before the case started: " + spec_difference(it->second.spec, c.spec));
        continue;
      }
      ins.reset();
      ins.bind(1, c.series).bind(2, c.shape).bind(3, c.mu).bind(4, c.velocity).bind(5, c.depth).bind(6, c.replica);
      ins.bind(7, c.dir).bind(8, c.spec).bind(9, c.bed_key).bind(10, c.cost).run();
      ++added;
    }
  });
  return added;
}

void add_event(Database& db, std::optional<std::int64_t> case_id, const std::string& ev, const std::string& detail) {
  auto st = db.prepare("INSERT INTO events(case_id, time, event, detail) VALUES(?, ?, ?, ?)");
  if (case_id) st.bind(1, *case_id);
  else st.bind_null(1);
  st.bind(2, epoch_now()).bind(3, ev).bind(4, detail).run();
}

namespace {

// The results row of a case: its done replicas combined.
void update_results(Database& db, const Campaign& cp, const Case& c) {
  auto st = db.prepare(
      "SELECT F_D, F_D_err, F_L, F_L_err, N, N_err, torque, torque_err, depth_achieved, steady FROM cases "
      "WHERE series = ? AND shape = ? AND mu = ? AND velocity = ? AND depth = ? AND status = 'done'");
  st.bind(1, c.series).bind(2, c.shape).bind(3, c.mu).bind(4, c.velocity).bind(5, c.depth);
  std::vector<double> m[4], e[4];
  double depth = 0;
  int n = 0, ndepth = 0;
  std::optional<std::int64_t> steady;
  while (st.step()) {
    ++n;
    for (int k = 0; k < 4; ++k)
      if (!st.is_null(2 * k)) {
        m[k].push_back(st.real(2 * k));
        e[k].push_back(st.is_null(2 * k + 1) ? 0.0 : st.real(2 * k + 1));
      }
    if (!st.is_null(8)) {
      depth += st.real(8);
      ++ndepth;
    }
    if (!st.is_null(9)) steady = steady ? std::min(*steady, st.integer(9)) : st.integer(9);
  }
  auto ins = db.prepare(
      "INSERT OR REPLACE INTO results(series, shape, mu, velocity, depth, replicas, replicas_done, F_D, F_D_err, F_L, "
      "F_L_err, N, N_err, torque, torque_err, depth_achieved, steady) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
      "?, ?, ?, ?)");
  ins.bind(1, c.series).bind(2, c.shape).bind(3, c.mu).bind(4, c.velocity).bind(5, c.depth);
  ins.bind(6, cp.replicas).bind(7, n);
  for (int k = 0; k < 4; ++k) {
    if (m[k].empty()) {
      ins.bind_null(8 + 2 * k).bind_null(9 + 2 * k);
    } else {
      const auto cb = combine_replicas(m[k], e[k]);
      ins.bind(8 + 2 * k, cb.mean).bind(9 + 2 * k, cb.err);
    }
  }
  if (ndepth) ins.bind(16, depth / ndepth);
  else ins.bind_null(16);
  if (steady) ins.bind(17, *steady);
  else ins.bind_null(17);
  ins.run();
}

}  // namespace

void record_done(Database& db, const Campaign& cp, const Case& c, std::int64_t id, const std::string& text,
                 const json& summary, double started, double finished, double wall, const std::string& ev,
                 const std::string& detail) {
  const auto n = numbers_of(summary);
  db.transaction([&] {
    auto st = db.prepare(
        "UPDATE cases SET status = 'done', error = NULL, started = ?, finished = ?, wall_seconds = ?, summary = ?, "
        "F_D = ?, F_D_err = ?, F_L = ?, F_L_err = ?, N = ?, N_err = ?, torque = ?, torque_err = ?, "
        "depth_achieved = ?, steady = ? WHERE id = ?");
    st.bind(1, started).bind(2, finished).bind(3, wall).bind(4, text);
    st.bind(5, n.F_D).bind(6, n.F_D_err).bind(7, n.F_L).bind(8, n.F_L_err).bind(9, n.N).bind(10, n.N_err);
    st.bind(11, n.torque).bind(12, n.torque_err).bind(13, n.depth);
    if (n.steady) st.bind(14, *n.steady);
    else st.bind_null(14);
    st.bind(15, id).run();
    add_event(db, id, ev, detail);
    update_results(db, cp, c);
  });
  // Fold the write-ahead log into the database file at once, so that the
  // file alone (committed, copied) holds every finished case.
  db.exec("PRAGMA wal_checkpoint(PASSIVE)");
}

bool requeue_unsteady_case(Database& db, const Campaign& cp, const Case& c, std::int64_t id) {
  bool requeued = false;
  db.transaction([&] {
    auto st = db.prepare("SELECT summary FROM cases WHERE id = ? AND status = 'done' AND steady = 0");
    st.bind(1, id);
    if (!st.step()) return;
    const std::string old = st.is_null(0) ? std::string() : st.text(0);
    db.prepare(
          "UPDATE cases SET status = 'pending', started = NULL, finished = NULL, wall_seconds = NULL, summary = NULL, "
          "F_D = NULL, F_D_err = NULL, F_L = NULL, F_L_err = NULL, N = NULL, N_err = NULL, torque = NULL, "
          "torque_err = NULL, depth_achieved = NULL, steady = NULL WHERE id = ?")
        .bind(1, id)
        .run();
    add_event(db, id, "rerun", "--rerun-unsteady: done without a steady state; its summary was: " + old);
    update_results(db, cp, c);
    requeued = true;
  });
  return requeued;
}

void record_failed(Database& db, std::int64_t id, const std::string& error, double finished, double wall) {
  db.transaction([&] {
    db.prepare("UPDATE cases SET status = 'failed', error = ?, finished = ?, wall_seconds = ? WHERE id = ?")
        .bind(1, error)
        .bind(2, finished)
        .bind(3, wall)
        .bind(4, id)
        .run();
    add_event(db, id, "failed", error.substr(0, 500));
  });
}

std::string case_toml(const Campaign& cp, const Case& c) {
  return fmt::format("# case {} of campaign {} ({}), written by dragdem sweep\n{}", case_label(c), cp.name,
                     cp.file.string(), c.config_toml);
}

bool resumable(const Case& c, const fs::path& partial) {
  std::error_code ec;
  if (!fs::exists(partial / "checkpoint.ckpt", ec) || !fs::exists(partial / "case.toml", ec)) return false;
  // The same case, read by this binary: a key added since fills in its
  // default, so a newer dragdem still continues an older one's run.
  try {
    const auto parsed = config::parse_config(io::read_file(partial / "case.toml"), (partial / "case.toml").string());
    return config::to_toml(parsed) == c.config_toml;
  } catch (const Error&) {
    return false;
  }
}

}  // namespace dragdem::campaign

#include "campaign/database.hpp"

#include <sqlite3.h>

#include "core/error.hpp"
#include "fmt/format.h"

namespace dragdem::campaign {

Statement::Statement(sqlite3* db, const std::string& sql, std::string where) : db_(db), where_(std::move(where)) {
  const int rc = sqlite3_prepare_v2(db_, sql.c_str(), static_cast<int>(sql.size()), &st_, nullptr);
  if (rc != SQLITE_OK)
    throw Error(fmt::format("{}: cannot prepare '{}': {}", where_, sql, sqlite3_errmsg(db_)));
}

Statement::~Statement() { sqlite3_finalize(st_); }

void Statement::check(int rc, const char* what) const {
  if (rc != SQLITE_OK) throw Error(fmt::format("{}: {}: {}", where_, what, sqlite3_errmsg(db_)));
}

Statement& Statement::bind(int i, double v) {
  check(sqlite3_bind_double(st_, i, v), "bind");
  return *this;
}
Statement& Statement::bind(int i, std::int64_t v) {
  check(sqlite3_bind_int64(st_, i, v), "bind");
  return *this;
}
Statement& Statement::bind(int i, const std::string& v) {
  check(sqlite3_bind_text(st_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT), "bind");
  return *this;
}
Statement& Statement::bind(int i, std::optional<double> v) { return v ? bind(i, *v) : bind_null(i); }
Statement& Statement::bind_null(int i) {
  check(sqlite3_bind_null(st_, i), "bind");
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(st_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  throw Error(fmt::format("{}: {}", where_, sqlite3_errmsg(db_)));
}

void Statement::run() {
  while (step()) {
  }
}

void Statement::reset() {
  sqlite3_reset(st_);
  sqlite3_clear_bindings(st_);
}

bool Statement::is_null(int col) const { return sqlite3_column_type(st_, col) == SQLITE_NULL; }
double Statement::real(int col) const { return sqlite3_column_double(st_, col); }
std::int64_t Statement::integer(int col) const { return sqlite3_column_int64(st_, col); }
std::string Statement::text(int col) const {
  const auto* p = sqlite3_column_text(st_, col);
  return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(st_, col)))
           : std::string{};
}

Database::Database(const std::filesystem::path& file, bool create) : file_(file) {
  const int flags = SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0) | SQLITE_OPEN_FULLMUTEX;
  const int rc = sqlite3_open_v2(file.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error(fmt::format("cannot open the campaign database '{}': {}", file.string(), msg));
  }
  sqlite3_busy_timeout(db_, 30000);
  try {
    exec("PRAGMA journal_mode = WAL");
    exec("PRAGMA synchronous = NORMAL");
    exec("PRAGMA foreign_keys = ON");
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

Database::~Database() { sqlite3_close(db_); }

void Database::exec(const std::string& sql) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    const std::string msg = err ? err : sqlite3_errmsg(db_);
    sqlite3_free(err);
    throw Error(fmt::format("campaign database '{}': {}", file_.string(), msg));
  }
}

Statement Database::prepare(const std::string& sql) {
  return Statement(db_, sql, fmt::format("campaign database '{}'", file_.string()));
}

std::int64_t Database::scalar(const std::string& sql, std::int64_t fallback) {
  auto st = prepare(sql);
  return st.step() && !st.is_null(0) ? st.integer(0) : fallback;
}

bool Database::has_table(const std::string& name) {
  auto st = prepare("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = ?");
  st.bind(1, name);
  return st.step() && st.integer(0) > 0;
}

void create_schema(Database& db) {
  // The tables `dragdem analyze` and `dragdem plot` read: meta and cases
  // (keep these columns). case_spec, bed_key and cost, the events log and
  // the replica means are the sweep's own.
  db.exec(R"sql(
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT);
CREATE TABLE IF NOT EXISTS cases(id INTEGER PRIMARY KEY, series TEXT NOT NULL, shape TEXT NOT NULL, mu REAL NOT NULL,
  velocity REAL NOT NULL, depth REAL NOT NULL, replica INTEGER NOT NULL,
  status TEXT NOT NULL CHECK(status IN ('pending','running','done','failed')), dir TEXT NOT NULL,
  attempts INTEGER NOT NULL DEFAULT 0, error TEXT,
  started REAL, finished REAL, wall_seconds REAL, summary TEXT,
  F_D REAL, F_D_err REAL, F_L REAL, F_L_err REAL, N REAL, N_err REAL, depth_achieved REAL, steady INTEGER,
  torque REAL, torque_err REAL, case_spec TEXT, bed_key TEXT, cost REAL,
  UNIQUE(series, shape, mu, velocity, depth, replica));
CREATE TABLE IF NOT EXISTS events(id INTEGER PRIMARY KEY, case_id INTEGER REFERENCES cases(id), time REAL NOT NULL,
  event TEXT NOT NULL, detail TEXT);
CREATE TABLE IF NOT EXISTS results(series TEXT NOT NULL, shape TEXT NOT NULL, mu REAL NOT NULL, velocity REAL NOT NULL,
  depth REAL NOT NULL, replicas INTEGER NOT NULL, replicas_done INTEGER NOT NULL,
  F_D REAL, F_D_err REAL, F_L REAL, F_L_err REAL, N REAL, N_err REAL, torque REAL, torque_err REAL,
  depth_achieved REAL, steady INTEGER,
  PRIMARY KEY(series, shape, mu, velocity, depth));
CREATE INDEX IF NOT EXISTS cases_status ON cases(status);
)sql");
}

}  // namespace dragdem::campaign

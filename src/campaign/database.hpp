#pragma once
// A thin, checked wrapper of SQLite for the campaign database: every failing
// call throws dragdem::Error naming the database file and SQLite's message.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

struct sqlite3;
struct sqlite3_stmt;

namespace dragdem::campaign {

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, std::string where);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Parameters are 1-based, as in SQLite.
  Statement& bind(int i, double v);
  Statement& bind(int i, std::int64_t v);
  Statement& bind(int i, int v) { return bind(i, static_cast<std::int64_t>(v)); }
  Statement& bind(int i, const std::string& v);
  Statement& bind(int i, const char* v) { return bind(i, std::string(v)); }
  Statement& bind(int i, std::optional<double> v);
  Statement& bind_null(int i);

  bool step();  // true: a row is ready
  void run();   // steps to the end
  void reset();

  bool is_null(int col) const;
  double real(int col) const;
  std::int64_t integer(int col) const;
  std::string text(int col) const;

 private:
  void check(int rc, const char* what) const;
  sqlite3* db_;
  sqlite3_stmt* st_ = nullptr;
  std::string where_;
};

class Database {
 public:
  // Opens (creating when `create`) the file; WAL journal, a busy timeout.
  Database(const std::filesystem::path& file, bool create);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  void exec(const std::string& sql);
  Statement prepare(const std::string& sql);
  // One integer from a query (e.g. a count); `fallback` when there is no row.
  std::int64_t scalar(const std::string& sql, std::int64_t fallback = 0);
  bool has_table(const std::string& name);

  // Runs f inside BEGIN IMMEDIATE .. COMMIT (ROLLBACK if it throws).
  template <class F>
  void transaction(F&& f) {
    exec("BEGIN IMMEDIATE");
    try {
      f();
    } catch (...) {
      try {
        exec("ROLLBACK");
      } catch (...) {
      }
      throw;
    }
    exec("COMMIT");
  }

  const std::filesystem::path& file() const { return file_; }

 private:
  sqlite3* db_ = nullptr;
  std::filesystem::path file_;
};

// The schema of a campaign database (docs/campaigns.md), created if absent.
void create_schema(Database& db);

}  // namespace dragdem::campaign

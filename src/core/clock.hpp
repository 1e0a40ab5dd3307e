#pragma once
// Wall-clock time as written into databases and reports.
#include <ctime>
#include <string>

namespace dragdem {

// The current time in UTC, ISO 8601 to the second ("2026-12-12T16:19:20Z").
inline std::string iso_utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace dragdem

#pragma once
// Small text helpers the tests share: a shell-quoted argument, a whole file
// read into a string ("" when it cannot be read) and one written from one.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace dragdem::testing {

inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Writes `bytes` to `p`, replacing it; false when it could not.
inline bool spit(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out << bytes;
  return out.good();
}

}  // namespace dragdem::testing

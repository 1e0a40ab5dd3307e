#include "config/cli_numbers.hpp"

#include <charconv>
#include <cmath>
#include <type_traits>
#include <vector>

#include "core/error.hpp"
#include "fmt/format.h"

namespace dragdem::config {
namespace {

// The text as a message shows it: quoted, control characters escaped, cut short.
std::string shown(std::string_view text) {
  return fmt::format("{:?}", std::string(text.substr(0, 40)) + (text.size() > 40 ? "..." : ""));
}

// Splits at `sep`; every part may be empty.
std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  for (std::size_t from = 0;;) {
    const auto at = s.find(sep, from);
    out.push_back(s.substr(from, at == std::string_view::npos ? std::string_view::npos : at - from));
    if (at == std::string_view::npos) return out;
    from = at + 1;
  }
}

// Digits only; a field longer than 12 digits is clamped (it is over any limit anyway).
bool field(std::string_view s, std::int64_t& v) {
  if (s.empty() || s.size() > 100) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  if (s.size() > 12) {
    v = 1'000'000'000'000;
    return true;
  }
  return std::from_chars(s.data(), s.data() + s.size(), v).ec == std::errc{};
}

// At most one sign: "+-2" is no number (from_chars would read "-2" after the '+').
bool signed_once(std::string_view text) {
  if (text.empty()) return false;
  if (text.front() != '+') return true;
  return text.size() > 1 && text[1] != '+' && text[1] != '-';
}

}  // namespace

namespace {

// The whole text as a T in [lo, hi] (a finite one, for doubles); `kind` names what was expected.
template <class T>
T parse_option(std::string_view text, const std::string& option, T lo, T hi, const char* kind) {
  T v{};
  std::string_view t = text;
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  const bool whole = signed_once(text) && end == t.data() + t.size();
  if (!whole || (ec != std::errc{} && ec != std::errc::result_out_of_range))
    throw Error(fmt::format("{} {}: expected {} in [{}, {}]", option, shown(text), kind, lo, hi));
  bool finite = true;
  if constexpr (std::is_floating_point_v<T>) finite = std::isfinite(v);
  if (ec == std::errc::result_out_of_range || !finite || v < lo || v > hi)
    throw Error(fmt::format("{} {}: out of range: expected {} in [{}, {}]", option, shown(text), kind, lo, hi));
  return v;
}

}  // namespace

double parse_number_option(std::string_view text, const std::string& option, double lo, double hi) {
  return parse_option<double>(text, option, lo, hi, "a number");
}

std::int64_t parse_integer_option(std::string_view text, const std::string& option, std::int64_t lo, std::int64_t hi) {
  return parse_option<std::int64_t>(text, option, lo, hi, "an integer");
}

std::int64_t parse_duration_option(std::string_view text, const std::string& option) {
  const auto bad = [&] {
    return Error(fmt::format("{} {}: not a Slurm time (minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS)",
                             option, shown(text)));
  };
  const auto dash = split(text, '-');
  if (dash.size() > 2) throw bad();
  const bool with_days = dash.size() == 2;
  std::int64_t days = 0;
  if (with_days && !field(dash[0], days)) throw bad();
  const auto parts = split(dash.back(), ':');
  if (parts.size() > 3) throw bad();
  std::int64_t f[3] = {0, 0, 0};
  for (std::size_t k = 0; k < parts.size(); ++k)
    if (!field(parts[k], f[k])) throw bad();
  // Each field is at most 10^12 (clamped), so no sum below overflows.
  std::int64_t s = 0;
  if (with_days)  // D-H[:M[:S]]
    s = days * 86400 + f[0] * 3600 + f[1] * 60 + f[2];
  else if (parts.size() == 3)  // H:M:S
    s = f[0] * 3600 + f[1] * 60 + f[2];
  else  // M or M:S
    s = f[0] * 60 + f[1];
  if (days > 1'000'000 || s <= 0 || s > kMaxDurationSeconds)
    throw Error(fmt::format("{} {}: must be more than 0 and at most a year", option, shown(text)));
  return s;
}

}  // namespace dragdem::config

#pragma once
// The numbers and durations given on the command line, parsed strictly
// (issue 34, defect 16): the whole text is the number, it is finite and in
// range, and anything else is a dragdem::Error that names the option and
// says what was expected; never a wrapped value or a bare "stol". Fuzzed by
// fuzz/fuzz_cli_numbers.cpp.
#include <cstdint>
#include <string>
#include <string_view>

namespace dragdem::config {

// A finite number in [lo, hi].
double parse_number_option(std::string_view text, const std::string& option, double lo, double hi);
// A whole number in [lo, hi] (no fraction, no exponent).
std::int64_t parse_integer_option(std::string_view text, const std::string& option, std::int64_t lo, std::int64_t hi);

inline constexpr std::int64_t kMaxDurationSeconds = 365LL * 86400;
// Slurm's time formats ("M", "M:S", "H:M:S", "D-H", "D-H:M", "D-H:M:S") in
// seconds, more than 0 and at most a year.
std::int64_t parse_duration_option(std::string_view text, const std::string& option);

}  // namespace dragdem::config

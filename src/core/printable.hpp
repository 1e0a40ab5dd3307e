#pragma once
// Text from files (a dump's line, a result file's error, a log's tail) made
// safe to show on a terminal: a control character (an ANSI escape, a
// carriage return, a bell) or a byte that is not UTF-8 is written as \xNN,
// so that a message quoting a damaged or hostile file neither garbles the
// terminal nor hides what the file holds. Newlines and tabs stay, and so
// does valid UTF-8 ("±", "ζ").
#include <cstddef>
#include <string>
#include <string_view>

namespace dragdem {

// `text` escaped as above; longer than `max_bytes`, it is cut there (at a
// whole character) and ends in "...".
std::string printable(std::string_view text, std::size_t max_bytes = std::string_view::npos);

}  // namespace dragdem

#pragma once
// The commands that draw with matplotlib (dragdem plot, dragdem fields) run a
// script of tools/ with the first Python that has matplotlib and NumPy.
#include <filesystem>
#include <string>

namespace dragdem::report {

// 's' quoted for /bin/sh.
std::string shell_quote(const std::string& s);

// Runs `cmd` with /bin/sh; its exit status (128 + signal when killed, -1 when it could not start).
int run_shell(const std::string& cmd);

// The first interpreter that imports matplotlib and numpy: $DRAGDEM_PYTHON if
// set, else python3 on PATH, else /usr/bin/python3 (Debian's python3-matplotlib
// lives there even when another python3 comes first on PATH). Throws Error
// naming `command` and what was tried.
std::string find_python(const std::string& command);

// tools/<relative> in the source tree the program was built from; throws Error
// naming `command` when it is missing.
std::filesystem::path find_tool(const std::string& command, const std::filesystem::path& relative);

}  // namespace dragdem::report

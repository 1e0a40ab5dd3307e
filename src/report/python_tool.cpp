#include "report/python_tool.hpp"

#include <sys/wait.h>

#include <cstdlib>
#include <vector>

#include "core/error.hpp"
#include "fmt/format.h"
#include "fmt/ranges.h"

namespace dragdem::report {

namespace fs = std::filesystem;

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char ch : s) {
    if (ch == '\'')
      q += "'\\''";
    else
      q += ch;
  }
  return q + "'";
}

int run_shell(const std::string& cmd) {
  const int st = std::system(cmd.c_str());
  if (st == -1) return -1;
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  return 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
}

std::string find_python(const std::string& command) {
  std::vector<std::string> tried;
  std::vector<std::string> cands;
  if (const char* e = std::getenv("DRAGDEM_PYTHON"); e && *e)
    cands.push_back(e);
  else
    cands = {"python3", "/usr/bin/python3"};
  for (const auto& py : cands) {
    const int rc = run_shell(shell_quote(py) + " -c 'import matplotlib, numpy' >/dev/null 2>&1");
    if (rc == 0) return py;
    const int have = run_shell(shell_quote(py) + " -c 'pass' >/dev/null 2>&1");
    tried.push_back(fmt::format("{} ({})", py, have == 0 ? "no matplotlib/numpy" : "not found"));
  }
  throw Error(fmt::format("{} needs Python 3 with matplotlib and numpy; tried {}. Install them (Debian: "
                          "apt-get install python3-matplotlib) or set DRAGDEM_PYTHON to an interpreter that has them.",
                          command, fmt::join(tried, ", ")));
}

fs::path find_tool(const std::string& command, const fs::path& relative) {
  const fs::path p = fs::path(DRAGDEM_TOOLS_DIR) / relative;
  if (!fs::exists(p))
    throw Error(fmt::format("{}: the script {} is missing (it is looked up in the source tree the program was built "
                            "from)",
                            command, p.string()));
  return p;
}

}  // namespace dragdem::report

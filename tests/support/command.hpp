#pragma once
// Running the dragdem executable (or any shell command) from a test: the exit
// code, whether it crashed or timed out, and its stdout and stderr together.
// The command-line, snapshot, campaign and property tests all go through it.
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "text.hpp"

namespace dragdem::testing {

struct CommandResult {
  int code = -1;         // exit status, or 128 + signal
  bool crashed = false;  // killed by a signal, timed out, or could not start
  std::string output;    // stdout and stderr together
};

inline std::ostream& operator<<(std::ostream& os, const CommandResult& r) {
  return os << "exit " << r.code << (r.crashed ? " (crashed or timed out)" : "") << ", output:\n" << r.output;
}

// What std::system's status means; `timeout` exits 124 (and 128 + signal
// when it had to kill), so codes from 124 on count as crashes.
inline CommandResult decode_status(int status) {
  CommandResult r;
  if (status == -1) {
    r.crashed = true;
  } else if (WIFSIGNALED(status)) {
    r.crashed = true;
    r.code = 128 + WTERMSIG(status);
  } else {
    r.code = WEXITSTATUS(status);
    r.crashed = r.code >= 124;
  }
  return r;
}

// Runs `exe args...` in `cwd` under `timeout -k 5 timeout_s`, with stdin from
// /dev/null and the output in `log` (outside `cwd`, where litter is checked).
inline CommandResult run_in(const std::filesystem::path& cwd, const std::string& exe,
                            const std::vector<std::string>& args, const std::filesystem::path& log,
                            int timeout_s = 300) {
  std::string cmd = "cd " + quote(cwd.string()) + " && exec timeout -k 5 " + std::to_string(timeout_s) + " " +
                    quote(exe);
  for (const auto& a : args) cmd.append(1, ' ').append(quote(a));
  cmd += " >" + quote(log.string()) + " 2>&1 </dev/null";
  CommandResult r = decode_status(std::system(cmd.c_str()));
  r.output = slurp(log);
  return r;
}

// Runs a shell command line through popen, stdout and stderr together.
inline CommandResult shell(const std::string& cmd) {
  CommandResult r;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) {
    r.crashed = true;
    return r;
  }
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const std::string output = std::move(r.output);
  r = decode_status(::pclose(p));
  r.output = output;
  return r;
}

}  // namespace dragdem::testing

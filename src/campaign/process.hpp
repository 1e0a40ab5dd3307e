#pragma once
// Child processes of a sweep: `dragdem run` / `dragdem prepare` started with
// fork/exec, their output in a log file, reaped without blocking.
#include <sys/types.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace dragdem::campaign {

// Starts `program args...` with stdin from /dev/null and stdout and stderr
// appended to `log` (created). The child stays in the caller's process group
// (a Ctrl-C in the terminal reaches it too) and is killed by the kernel if
// the caller dies (PR_SET_PDEATHSIG), so a sweep killed with kill -9 leaves
// no case running behind it. Throws dragdem::Error if fork fails; an exec
// failure shows as exit status 127 with the reason in the log.
pid_t spawn(const std::filesystem::path& program, const std::vector<std::string>& args,
            const std::filesystem::path& log);

struct ExitStatus {
  bool exited = false;  // exited normally with `code`
  int code = 0;
  int signal = 0;       // else killed by this signal
  std::string describe() const;  // "exit code 2", "killed by signal 9 (Killed)"
};

// The child's status if it has ended (reaped), nothing if it still runs.
std::optional<ExitStatus> poll_child(pid_t pid);

// The last `lines` lines of a text file (at most `max_bytes` of its end).
std::string tail_of(const std::filesystem::path& file, int lines = 15, std::size_t max_bytes = 4000);

}  // namespace dragdem::campaign

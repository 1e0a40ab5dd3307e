#include "io/file_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.hpp"
#include "fmt/format.h"

namespace dragdem::io {

FileLock::FileLock(const std::filesystem::path& file, Mode mode, const std::function<std::string()>& busy,
                   const std::function<void()>& waiting) {
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0666);
  if (fd_ < 0) throw Error(fmt::format("cannot open the lock file '{}': {}", file.string(), std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    if (mode == Mode::Try) {
      ::close(fd_);
      throw Error(busy());
    }
    if (waiting) waiting();
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd_);
      throw Error(fmt::format("cannot lock '{}': {}", file.string(), std::strerror(err)));
    }
  }
  const std::string pid = fmt::format("{}\n", ::getpid());
  if (::ftruncate(fd_, 0) == 0) {
    [[maybe_unused]] auto w = ::write(fd_, pid.data(), pid.size());
  }
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);
}

bool lock_held(const std::filesystem::path& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return false;
  const bool held = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
  ::close(fd);
  return held;
}

}  // namespace dragdem::io

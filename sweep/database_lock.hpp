#pragma once
// One writer per database at a time across processes (a sweep, or a merge into it): an
// exclusive flock on FILE.lock (run_directory.hpp), which records the holder's pid. The kernel
// releases it when the process dies, so a killed sweep never leaves a stale lock.
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <fmt/format.h>

namespace shearfarm {

class DatabaseLock {
 public:
  explicit DatabaseLock(const std::filesystem::path& file) {
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error(fmt::format("cannot open {}: {}", file.string(), std::strerror(errno)));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      char pid[32] = {};
      (void)!::pread(fd_, pid, sizeof pid - 1, 0);
      ::close(fd_);
      throw std::runtime_error(fmt::format("another sweep or merge (pid {}) is writing to this database; lock file {}",
                                           pid[0] ? pid : "unknown", file.string()));
    }
    const std::string me = std::to_string(::getpid());
    (void)!::ftruncate(fd_, 0);
    (void)!::pwrite(fd_, me.data(), me.size(), 0);
  }
  ~DatabaseLock() { ::close(fd_); }
  DatabaseLock(const DatabaseLock&) = delete;
  DatabaseLock& operator=(const DatabaseLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace shearfarm

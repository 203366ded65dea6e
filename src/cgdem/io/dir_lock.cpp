#include "cgdem/io/dir_lock.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <string>

#include "cgdem/core/error.hpp"

namespace cgdem {

DirectoryLock::DirectoryLock(const std::filesystem::path& dir, std::string_view what, Mode mode,
                             const char* name) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  const std::filesystem::path file = dir / name;
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw OutputError("cannot create " + file.string());
  const int op = mode == Mode::shared      ? LOCK_SH | LOCK_NB
                 : mode == Mode::exclusive ? LOCK_EX | LOCK_NB
                                           : LOCK_EX;
  int rc = 0;
  while ((rc = ::flock(fd_, op)) != 0 && errno == EINTR) {
  }
  if (rc != 0) {
    char buf[128] = {};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    ::close(fd_);
    fd_ = -1;
    std::string holder = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "another process";
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
    throw InputError(fmt::format("{} is in use by {}: one cgdem writes to a directory at a time",
                                 dir.string(), holder));
  }
  const std::string me = fmt::format("cgdem {} (process {})\n", what, ::getpid());
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, me.data(), me.size(), 0) < 0) {
    // The lock holds without the note; only the message of a second writer suffers.
  }
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

}  // namespace cgdem

#pragma once
/// \file dir_lock.hpp
/// One writer per output directory: an advisory lock (flock) on DIR/cgdem.lock
/// held for the life of the object. The kernel drops it when the holder
/// dies, so a stale lock of a killed process is taken over without a
/// clean-up step; the file records the holder's process id for the message.

#include <filesystem>
#include <string_view>

namespace cgdem {

class DirectoryLock {
 public:
  static constexpr const char* kFileName = "cgdem.lock";

  /// How the lock is taken: alone, shared with other `shared` holders (the
  /// shards of one sweep), or alone after waiting for the holder (a short
  /// critical section such as writing a sweep's own files).
  enum class Mode { exclusive, shared, exclusive_wait };

  /// Creates `dir` if needed and locks it; throws InputError naming the
  /// directory and the process id of the holder if another process has it.
  /// `what` says what holds it ("run", "pack"); `file` is the lock file in dir.
  DirectoryLock(const std::filesystem::path& dir, std::string_view what,
                Mode mode = Mode::exclusive, const char* file = kFileName);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace cgdem

#pragma once
/// \file append_log.hpp
/// An append-only text log (series.csv, breaks.csv): rows are appended and
/// flushed, and its length in bytes is what a checkpoint records, so that a
/// resumed run cuts it back to that length and continues it exactly.

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

namespace cgdem {

class AppendLog {
 public:
  AppendLog() = default;
  AppendLog(const AppendLog&) = delete;
  AppendLog& operator=(const AppendLog&) = delete;
  ~AppendLog();

  /// Creates `path` anew with `header` as its first bytes.
  void create(const std::filesystem::path& path, std::string_view header);
  /// Opens an existing log and cuts it back to `length` bytes (from a checkpoint).
  void reopen(const std::filesystem::path& path, std::uint64_t length);
  /// Appends text (buffered).
  void append(std::string_view text);
  /// Writes the buffer to disk.
  void flush();
  /// Bytes written so far (after flush, the length on disk).
  [[nodiscard]] std::uint64_t length() const noexcept { return length_; }

 private:
  std::FILE* file_ = nullptr;
  std::filesystem::path path_;
  std::uint64_t length_ = 0;
};

}  // namespace cgdem

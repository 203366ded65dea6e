#include "cgdem/io/append_log.hpp"

#include <unistd.h>

#include "cgdem/core/error.hpp"

namespace cgdem {

AppendLog::~AppendLog() {
  if (file_) std::fclose(file_);
}

void AppendLog::create(const std::filesystem::path& path, std::string_view header) {
  if (file_) std::fclose(file_);
  path_ = path;
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw OutputError("cannot write " + path.string());
  length_ = 0;
  append(header);
  flush();
}

void AppendLog::reopen(const std::filesystem::path& path, std::uint64_t length) {
  if (file_) std::fclose(file_);
  path_ = path;
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size < length) {
    throw InputError(path.string() + " is shorter than its checkpoint says: cannot resume");
  }
  std::filesystem::resize_file(path, length);
  file_ = std::fopen(path.c_str(), "ab");
  if (!file_) throw OutputError("cannot append to " + path.string());
  length_ = length;
}

void AppendLog::append(std::string_view text) {
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) {
    throw OutputError("cannot write " + path_.string() + " (disk full?)");
  }
  length_ += text.size();
}

void AppendLog::flush() {
  if (file_ && std::fflush(file_) != 0) throw OutputError("cannot write " + path_.string());
}

}  // namespace cgdem

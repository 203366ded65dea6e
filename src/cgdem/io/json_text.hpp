#pragma once
/// \file json_text.hpp
/// JSON as written to files. Paths are bytes and need not be UTF-8 (a Latin-1
/// directory name); nlohmann::json throws on such a string when it dumps, so
/// a byte that is not UTF-8 is written as U+FFFD and the file stays valid JSON.

#include <string>

namespace cgdem {

/// `j` as text (indented by `indent`, or on one line with -1), ending in a
/// newline when indented.
template <class Json>
[[nodiscard]] std::string json_text(const Json& j, int indent = 2) {
  std::string text = j.dump(indent, ' ', false, Json::error_handler_t::replace);
  if (indent >= 0) text += '\n';
  return text;
}

}  // namespace cgdem

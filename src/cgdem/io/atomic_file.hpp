#pragma once
/// \file atomic_file.hpp
/// Files written so that a crash never leaves a corrupt one: the content goes
/// to a temporary file beside the target, which is then renamed over it.

#include <filesystem>
#include <string_view>

namespace cgdem {

/// Writes `content` to `path` atomically (write `path.tmp`, flush, rename).
/// Throws InputError naming the path if it cannot.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// Reads a whole file. Throws InputError naming the path if it cannot.
[[nodiscard]] std::string read_file(const std::filesystem::path& path);

}  // namespace cgdem

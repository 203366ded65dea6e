#pragma once
/// \file version.hpp
/// The program version, recorded in every output file.

namespace cgdem {
inline constexpr const char* kVersion = CGDEM_VERSION;
}

#pragma once
/// \file error.hpp
/// The error types of cgdem. Each carries a message meant for the user.

#include <stdexcept>
#include <string>

namespace cgdem {

/// Bad configuration: an unknown key, a wrong type, a bad unit or a value out
/// of its physical range. The message names the key (and file:line if known).
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad input data (a packing file, a sample or run directory).
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Output that cannot be written: a full disk, a read-only or missing
/// directory. The message names the path.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A simulation that cannot go on: unstable time step, blow-up.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace cgdem

#pragma once
/// \file checkpoint.hpp
/// Checkpoints: the full dynamic state of a run (particles, bonds, contact
/// histories, clock) and the state of its writers, in one binary file written
/// atomically, so that a resumed run continues exactly.

#include <cstddef>
#include <cstdint>
#include <filesystem>

#include "cgdem/state/dynamic_state.hpp"

namespace cgdem {

/// Where the writers of a run stand.
struct DriverState {
  std::uint64_t next_row = 0;         ///< index of the next series row
  std::uint64_t next_snapshot = 0;    ///< index into output.snapshots
  std::uint64_t next_checkpoint = 1;  ///< index of the next periodic checkpoint
  double peak_stress = 0.0;
  double peak_strain = 0.0;
  std::uint64_t series_bytes = 0;
  std::uint64_t breaks_bytes = 0;
  std::uint64_t n_breaks = 0;
  double wall_seconds = 0.0;  ///< time spent in earlier sessions of the run
  // The work done by the loading so far (trapezoid over the rows of stress
  // and strain), for the energy audit, and the last row it was summed to.
  double work = 0.0;
  double last_row_stress = 0.0;
  double last_row_strain = 0.0;
};

/// What a checkpoint must match: the sample's sizes and the time step.
struct CheckpointShape {
  std::size_t n_particles = 0;
  std::size_t n_bonds = 0;
  double dt = 0.0;
};

/// Writes `path` atomically (format 2: named fields and a checksum).
void write_checkpoint(const std::filesystem::path& path, const DynamicState& state,
                      const DriverState& driver);

/// Reads `path`, every field checked (finite, in range, of `shape`). Throws
/// InputError naming the file and the field if it does not match.
struct Checkpoint {
  DynamicState state;
  DriverState driver;
};
[[nodiscard]] Checkpoint read_checkpoint(const std::filesystem::path& path,
                                         const CheckpointShape& shape);

/// The step and the writers' state of the checkpoint `path`, checksum and
/// driver fields checked, without the sample it belongs to (for readers of a
/// run's logs: `cgdem analyze`). Throws InputError as read_checkpoint does.
struct CheckpointDriver {
  std::uint64_t step = 0;
  DriverState driver;
};
[[nodiscard]] CheckpointDriver read_checkpoint_driver(const std::filesystem::path& path);

}  // namespace cgdem

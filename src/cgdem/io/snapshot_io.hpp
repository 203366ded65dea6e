#pragma once
/// \file snapshot_io.hpp
/// Snapshots of all particles at chosen strains, in two forms:
///  - `snap_NNNN.npy`: a NumPy structured array (numpy.load reads it; so does
///    read_snapshot), one record per particle with the fields
///    id <u4, x0 y0 z0 <f8 (initial position), x y z <f8 (current), diameter <f8,
///    bonds <i4 (intact bonds), family u1 (0 free, 1 bottom layer, 2 top layer);
///  - `snap_NNNN.vtu`: the same as VTK unstructured points, for ParaView.
/// All lengths in scaled units (D = 1).

#include <cstdint>
#include <filesystem>
#include <vector>

#include "cgdem/core/vec3.hpp"
#include "cgdem/state/particles.hpp"

namespace cgdem {

/// One snapshot in memory.
struct Snapshot {
  std::uint64_t step = 0;
  double strain = 0.0;
  std::vector<std::uint32_t> id;
  std::vector<Vec3> position0;
  std::vector<Vec3> position;
  std::vector<double> diameter;
  std::vector<std::int32_t> bonds;
  std::vector<std::uint8_t> family;
};

/// Builds a snapshot of `particles` with `bonds_per_particle` intact bonds each.
[[nodiscard]] Snapshot make_snapshot(const Particles& particles, const std::vector<int>& bonds_per_particle,
                                     std::uint64_t step, double strain);

/// Writes `path` (.npy), atomically.
void write_snapshot_npy(const std::filesystem::path& path, const Snapshot& s);
/// Reads a .npy written by write_snapshot_npy (step and strain are not in it).
[[nodiscard]] Snapshot read_snapshot_npy(const std::filesystem::path& path);
/// Writes `path` (.vtu, ASCII), atomically.
void write_snapshot_vtu(const std::filesystem::path& path, const Snapshot& s);

}  // namespace cgdem

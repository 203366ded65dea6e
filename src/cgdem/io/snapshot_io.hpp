#pragma once
/// \file snapshot_io.hpp
/// Snapshots of all particles at chosen strains, in two forms:
///  - `snap_NNNN.npy`: a NumPy structured array (numpy.load reads it; so does
///    read_snapshot), one record per particle with the fields
///    id <u4, x0 y0 z0 <f8 (initial position), x y z <f8 (current), diameter <f8,
///    bonds <i4 (intact bonds), family u1 (0 free, 1 bottom layer, 2 top layer);
///  - `snap_NNNN.vtu`: VTK XML unstructured grid (binary, base64), one vertex
///    cell per particle, for ParaView and OVITO: id, diameter, displacement,
///    velocity, angular velocity, force, torque, bonds, family;
///  - `snap_NNNN_bonds.vtu`: the intact bonds as lines between the particle
///    centres, with rest gap, stretch and the energy fraction of the Griffith
///    threshold (1 breaks);
///  - `snap_NNNN_breaks.vtu`: the breaks so far as points (midpoints) with the
///    strain at breaking and the two energies;
///  - `particles.pvd`, `bonds.pvd`, `breaks.pvd`: the series, strain as time.
/// All lengths in scaled units (D = 1).

#include <cstdint>
#include <filesystem>
#include <string>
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
  // The dynamic state, for the VTU files only (not in the .npy).
  std::vector<Vec3> velocity, omega, force, torque;
};

/// The intact bonds of a snapshot, by index into its particle arrays.
struct BondSnapshot {
  std::vector<std::uint32_t> i, j;
  std::vector<double> rest_gap;         ///< delta_0 (D)
  std::vector<double> stretch;          ///< dr: the gap now minus delta_0 (D)
  std::vector<double> energy_fraction;  ///< (dr^2 + |s_b|^2/12) / (2 G l / E_p): 1 breaks
};

/// Breaks as points: midpoints, strain at breaking, pillar energies.
struct BreakPoints {
  std::vector<Vec3> position;
  std::vector<double> strain, normal_energy, tangential_energy;
};

/// Reads the break points of a run's breaks.csv (the rows complete so far).
[[nodiscard]] BreakPoints read_break_points(const std::filesystem::path& breaks_csv);

/// Writes `path` (.vtu, binary): one vertex cell per particle.
void write_particles_vtu(const std::filesystem::path& path, const Snapshot& s);
/// Writes `path` (.vtu, binary): the bonds as line cells between the particles of `s`.
void write_bonds_vtu(const std::filesystem::path& path, const Snapshot& s, const BondSnapshot& b);
/// Writes `path` (.vtu, binary): the breaks as vertex cells.
void write_breaks_vtu(const std::filesystem::path& path, const BreakPoints& b);
/// Writes a ParaView collection (.pvd) of `files` at the times `strains`.
void write_pvd(const std::filesystem::path& path, const std::vector<double>& strains,
               const std::vector<std::string>& files);

/// Builds a snapshot of `particles` with `bonds_per_particle` intact bonds each.
[[nodiscard]] Snapshot make_snapshot(const Particles& particles,
                                     const std::vector<int>& bonds_per_particle, std::uint64_t step,
                                     double strain);

/// Writes `path` (.npy), atomically.
void write_snapshot_npy(const std::filesystem::path& path, const Snapshot& s);
/// Reads a .npy written by write_snapshot_npy (step and strain are not in it).
[[nodiscard]] Snapshot read_snapshot_npy(const std::filesystem::path& path);

}  // namespace cgdem

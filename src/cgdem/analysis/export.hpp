#pragma once
/// \file export.hpp
/// A run's snapshots in the formats of OVITO and LAMMPS (`cgdem export`):
///  - extended XYZ, one frame per snapshot (OVITO, ASE);
///  - a LAMMPS dump, one timestep per snapshot (OVITO, LAMMPS rerun);
///  - a LAMMPS data file of one snapshot (atom_style sphere), to start a
///    LAMMPS run from a cgdem state.
/// Types: 1 free beads, 2 bottom layer, 3 top layer. Ids: cgdem's (from 0) in
/// XYZ, plus 1 in the LAMMPS files (LAMMPS counts from 1). Scaled units (D = 1).

#include <filesystem>
#include <string>
#include <vector>

#include "cgdem/analysis/run_data.hpp"

namespace cgdem::analysis {

enum class ExportFormat { xyz, lammps_dump, lammps_data };

/// Parses "xyz", "lammps-dump" or "lammps-data"; throws InputError otherwise.
[[nodiscard]] ExportFormat export_format(const std::string& name);

/// The snapshots of `run` to export: all of them, or (strain >= 0) the one
/// nearest `strain`. Throws InputError if the run has none.
[[nodiscard]] std::vector<SnapshotEntry> export_selection(const RunData& run, double strain);

/// Writes `snapshots` of `run` to `out` in `format` (lammps-data: exactly one).
void write_export(const std::filesystem::path& out, const RunData& run,
                  const std::vector<SnapshotEntry>& snapshots, ExportFormat format);

}  // namespace cgdem::analysis

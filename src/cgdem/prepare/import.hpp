#pragma once
/// \file import.hpp
/// A user's own packing (MODEL.md section 5, step 4), e.g. from X-ray tomography.

#include <filesystem>

#include "cgdem/core/units.hpp"
#include "cgdem/state/particles.hpp"
#include "cgdem/state/sample.hpp"

namespace cgdem {

/// Reads a CSV of x, y, z, diameter. Lines starting with '#' are comments; the
/// first other line is the header "x,y,z,diameter" optionally followed by a
/// unit in brackets on every column or once: "x [mm],y [mm],z [mm],diameter [mm]"
/// (no unit: scaled units, D). Returns the beads in scaled units, ids 0..N-1.
/// Throws InputError naming file:line for any bad line.
[[nodiscard]] Particles read_packing_csv(const std::filesystem::path& path,
                                         const UnitSystem& units);

/// Writes beads as such a CSV in scaled units (header "x,y,z,diameter"),
/// with full precision, so that read_packing_csv round-trips exactly.
void write_packing_csv(const std::filesystem::path& path, const Particles& particles);

/// Moves an imported packing so that the x-y centre of its bounding box is
/// on the axis and its lowest bead touches z = 0, and returns the smallest
/// cylinder (axis z) that holds every bead entirely.
[[nodiscard]] Cylinder place_imported(Particles& particles);

}  // namespace cgdem

#pragma once
/// \file import.hpp
/// A user's own packing (docs/model.md section 5, step 4), e.g. from X-ray tomography.

#include <filesystem>

#include "cgdem/core/params.hpp"
#include "cgdem/core/units.hpp"
#include "cgdem/state/particles.hpp"
#include "cgdem/state/sample.hpp"

namespace cgdem {

/// Reads a CSV of x, y, z, diameter (or radius). Lines starting with '#' are
/// comments; the first other line is the header "x,y,z,diameter" (or
/// "x,y,z,radius"), each name optionally followed by a
/// unit in brackets on every column or once: "x [mm],y [mm],z [mm],diameter [mm]"
/// (no unit: scaled units, D). Returns the beads in scaled units, ids 0..N-1.
/// Throws InputError naming file:line for any bad line.
[[nodiscard]] Particles read_packing_csv(const std::filesystem::path& path,
                                         const UnitSystem& units);

/// Writes beads as such a CSV in scaled units (header "x,y,z,diameter"),
/// with full precision, so that read_packing_csv round-trips exactly.
void write_packing_csv(const std::filesystem::path& path, const Particles& particles);

/// Moves an imported packing so that its axis is on x = y = 0 and its lowest
/// bead surface at z = 0, and returns its cylinder as a generated sample's is
/// defined: the axis through the centre of the smallest circle holding the
/// bead centres (x-y), the faces at the lowest and highest bead surfaces (the
/// walls of the packing), the radius that circle's (`centre`: every centre
/// inside) or that of the farthest bead surface (`entire`). Its packing
/// fraction is then that of a generated sample: bead volume / (pi R^2 H).
[[nodiscard]] Cylinder place_imported(Particles& particles, SelectRule rule);

/// Moves a packing by -origin (origin: a point of the axis on the bottom
/// face, in the file's frame) and keeps the beads of `cylinder` by `rule`.
void place_in_cylinder(Particles& particles, const Cylinder& cylinder, const Vec3& origin,
                       SelectRule rule);

}  // namespace cgdem

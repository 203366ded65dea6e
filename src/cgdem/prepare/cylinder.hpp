#pragma once
/// \file cylinder.hpp
/// The cylinder cut (docs/model.md section 5, step 2).

#include "cgdem/core/params.hpp"
#include "cgdem/state/particles.hpp"
#include "cgdem/state/sample.hpp"

namespace cgdem {

/// Keeps the particles of `cylinder` (axis z through x = y = 0, z in [0, H])
/// by `rule` (docs/model.md section 5, step 2, Decision `sample.select`), the
/// boundary counting as inside:
///   centre: x^2 + y^2 <= R^2 and 0 <= z <= H;
///   entire: sqrt(x^2 + y^2) + D/2 <= R and D/2 <= z <= H - D/2.
/// Order and ids are kept (ids are not renumbered).
void cut_cylinder(Particles& particles, const Cylinder& cylinder, SelectRule rule);

/// The distance from the axis (x = y = 0) of the farthest bead surface:
/// max sqrt(x^2 + y^2) + D/2, the radius the entire rule infers (0 without beads).
[[nodiscard]] double surface_radius(const Particles& particles);

}  // namespace cgdem

#pragma once
/// \file cylinder.hpp
/// The cylinder cut (MODEL.md section 5, step 2).

#include "cgdem/io/params.hpp"
#include "cgdem/state/particles.hpp"
#include "cgdem/state/sample.hpp"

namespace cgdem {

/// Keeps the particles of `cylinder` (axis z through x = y = 0, z in [0, H])
/// by `rule`: centre inside, or sphere entirely inside. Order is kept.
void cut_cylinder(Particles& particles, const Cylinder& cylinder, SelectRule rule);

}  // namespace cgdem

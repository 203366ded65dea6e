#pragma once
/// \file bonds.hpp
/// Bonds are data (docs/model.md section 4): the pair in canonical order, the rest
/// gap, the pillar length, the tangential displacement and the intact flag.
/// The law that acts on them lives in law/.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "cgdem/core/vec3.hpp"

namespace cgdem {

/// One polymer bridge between particles i < j (indices into Particles).
struct Bond {
  std::uint32_t i = 0;
  std::uint32_t j = 0;
  double rest_gap = 0.0;  ///< delta_0: the surface gap when the bond was made
  double length = 0.0;    ///< l_ij = 2 w + delta_0
  Vec3 s_b{};             ///< tangential displacement since the bond was made
  bool intact = true;
};

/// All bonds of a sample, sorted by (i, j).
using Bonds = std::vector<Bond>;

}  // namespace cgdem

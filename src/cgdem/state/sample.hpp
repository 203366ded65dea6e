#pragma once
/// \file sample.hpp
/// A prepared sample: the particles of the cylinder and their bonds.

#include <cstdint>
#include <numbers>

#include "cgdem/state/bonds.hpp"
#include "cgdem/state/particles.hpp"

namespace cgdem {

/// A cylinder of radius `radius` and height `height`, axis along z through
/// (0, 0), bottom face at z = 0 (scaled units).
struct Cylinder {
  double radius = 10.5;
  double height = 29.4;
  [[nodiscard]] double volume() const noexcept {
    return std::numbers::pi * radius * radius * height;
  }
};

/// Particles (positions, diameters; at rest) and bonds with their rest gaps.
struct Sample {
  Particles particles;
  Bonds bonds;
  Cylinder cylinder;
  double bond_cutoff = 0.1;            ///< gap below which pairs were bonded
  double target_packing_fraction = 0;  ///< what the preparation aimed at (0: imported)
  std::uint64_t seed = 0;
};

}  // namespace cgdem

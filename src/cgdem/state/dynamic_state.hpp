#pragma once
/// \file dynamic_state.hpp
/// What a run's state is beyond its sample: the clock, every particle's
/// motion, the bonds' histories and the contacts' springs. A plain value:
/// the engine exports and restores it, a checkpoint writes and reads it.

#include <cstdint>
#include <vector>

#include "cgdem/core/vec3.hpp"

namespace cgdem {

/// The tangential spring of a contact between particles i < j.
struct ContactHistory {
  std::uint32_t i, j;
  Vec3 s_c;
};

/// In the engine's particle order, bonds in the sample's order.
struct DynamicState {
  std::uint64_t step = 0;
  double time = 0.0;
  std::vector<Vec3> position, velocity, omega, force, torque;
  std::vector<Vec3> bond_s_b;
  std::vector<std::uint8_t> bond_intact;
  std::vector<ContactHistory> contacts;  ///< the springs that are not zero
};

}  // namespace cgdem

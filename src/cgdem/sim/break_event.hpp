#pragma once
/// \file break_event.hpp
/// One broken bond (docs/model.md section 4): when, which, where, and its energies.

#include <cstdint>

#include "cgdem/core/vec3.hpp"

namespace cgdem {

struct BreakEvent {
  std::uint64_t step = 0;
  double time = 0.0;
  double strain = 0.0;
  std::uint32_t id_i = 0;  ///< particle ids (Particles::id)
  std::uint32_t id_j = 0;
  Vec3 midpoint{};                 ///< midpoint of the two centres at breaking
  double rest_gap = 0.0;           ///< delta_0
  double normal_energy = 0.0;      ///< (1/2) V E_p (dr / l)^2 at breaking
  double tangential_energy = 0.0;  ///< (1/2) V E_g (|s_b| / (2 l))^2 at breaking
};

}  // namespace cgdem

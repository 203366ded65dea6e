#pragma once
/// \file rig.hpp
/// What the scenario tests share to set up a handful of beads.

#include <gtest/gtest.h>
#include <omp.h>

#include <cstddef>
#include <cstdint>

#include "cgdem/core/params.hpp"
#include "cgdem/law/griffith.hpp"
#include "cgdem/state/bonds.hpp"
#include "cgdem/state/particles.hpp"

namespace cgdem::test {

/// One OpenMP thread while it lives: for a handful of beads, thread start-up
/// and barriers would cost more than the physics (results do not depend on the
/// thread count; the consistency tier tests that).
struct OneThread {
  int saved = omp_get_max_threads();
  OneThread() { omp_set_num_threads(1); }
  ~OneThread() { omp_set_num_threads(saved); }
  OneThread(const OneThread&) = delete;
  OneThread& operator=(const OneThread&) = delete;
};

/// The Simulation orders particles spatially: the index of the particle `id`.
inline std::size_t index_of(const Particles& p, std::uint32_t id) {
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.id[k] == id) return k;
  }
  ADD_FAILURE() << "no particle with id " << id;
  return 0;
}

/// A bond between particles i and j with the rest gap `rest_gap`, or, when it
/// is negative, their present surface gap.
inline Bond make_bond(const Config& c, const Particles& p, std::uint32_t i, std::uint32_t j,
                      double rest_gap = -1.0) {
  const double gap =
      rest_gap >= 0.0 ? rest_gap
                      : norm(p.position[i] - p.position[j]) - 0.5 * (p.diameter[i] + p.diameter[j]);
  return Bond{
      i, j, gap,
      bond_length(gap, p.diameter[i], p.diameter[j], c.material.bond_diameter, c.bond.cap_height)};
}

}  // namespace cgdem::test

#pragma once
/// \file bonding.hpp
/// Bonding every pair within the cutoff gap (docs/model.md section 5, step 3).

#include "cgdem/core/params.hpp"
#include "cgdem/state/bonds.hpp"
#include "cgdem/state/particles.hpp"

namespace cgdem {

/// Bonds every pair i < j whose surface gap |r_i - r_j| - (D_i + D_j)/2 is
/// below `cutoff` (overlapping pairs included), with rest gap, pillar length
/// (law/griffith.hpp bond_length) and zero tangential displacement; sorted by
/// (i, j). Cell list: O(N). No periodicity (the cylinder is not periodic).
[[nodiscard]] Bonds bond_pairs(const Particles& particles, double cutoff, double bond_diameter,
                               CapHeightRule cap_rule);

/// The same by an O(N^2) search, for tests.
[[nodiscard]] Bonds bond_pairs_brute_force(const Particles& particles, double cutoff,
                                           double bond_diameter, CapHeightRule cap_rule);

/// The cutoff gap that yields a mean of `target_z` bonds per particle
/// (Z = 2 n_bonds / N, docs/model.md section 5, step 4): with the gaps below 1
/// sorted, g_0 <= g_1 <= ..., and k = round(target_z N / 2), the midpoint of
/// (g_{k-1}, g_k], so that exactly k pairs have gap < cutoff and Z is within
/// 1/N of the target. Throws InputError if it is not reachable with a cutoff
/// in [0, 1].
[[nodiscard]] double cutoff_for_mean_z(const Particles& particles, double target_z);

}  // namespace cgdem

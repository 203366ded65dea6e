#pragma once
/// \file pair_kernel.hpp
/// The pair interaction of law/pair_interaction.hpp evaluated a block of
/// listed pairs at a time, in two passes:
///
///  1. `bond_pass`, one SIMD loop over the block: geometry, relative velocity,
///     the bond (tangent-plane rotation of s_b, its increment, the Griffith
///     rule) and the force of every pair that is apart. Every lane takes the
///     same path (the branches of the reference become selects), so the
///     compiler vectorises it; the particle data are gathered by index.
///  2. `contact_pass`, scalar: the glass contact of the few touching pairs,
///     with the functions of law/contact_law.hpp themselves.
///
/// Each lane performs the reference's operations in the reference's order,
/// and IEEE arithmetic gives the same bits in a vector lane as in a scalar
/// register (no FMA contraction, sqrt and division correctly rounded): the
/// result is bit for bit that of PairInteraction::evaluate, which
/// tests/unit/test_pair_kernel.cpp checks.

#include <cstddef>
#include <cstdint>

#include "cgdem/core/vec3.hpp"
#include "cgdem/law/pair_interaction.hpp"

namespace cgdem {

/// Where the kernel reads and writes: particle arrays (gathered by index) and
/// the per-pair arrays of a PairList.
struct PairKernelData {
  const std::uint32_t* first = nullptr;
  const std::uint32_t* second = nullptr;
  const Vec3* x = nullptr;
  const Vec3* v = nullptr;
  const Vec3* w = nullptr;
  const double* d = nullptr;
  double* bond_on = nullptr;
  const double* rest_gap = nullptr;
  const double* threshold = nullptr;
  double* sb_x = nullptr;
  double* sb_y = nullptr;
  double* sb_z = nullptr;
  Vec3* s_c = nullptr;
};

/// The results of up to `kSize` consecutive pairs (force on i, torque lever,
/// flags), and what the contact pass needs from the bond pass.
struct PairBlock {
  static constexpr std::size_t kSize = 64;
  alignas(64) double fx[kSize], fy[kSize], fz[kSize];
  alignas(64) double lx[kSize], ly[kSize], lz[kSize];
  alignas(64) double nx[kSize], ny[kSize], nz[kSize];
  alignas(64) double vtx[kSize], vty[kSize], vtz[kSize];
  alignas(64) double vn[kSize], gap[kSize];
  alignas(64) double touch[kSize];  ///< 1: overlapping (contact pass needed)
  alignas(64) double broke[kSize];  ///< 1: the bond broke in this evaluation
};

/// Pass 1 for the pairs [k0, k0 + m), m <= PairBlock::kSize. A pair whose
/// second particle is at or above `j_limit` is skipped: its state is left as
/// it is and its flags are 0 (its force is computed elsewhere).
void bond_pass(const PairInteraction& law, const PairKernelData& p, std::size_t k0,
               std::size_t m, std::uint32_t j_limit, PairBlock& out) noexcept;

/// Pass 2: the contact forces of the touching pairs of the block, and s_c
/// forgotten for the others (pairs at or above `j_limit` untouched).
void contact_pass(const PairInteraction& law, const PairKernelData& p, std::size_t k0,
                  std::size_t m, std::uint32_t j_limit, PairBlock& out) noexcept;

/// Both passes: the pairs [k0, k0 + m) evaluated as PairInteraction::evaluate would.
inline void evaluate_block(const PairInteraction& law, const PairKernelData& p, std::size_t k0,
                           std::size_t m, std::uint32_t j_limit, PairBlock& out) noexcept {
  bond_pass(law, p, k0, m, j_limit, out);
  contact_pass(law, p, k0, m, j_limit, out);
}

}  // namespace cgdem

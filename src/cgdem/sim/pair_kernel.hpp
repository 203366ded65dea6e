#pragma once
/// \file pair_kernel.hpp
/// The pair interaction of law/pair_interaction.hpp evaluated a block of
/// listed pairs at a time, in three SIMD loops over the block: geometry and
/// relative velocity; the springs (tangent-plane rotation of s_b and its
/// increment, the Griffith rule; the same rotation and increment of s_c);
/// the glass contact (the Coulomb cap and slip rule) and the forces. Every
/// lane takes every path (the branches of the reference become selects), so
/// the compiler vectorises the loops. The particle data are gathered by
/// index into the block before the loops (8 pairs at a time with AVX-512),
/// per-pair data read with vector loads.
///
/// Each lane performs the reference's operations in the reference's order,
/// and IEEE arithmetic gives the same bits in a vector lane as in a scalar
/// register (no FMA contraction, sqrt and division correctly rounded): the
/// result is bit for bit that of PairInteraction::evaluate, which
/// tests/unit/test_pair_kernel.cpp checks.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "cgdem/core/vec3.hpp"
#include "cgdem/law/pair_interaction.hpp"
#include "cgdem/neighbor/pair_columns.hpp"
#include "cgdem/neighbor/pair_list.hpp"

namespace cgdem {

/// Where the kernel reads and writes: particle arrays (gathered by index) and
/// the per-pair columns of a PairList or a PairSubset.
struct PairKernelData : PairColumns<double*> {
  const std::uint32_t* first = nullptr;
  const std::uint32_t* second = nullptr;
  const Vec3* x = nullptr;
  const Vec3* v = nullptr;
  const Vec3* u = nullptr;  ///< (D_i / 2) w_i per particle
};

/// The force and torque-lever sums of one particle in one cache line: the
/// force at v[0..2], the lever at v[3..5], v[6..7] zero. A pair's six numbers
/// are added to it with one vector operation.
struct alignas(64) PairSums {
  double v[8];
};

/// The kernel's view of a whole pair list, reading the particle arrays `x`,
/// `v` and `u` = (D/2) w.
[[nodiscard]] PairKernelData kernel_data(PairList& list, const Vec3* x, const Vec3* v,
                                         const Vec3* u) noexcept;

/// The results of up to `kSize` consecutive pairs: force on i (on j it is
/// minus that), torque lever (torque on i is (D_i/2) lever, on j (D_j/2) lever), flags.
struct PairBlock {
  static constexpr std::size_t kSize = 64;
  alignas(64) double fx[kSize], fy[kSize], fz[kSize];
  alignas(64) double lx[kSize], ly[kSize], lz[kSize];
  alignas(64) double touch[kSize];  ///< 1: overlapping
  alignas(64) double broke[kSize];  ///< 1: the bond broke in this evaluation
  // For the lanes at the Coulomb cap, finished after the SIMD loop.
  alignas(64) double slip[kSize];
  alignas(64) double nx[kSize], ny[kSize], nz[kSize], fn[kSize];
  alignas(64) double vtx[kSize], vty[kSize], vtz[kSize];
  // The particle data of each pair: x_i - x_j, v_i - v_j, u_i + u_j.
  alignas(64) double dx[kSize], dy[kSize], dz[kSize];
  alignas(64) double wx[kSize], wy[kSize], wz[kSize];
  alignas(64) double ax[kSize], ay[kSize], az[kSize];
  // Handed from one of the kernel's loops to the next: gap, v_n, 1 where the
  // pair is apart and unbonded; the advanced s_b, 1 where the bond holds, and
  // the advanced s_c.
  alignas(64) double gap[kSize], vn[kSize], far[kSize];
  alignas(64) double s1x[kSize], s1y[kSize], s1z[kSize], bonded[kSize];
  alignas(64) double c1x[kSize], c1y[kSize], c1z[kSize];
};

/// The pairs [k0, k0 + m), m <= PairBlock::kSize, evaluated as
/// PairInteraction::evaluate would, advancing their histories. A pair whose
/// second particle is at or above `j_limit` is skipped: its state is left as
/// it is and its flags are 0 (its force is computed elsewhere).
void evaluate_block(const PairInteraction& law, const PairKernelData& p, std::size_t k0,
                    std::size_t m, std::uint32_t j_limit, PairBlock& out) noexcept;

/// Asks the cache for what evaluate_block(p, k0, m) will read: the per-pair
/// arrays and the data of the second partners (x, v, u, and the sums they
/// are added to; not with `sums` null, for particle arrays that stay in
/// cache, and only those below `sums_below`: the sums of another thread's
/// particles are its own, and asking for them takes their lines from its
/// core), and with `firsts` the x, v, u of the first partners too. No
/// effect on any result.
void prefetch_block(const PairKernelData& p, std::size_t k0, std::size_t m, const PairSums* sums,
                    bool firsts = false, std::uint32_t sums_below = 0xffffffffU) noexcept;

/// A compact copy of some listed pairs (a thread's ghosts: the cross pairs of
/// earlier threads), in the layout the kernel reads, so that pairs scattered
/// over the list are evaluated in full blocks. `select` copies the pairs'
/// constants and their current histories; from then on the copy evolves on
/// its own, through the same arithmetic as the original.
struct PairSubset : PairColumns<std::vector<double>> {
  std::vector<std::uint32_t> first, second;

  [[nodiscard]] std::size_t size() const noexcept { return first.size(); }
  /// Copies the listed pairs `pairs` (indices into `list`, ascending).
  void select(const PairList& list, const std::vector<std::uint32_t>& pairs);
  /// The subset as kernel data; `x`, `v`, `u` are the particle arrays.
  [[nodiscard]] PairKernelData data(const Vec3* x, const Vec3* v, const Vec3* u) noexcept;
};

}  // namespace cgdem

#pragma once
/// \file pair_sums.hpp
/// How the engine adds evaluated pairs to the particles' force and lever
/// sums, in pair order (the order a serial loop over the pairs gives): the
/// sums as one vector of 8 doubles, a block of pairs added with the run of
/// one first particle kept in a register, and one block of a sweep over the
/// pairs with its prefetches. Shared by the threaded step and the steps at
/// once (sim/simulation.cpp, sim/pipelined.cpp); not part of the library's API.

#include <algorithm>
#include <cstdint>
#include <cstring>

#include "cgdem/core/vec3.hpp"
#include "cgdem/sim/pair_kernel.hpp"

namespace cgdem {

/// Whether the particle arrays the pair kernel gathers from (x, v, u and the
/// sums) outgrow the caches of one core: 3 MiB, about 23,000 particles.
inline bool gathered_beyond_cache(std::size_t particles) {
  constexpr std::size_t kCacheBytes = std::size_t{3} << 20;
  return particles * (3 * sizeof(Vec3) + sizeof(PairSums)) > kCacheBytes;
}

// The sums as one vector of 8 doubles (GCC and Clang vector extensions:
// element by element, exactly the scalar operations, in one instruction).
// A pair's six numbers (force, lever) go to its first particle's sums as
// they are and to its second's with these signs: -force, +lever (a + (-1) b
// is a - b, bit for bit, as x + 1 b is x + b).
using V8 = double __attribute__((vector_size(64)));
constexpr V8 kSecond = {-1.0, -1.0, -1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
// (Out parameters, not return values: a build without 512-bit registers
// warns, -Wpsabi, that a function returning one has another ABI there.)
inline void load8(V8& r, const PairSums& p) noexcept {
  std::memcpy(&r, p.v, sizeof r);
}
inline void store8(PairSums& p, const V8& r) noexcept {
  std::memcpy(p.v, &r, sizeof r);
}
// The pair's force and lever from the block, as the sums add them.
inline void pair8(V8& r, const PairBlock& blk, std::size_t q) noexcept {
  r = V8{blk.fx[q], blk.fy[q], blk.fz[q], blk.lx[q], blk.ly[q], blk.lz[q], 0.0, 0.0};
}
// A pair's force and lever added to the sums of its second particle.
inline void add_to_second(PairSums& sj, const V8& pair) noexcept {
  V8 s;
  load8(s, sj);
  store8(sj, s + kSecond * pair);
}

// The evaluated block of own pairs [k0, k0 + m) added to the sums, in pair
// order. The run of pairs of one first particle (`run_i`) is summed in
// `si`; a pair's second particle j gets its share now if this thread owns
// it (j < hi). A function of its own, without calls in it, so that the
// compiler keeps `si` in a register through the loop (inlined into its
// caller, whose calls of the kernel clobber every vector register, GCC kept
// it in memory).
[[gnu::noinline]] inline void add_block(const PairBlock& blk, const std::uint32_t* first,
                                        const std::uint32_t* second, std::uint32_t k0,
                                        std::uint32_t m, std::uint32_t hi, PairSums* sums,
                                        std::uint32_t& run_i, V8& si) noexcept {
  std::uint32_t ri = run_i;
  V8 acc = si;
  for (std::uint32_t q = 0; q < m; ++q) {
    const std::uint32_t k = k0 + q;
    const std::uint32_t i = first[k];
    const std::uint32_t j = second[k];
    if (i != ri) {
      store8(sums[ri], acc);
      ri = i;
      load8(acc, sums[i]);
    }
    V8 pair;
    pair8(pair, blk, q);
    acc += pair;
    if (j < hi) add_to_second(sums[j], pair);
  }
  run_i = ri;
  si = acc;
}

// One block of own pairs [k0, k0 + m) of a sweep over the pairs that ends
// at k_end: what the next block reads asked for, the block evaluated and
// added to the sums in order (add_block). Returns its pairs in contact and
// calls on_break(k) for each pair k whose bond broke.
template <class OnBreak>
inline std::size_t sweep_block(const PairInteraction& law, const PairKernelData& data,
                               std::uint32_t k0, std::uint32_t m, std::uint32_t k_end,
                               const PairSums* sums_fetch, std::uint32_t hi, PairSums* sums,
                               std::uint32_t& run_i, V8& si, PairBlock& blk, OnBreak&& on_break) {
  constexpr std::uint32_t kAll = 0xffffffffU;
  constexpr std::uint32_t kBlock = PairBlock::kSize;
  // What the next block reads, fetched while this one is evaluated: its
  // second partners are scattered (the hardware prefetcher does not see
  // them coming) and its per-pair arrays are many streams at once. A
  // quarter of the block before the kernel, the rest after it: the kernel's
  // own loads then do not wait behind the prefetches in the queue of misses.
  const std::uint32_t next_m = k0 + m < k_end ? std::min(kBlock, k_end - k0 - m) : 0;
  const std::uint32_t early = std::min(next_m, kBlock / 4);
  if (early > 0) prefetch_block(data, k0 + m, early, sums_fetch, false, hi);
  evaluate_block(law, data, k0, m, kAll, blk);
  if (next_m > early) prefetch_block(data, k0 + m + early, next_m - early, sums_fetch, false, hi);
  // The flags are 0 or 1: their sums count the block's contacts and breaks.
  double touches = 0.0;
  double breaks = 0.0;
#pragma omp simd reduction(+ : touches, breaks)
  for (std::uint32_t q = 0; q < m; ++q) {
    touches += blk.touch[q];
    breaks += blk.broke[q];
  }
  if (breaks != 0.0) {
    for (std::uint32_t q = 0; q < m; ++q) {
      if (blk.broke[q] != 0.0) on_break(k0 + q);
    }
  }
  add_block(blk, data.first, data.second, k0, m, hi, sums, run_i, si);
  return static_cast<std::size_t>(touches);
}

}  // namespace cgdem

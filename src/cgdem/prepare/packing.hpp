#pragma once
/// \file packing.hpp
/// Random packings by growth (docs/model.md section 5, step 1): a box periodic in x
/// and y with flat walls at z = 0 and z = lz; point particles seeded at random
/// grow (all diameters scaled together) while overlaps are removed, until
/// their diameters reach the drawn values (Gaussian, mean 1).

#include <cstddef>
#include <cstdint>
#include <functional>

#include "cgdem/core/params.hpp"
#include "cgdem/state/particles.hpp"

namespace cgdem {

/// The packing box: x in [-lx/2, lx/2), y in [-ly/2, ly/2) (periodic),
/// z in [0, lz] between flat walls. Scaled units.
struct PackingBox {
  double lx = 23.0;
  double ly = 23.0;
  double lz = 29.4;
};

/// Reported while packing.
struct PackingProgress {
  double phi = 0.0;          ///< packing fraction reached so far (box)
  double max_overlap = 0.0;  ///< largest overlap left (D)
  double elapsed_s = 0.0;
};

struct PackingOptions {
  double phi = 0.58;  ///< target packing fraction of the box
  PackingProtocol protocol = PackingProtocol::inflate_expand;
  Seeding seeding = Seeding::uniform;
  /// uniform seeding: when positive, the points inside the cylinder of this
  /// radius about the box's axis are exactly their expected number (the
  /// sample's cylinder then holds the target phi to ~1e-3).
  double cylinder_radius = 0.0;
  double expansion = 0.03;       ///< the expanding protocols: relative overshoot of phi
  double polydispersity = 0.01;  ///< std/mean of the Gaussian diameters
  std::uint64_t seed = 1;
  double overlap_tolerance = 1e-4;  ///< largest overlap left at the end (D)
  /// Called about every 0.5 s and once at the end; may be empty.
  std::function<void(const PackingProgress&)> progress;
};

/// Number of beads that fill `box` to `phi` with diameters of mean 1 and
/// relative std `polydispersity` (expected volume (pi/6)(1 + 3 s^2) each).
[[nodiscard]] std::size_t particles_for(const PackingBox& box, double phi, double polydispersity);

/// Makes a random, isotropic, overlap-free packing of particles_for() beads
/// (docs/model.md, "Sample preparation"; a Clarke-Wiley / Jodrey-Tory scheme):
///  1. diameters D_i ~ Gaussian(1, polydispersity), redrawn beyond 5 sigma
///     (and below 0.1), then random centres: uniform (`Seeding::uniform`,
///     with exactly the expected count inside options.cylinder_radius) or a
///     fixed count per cell of ~2 D (`Seeding::stratified`);
///  2. all diameters scaled by s are given their size by Gauss-Seidel sweeps
///     of pairwise projections (each overlapping pair pushed apart along its
///     line of centres) and the wall constraint D_i/2 <= z_i <= lz - D_i/2:
///     `inflate_expand` sets s = s_end at once and relaxes there (exact
///     projections first); should that not converge within a fixed number of
///     sweeps (jammed), the same points are grown as by compress_expand.
///     `compress_expand` and `grow` grow s step by step from the s giving
///     phi = 0.25, s <- s (1 + g), each step followed by sweeps; g adapts to
///     the sweeps a step needs, so the growth slows down near the target;
///  3. at the final size, sweeps until the largest overlap (over all pairs,
///     minimum image in x and y) is at most options.overlap_tolerance.
/// `grow` stops at the drawn diameters (s = 1) and over-relaxes the
/// projections (factor 1.6); the expanding protocols project exactly (factor
/// 1) at first and end at s_end = (1 + expansion)^(1/3), then return the
/// drawn diameters, which opens every gap by (s_end - 1) (D_i + D_j)/2.
/// Positions are returned wrapped into the box, ids 0..N-1 in creation order.
/// Single-threaded and deterministic: the same options give the same bytes
/// (progress reports, timed by the clock, change nothing). Reaches phi = 0.62
/// on the default box (0.60 in ~1-10 s). Throws ConfigError for a bad box or
/// options and SimulationError if the target cannot be reached (jammed).
[[nodiscard]] Particles grow_packing(const PackingBox& box, const PackingOptions& options);

}  // namespace cgdem

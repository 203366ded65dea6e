#pragma once
/// \file profiles.hpp
/// Anti-crack detection (docs/model.md section 7, item 5): horizontally averaged
/// coordination number Z and vertical displacement against the initial height
/// z_0 / H (a Lagrangian frame), and cross-sections through the axis
/// (item 9).
///
/// The uniform compression removed from the vertical displacement is that of
/// compression_frame.hpp (the top layer fixed, the bottom layer up by eps H;
/// by default the free part between rigid clamped layers takes it all):
///   u_z^res = (z - z_0) - u_z^uniform(z_0).
/// A compaction band shows as a step in u_z^res and a dip in Z at the same
/// z_0; a shear band as a gradual ramp.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "cgdem/analysis/compression_frame.hpp"
#include "cgdem/analysis/run_data.hpp"
#include "cgdem/io/snapshot_io.hpp"

namespace cgdem::analysis {

/// Layers [z0_lo, z0_hi) of initial height (scaled; divide by H for z_0/H).
struct ProfileBin {
  double z0_lo = 0.0;
  double z0_hi = 0.0;
  std::size_t n = 0;              ///< beads whose z_0 is in the layer
  double mean_z = 0.0;            ///< mean intact bonds per bead, Z
  double mean_dz = 0.0;           ///< mean Z_i - Z_i(reference snapshot)
  double mean_uz = 0.0;           ///< mean z - z_0
  double mean_uz_residual = 0.0;  ///< mean u_z^res (see the file comment); NaN-free: 0 if n = 0
};

struct Profile {
  std::uint64_t step = 0;
  double strain = 0.0;
  std::vector<ProfileBin> bins;
};

/// The layers of one snapshot: `n_bins` equal layers of [0, H] (beads with
/// z_0 outside are put in the end layers). `reference` (same beads, matched by
/// id; usually the first snapshot) gives Z_i(ref); nullptr: mean_dz = 0.
[[nodiscard]] Profile vertical_profile(const Snapshot& snapshot, const Snapshot* reference,
                                       const CompressionFrame& frame, std::size_t n_bins);

/// Z(z_0 / H) at many strains, from one snapshot and the break log: a bond
/// broken at step s removes one from Z_i and Z_j from s on, so
///   Z_i(eps) = Z_i(anchor) + #breaks of i with step <= anchor.step
///              - #breaks of i with strain <= eps.
/// `levels` strains (sorted); mean_z row-major [level][bin].
struct CoordinationMap {
  std::vector<double> strains;
  std::vector<double> z0_edges;  ///< n_bins + 1 edges of z_0 (scaled)
  std::vector<double> mean_z;
  std::size_t unknown_ids = 0;  ///< break ends not found in the anchor snapshot
};

[[nodiscard]] CoordinationMap coordination_map(const Snapshot& anchor,
                                               std::span<const BreakRecord> breaks,
                                               std::span<const double> levels, double height,
                                               std::size_t n_bins);

/// One bead of a cross-section.
struct SectionBead {
  std::uint32_t id = 0;
  double x = 0.0, y = 0.0, z = 0.0;  ///< current position
  double x0 = 0.0, z0 = 0.0;         ///< initial position
  double diameter = 0.0;
  std::uint8_t family = 0;
  std::int32_t bonds = 0;    ///< Z_i now
  std::int32_t d_bonds = 0;  ///< Z_i - Z_i(reference)
  double uz_residual = 0.0;  ///< u_z^res
};

/// The beads of the slab |y| <= half_width (a thin slab through the axis, in
/// the x-z plane) of `snapshot`; Z_i(reference) by id (beads missing from the
/// reference get d_bonds = 0).
[[nodiscard]] std::vector<SectionBead> cross_section(const Snapshot& snapshot,
                                                     const Snapshot& reference,
                                                     const CompressionFrame& frame,
                                                     double half_width);

}  // namespace cgdem::analysis

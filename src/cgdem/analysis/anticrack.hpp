#pragma once
/// \file anticrack.hpp
/// Anti-crack (compaction band) detection in the Lagrangian frame
/// (docs/model.md section 7, item 5): a thin horizontal layer of the initial
/// height z_0 in which the bonds break far more often than elsewhere (the
/// local drop of the coordination number), with a jump of the residual
/// vertical displacement across it (the material below the layer has moved
/// towards the material above more than the uniform compression says), and
/// the strain window in which that damage spans the cross-section.
///
/// Breaks are placed at the mean initial height of their two beads, so a
/// layer is a layer of material, not of space. The background is the median
/// break count of the layers of the free part; a diffuse damage gives every
/// layer about the same count (a contrast near 1), an inclined shear band
/// spreads over a height of about 2R (too wide to be thin).

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "cgdem/analysis/compression_frame.hpp"
#include "cgdem/analysis/run_data.hpp"
#include "cgdem/io/snapshot_io.hpp"

namespace cgdem::analysis {

/// One break in the Lagrangian frame.
struct LagrangianBreak {
  double strain = 0.0;
  double z0 = 0.0;     ///< mean initial height of the two beads (scaled)
  double angle = 0.0;  ///< azimuth of the bond's midpoint about the axis (rad, -pi..pi)
};

/// The breaks of `breaks` whose beads are both in `reference` (usually the
/// snapshot at strain 0), in the order of `breaks`.
[[nodiscard]] std::vector<LagrangianBreak> lagrangian_breaks(std::span<const BreakRecord> breaks,
                                                             const Snapshot& reference);

/// The residual vertical displacement u_z^res against z_0 at one strain
/// (profiles.hpp): layer centres and their mean residual, from one snapshot.
struct ResidualProfile {
  double strain = 0.0;
  std::vector<double> z0;        ///< layer centres (scaled)
  std::vector<double> residual;  ///< mean u_z^res of the layer (D)
  std::vector<std::size_t> n;    ///< beads in the layer (a layer with none is skipped)
};

/// The thresholds of the detector (defaults justified in docs/model.md section 7).
struct AntiCrackOptions {
  double layer_width = 1.0;       ///< width of a layer of z_0 (D)
  double max_width = 4.0;         ///< a thin layer: at most this wide (D)
  double min_contrast = 2.0;      ///< its breaks per layer over the background's
  double min_significance = 5.0;  ///< its excess over the background in Poisson sigmas
  double min_jump_share = 0.1;    ///< the residual jump over the total shortening eps H
  double jump_reach = 3.0;        ///< the jump: mean residual within this distance each side (D)
  std::size_t sectors = 8;        ///< azimuthal sectors of the cross-section
  double sector_contrast = 2.0;   ///< a sector is damaged: its layer density over its background
  std::size_t levels = 100;       ///< strains at which the damage is scanned
  std::size_t min_breaks = 50;    ///< fewer breaks: no detection
};

struct AntiCrack {
  bool evaluated = false;           ///< enough breaks and a frame to look at
  bool thin_layer = false;          ///< a layer stands out: contrast, significance, width
  bool jump = false;                ///< the residual displacement jumps across it
  bool found = false;               ///< both
  double strain = 0.0;              ///< the strain at which the layer stands out most
  double z0_lo = 0.0, z0_hi = 0.0;  ///< the layer (scaled)
  double width = 0.0;               ///< z0_hi - z0_lo (D)
  double contrast = 0.0;            ///< breaks per unit height in the layer / background
  double significance = 0.0;
  std::size_t layer_breaks = 0;
  double background = 0.0;   ///< expected breaks in a layer as wide, from the median layer
  double jump_d = 0.0;       ///< residual below minus above (D; > 0: the layer compacted)
  double jump_share = 0.0;   ///< jump_d / (eps H) at the snapshot used
  double jump_strain = 0.0;  ///< the snapshot's strain
  double onset_strain = -1;  ///< first scanned strain at which the layer is thin and stands out
  double span_strain = -1;   ///< first strain at which every sector of it is damaged (-1: never)
  std::size_t sectors_damaged = 0;  ///< at the end of the run
  std::string detail;               ///< the numbers and thresholds, for the user
};

/// The detector. `profiles` are the residual profiles of the snapshots (any
/// order); the jump is read on the one of the largest strain. `strain_end`
/// is the last strain of the run.
[[nodiscard]] AntiCrack detect_anticrack(std::span<const LagrangianBreak> breaks,
                                         std::span<const ResidualProfile> profiles,
                                         const CompressionFrame& frame, double strain_end,
                                         const AntiCrackOptions& options = {});

}  // namespace cgdem::analysis

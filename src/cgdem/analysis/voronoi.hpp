#pragma once
/// \file voronoi.hpp
/// Local packing fraction from the radical (Laguerre) Voronoi tessellation,
/// with Voro++ (docs/model.md section 7, item 4):
///   phi_l,i = (pi / 6) D_i^3 / V_i,
/// V_i the volume of the radical Voronoi cell of bead i (weights D_i / 2, so
/// that the face between two touching beads of different sizes passes through
/// their contact point). Its complementary cumulative distribution at each
/// snapshot, and the change of its median with strain (dilatancy).
///
/// Which beads count (the exclusion rule): a bead is *interior*, and gets a
/// phi_l, when all of these hold:
///  1. it is free (family 0): the clamped layers are boundary, not material;
///  2. its cell does not touch the free surface. The container is the beads'
///     bounding box plus a margin; the cells that reach its walls are those of
///     the surface beads (in the tessellation of the bead centres alone they
///     are unbounded). The beads just beneath have cells that reach out
///     between the surface beads, through the free surface, bounded only by
///     the surface beads' cells: their phi_l would read as low as 0.15. So a
///     cell also touches the free surface when it shares a face with a
///     surface cell (`surface_shells` = 1 such shell, by default);
///  3. its cell shares no face with the cell of a clamped bead (family != 0),
///     i.e. it does not touch the clamped layers.
/// Everything else is left out and counted by reason.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "cgdem/core/vec3.hpp"
#include "cgdem/io/snapshot_io.hpp"

namespace cgdem::analysis {

/// The container of a tessellation: [lo, hi] per axis, each axis periodic or walled.
struct VoronoiBox {
  Vec3 lo{};
  Vec3 hi{};
  bool periodic_x = false;
  bool periodic_y = false;
  bool periodic_z = false;
};

/// The cells of a tessellation, in input order.
struct VoronoiCells {
  std::vector<double> volume;          ///< V_i (0 where the cell could not be computed)
  std::vector<std::uint8_t> computed;  ///< 1 where Voro++ returned a cell
  std::vector<std::size_t> offsets;    ///< neighbours of i: neighbours[offsets[i] .. offsets[i+1])
  std::vector<int> neighbours;         ///< input indices; negative: a container wall
};

/// The radical tessellation of spheres at `centres` with radii `radii` (same
/// size; equal radii give the ordinary Voronoi tessellation) in `box`.
/// Centres outside a walled box are not placed (their cells: computed = 0).
[[nodiscard]] VoronoiCells radical_voronoi(std::span<const Vec3> centres,
                                           std::span<const double> radii, const VoronoiBox& box);

struct LocalPackingOptions {
  double margin = 2.0;  ///< container = bounding box of the centres + margin (D) on every side
  int surface_shells =
      1;  ///< shells of face neighbours of the surface cells also left out (rule 2)
};

/// phi_l of the interior beads of one snapshot (see the exclusion rule above).
struct LocalPacking {
  std::uint64_t step = 0;
  double strain = 0.0;
  std::vector<std::uint32_t> id;  ///< interior beads, in snapshot order
  std::vector<double> phi;        ///< their phi_l
  std::size_t n_particles = 0;
  std::size_t n_clamped = 0;          ///< left out by rule 1
  std::size_t n_surface = 0;          ///< left out by rule 2 (surface beads and their shells)
  std::size_t n_next_to_clamped = 0;  ///< left out by rule 3
  std::size_t n_failed = 0;           ///< no cell from Voro++
};

[[nodiscard]] LocalPacking local_packing(const Snapshot& snapshot,
                                         const LocalPackingOptions& options = {});

/// The complementary cumulative distribution of a sample and its quartiles.
/// For the sorted values x_(1) <= ... <= x_(n): F(x_(k)) = (n - k + 1) / n,
/// the fraction of values >= x_(k) (so F > 0 on a log axis).
struct Distribution {
  std::vector<double> value;
  std::vector<double> ccdf;
  double median = 0.0;  ///< of the sample (mean of the middle two for even n); NaN if empty
  double mean = 0.0;
  double q25 = 0.0;  ///< quartiles by linear interpolation
  double q75 = 0.0;
};

[[nodiscard]] Distribution distribution(std::span<const double> values);

/// The trend of the median local packing fraction against strain: the
/// least-squares slope d(median phi_l)/d(eps) and the change it implies over
/// the strains covered, slope (eps_last - eps_first). `sign` is
/// "dilatant" when change < -threshold (the median falls), "compactant" when
/// change > threshold, "none" otherwise; threshold 0.003 is about three times
/// the scatter of the median of a few thousand phi_l of spread 0.03-0.05.
struct DilatancyTrend {
  bool ok = false;
  std::string message;
  std::string sign;  ///< "dilatant" | "compactant" | "none"
  double slope = 0.0;
  double slope_stderr = 0.0;
  double change = 0.0;
  double threshold = 0.003;
  std::size_t n_snapshots = 0;
};

[[nodiscard]] DilatancyTrend dilatancy_trend(std::span<const double> strains,
                                             std::span<const double> medians,
                                             double threshold = 0.003);

}  // namespace cgdem::analysis

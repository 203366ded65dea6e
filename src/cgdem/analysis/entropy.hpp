#pragma once
/// \file entropy.hpp
/// Configuration entropy of the breaks (docs/model.md section 7, item 3).
///
/// The cylinder's bounding box [-R, R] x [-R, R] x [0, H] is divided into
/// nx x ny x nz cells (10 x 10 x 15). In each of `windows` equal strain
/// windows, q_i is the fraction of that window's n breaks in cell i and
///   S = -(1 / S_0(n)) sum_i q_i ln q_i,
/// the sum over the cells that lie (partly) inside the region, where
///   S_0(n) = E[ -sum_i (K_i / n) ln(K_i / n) ],  K_i ~ Binomial(n, p_i),
/// is the expected value of the same sum for n breaks placed uniformly at
/// random in the region; p_i = |cell_i ∩ region| / |region|. The region is
/// the cylinder, or (compression_frame.hpp, the default of `cgdem analyze`)
/// its free part z in [c, H - c] between the rigid clamped layers, where
/// alone bonds can break. By
/// linearity of the expectation only the binomial marginals matter, so S_0 is
/// computed exactly (no Monte Carlo). S = 1 for random damage, S -> 0 when
/// the damage is co-localised.

#include <cstddef>
#include <span>
#include <vector>

#include "cgdem/core/vec3.hpp"
#include "cgdem/state/sample.hpp"

namespace cgdem::analysis {

struct EntropyGrid {
  int nx = 10;
  int ny = 10;
  int nz = 15;
  [[nodiscard]] std::size_t size() const noexcept {
    return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) *
           static_cast<std::size_t>(nz);
  }
};

/// In which frame the breaks are put into cells.
enum class EntropyFrame {
  /// Fixed cells over the initial cylinder.
  fixed,
  /// Cells that follow the uniform compression: a break at strain eps and
  /// height z is counted at z' = CompressionFrame::reference_z(z, eps), the
  /// height it had before the compression (with c = 0:
  /// z' = (z - eps H) / (1 - eps)). Without it the bottom cells empty as the
  /// sample shortens, and random damage would read S < 1.
  affine,
};

struct EntropyOptions {
  EntropyGrid grid;
  int windows = 20;
  EntropyFrame frame = EntropyFrame::affine;
  double clamp = 0.0;  ///< c of the region z in [c, H - c] (0: the whole cylinder)
};

/// One strain window [strain_lo, strain_hi) (the last one closed).
struct EntropyWindow {
  double strain_lo = 0.0;
  double strain_hi = 0.0;
  std::size_t n_breaks = 0;
  std::size_t occupied_cells = 0;
  double sum = 0.0;      ///< -sum q_i ln q_i
  double s0 = 0.0;       ///< S_0(n)
  double entropy = 0.0;  ///< S = sum / S_0; NaN when n < 2 (S_0 = 0)
};

/// Area of the rectangle [x0, x1] x [y0, y1] inside the disk x^2 + y^2 <= R^2,
/// exactly (piecewise antiderivative of sqrt(R^2 - x^2)).
[[nodiscard]] double rectangle_disk_area(double x0, double x1, double y0, double y1, double radius);

/// p_i for every cell (indexed as by cell_index) for a uniform point in the
/// cylinder's part z in [clamp, H - clamp]; zero for cells outside it; they
/// sum to 1.
[[nodiscard]] std::vector<double> cell_probabilities(const Cylinder& cylinder,
                                                     const EntropyGrid& grid, double clamp = 0.0);

/// The cell of a break at `r` (already in the frame of the grid), index
/// ix + nx (iy + ny iz). A break outside the cylinder (a bulging surface) is
/// moved radially onto it, and z is clamped to [0, H], so that every break
/// falls in a cell that is (partly) inside. (configuration_entropy clamps z
/// into [c, H - c] first.)
[[nodiscard]] std::size_t cell_index(const Vec3& r, const Cylinder& cylinder,
                                     const EntropyGrid& grid);

/// S_0(n) for cell probabilities `p` (see the file comment). 0 for n < 2.
[[nodiscard]] double expected_entropy_sum(std::span<const double> p, std::size_t n);

/// -sum q_i ln q_i of the cells `cells` (one entry per break).
[[nodiscard]] double entropy_sum(std::span<const std::size_t> cells, std::size_t n_cells);

/// S in each of options.windows equal windows of [0, strain_end] for breaks
/// at `positions` (D = 1) and strains `strains`. strain_end < the last break
/// strain is raised to it.
[[nodiscard]] std::vector<EntropyWindow> configuration_entropy(std::span<const Vec3> positions,
                                                               std::span<const double> strains,
                                                               const Cylinder& cylinder,
                                                               double strain_end,
                                                               const EntropyOptions& options = {});

}  // namespace cgdem::analysis

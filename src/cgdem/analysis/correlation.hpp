#pragma once
/// \file correlation.hpp
/// Damage correlation (docs/model.md section 7, item 6): for all pairs of breaks,
/// the length delta_ij = |r_i - r_j| and the polar angle theta_ij in [0, pi]
/// of the vector joining them, measured from the compression axis z; their
/// 2-D density over (delta, theta), and the same divided by that of as many
/// uniform random points in the cylinder (1 = random).
///
/// A pair has no direction (r_i - r_j and r_j - r_i are the same pair), so
/// each pair counts one half at theta and one half at pi - theta: the map is
/// symmetric about pi/2, and n_theta must be even.
///
/// The random reference is the expected map of n uniform random points, from
/// the exact density of the difference u = r_i - r_j of two independent
/// uniform points in a cylinder of radius R and height H:
///   f(u) = A(rho) (H - |u_z|) / V^2,   rho = sqrt(u_x^2 + u_y^2),
///   A(rho) = 2 R^2 acos(rho / 2R) - (rho / 2) sqrt(4 R^2 - rho^2)  (rho < 2R),
/// the overlap of the cylinder with itself shifted by u, integrated over each
/// bin in spherical coordinates,
///   E_bin = N_pairs 2 pi \int\int f(delta, theta) delta^2 sin(theta) dtheta ddelta,
/// by Gauss-Legendre quadrature (4 x 4 sub-cells of 8 x 8 points per bin). It has no
/// sampling noise of its own.
///
/// Cost: O(n^2) time over the pairs, streamed into one histogram per thread
/// (integer counts, merged in thread order: the result does not depend on the
/// number of threads), O(n + bins) memory.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "cgdem/core/vec3.hpp"
#include "cgdem/state/sample.hpp"

namespace cgdem::analysis {

struct CorrelationOptions {
  std::size_t n_delta = 60;  ///< bins of delta over [0, delta_max]
  std::size_t n_theta = 36;  ///< bins of theta over [0, pi] (even)
  double delta_max = 0.0;    ///< 0: the cylinder's diagonal sqrt(4 R^2 + H^2) (every pair)
  int threads = 0;           ///< 0: OpenMP's default
};

/// The maps, row-major [i_delta * n_theta + i_theta].
struct CorrelationMap {
  std::size_t n_delta = 0;
  std::size_t n_theta = 0;
  double delta_max = 0.0;
  double d_delta = 0.0;  ///< bin widths (D, rad)
  double d_theta = 0.0;
  std::uint64_t n_points = 0;
  std::uint64_t n_pairs = 0;       ///< n (n - 1) / 2
  Cylinder cylinder;               ///< the cylinder of the reference
  std::vector<double> count;       ///< pairs per bin (halves: see the file comment)
  std::vector<double> density;     ///< count / (n_pairs d_delta d_theta): per D per rad
  std::vector<double> reference;   ///< expected count for n uniform random points
  std::vector<double> normalised;  ///< count / reference (NaN where reference < 1e-9 n_pairs)
};

/// Pairs of `points` per (delta, theta') bin, theta' = acos(|dz| / delta) in
/// [0, pi/2] in n_theta/2 bins (folded); pairs with delta >= delta_max are
/// not counted. Coincident points count in the first bin of both.
[[nodiscard]] std::vector<std::uint64_t> folded_pair_histogram(std::span<const Vec3> points,
                                                               std::size_t n_delta,
                                                               std::size_t n_half, double delta_max,
                                                               int threads = 0);

/// The expected map of `n_pairs` pairs of uniform random points in
/// `cylinder` (see the file comment), row-major, n_theta bins over [0, pi].
[[nodiscard]] std::vector<double> random_pair_reference(const Cylinder& cylinder,
                                                        std::size_t n_delta, std::size_t n_theta,
                                                        double delta_max, double n_pairs);

/// The maps of the breaks at `points` against uniform points in `cylinder`.
[[nodiscard]] CorrelationMap damage_correlation(std::span<const Vec3> points,
                                                const Cylinder& cylinder,
                                                const CorrelationOptions& options = {});

/// The direction of the correlation at intermediate distances, the
/// evidence of the failure mode: with g(theta) = sum count / sum reference
/// over the delta bins whose centres lie in [delta_lo, delta_hi], and g_all
/// the same over all theta,
///   theta_peak = argmax g over [0, pi/2] (bin centre; the map is symmetric),
///   strength   = g(theta_peak) / g_all - 1,
/// and the sector ratios g_sector / g_all over theta in
/// [30, 60] deg (diagonal), [75, 90] deg (horizontal: pairs in a horizontal
/// plane) and [0, 20] deg (vertical), folded.
struct AngularSignature {
  bool ok = false;
  double delta_lo = 0.0, delta_hi = 0.0;
  double pairs = 0.0;       ///< pairs counted in the delta range
  double theta_peak = 0.0;  ///< rad
  double strength = 0.0;
  double diagonal = 0.0;
  double horizontal = 0.0;
  double vertical = 0.0;
  std::vector<double> theta;  ///< bin centres over [0, pi/2]
  std::vector<double> g;      ///< g(theta) / g_all there
};

[[nodiscard]] AngularSignature angular_signature(const CorrelationMap& map, double delta_lo,
                                                 double delta_hi);

}  // namespace cgdem::analysis

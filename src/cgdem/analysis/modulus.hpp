#pragma once
/// \file modulus.hpp
/// Young's modulus, peak stress and post-peak drop of a stress-strain curve
/// (docs/model.md section 7, item 1).

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <utility>

namespace cgdem::analysis {

/// The largest stress of the curve and where it is.
struct Peak {
  std::size_t index = 0;
  double strain = 0.0;
  double stress = 0.0;
};

/// The first maximum of `stress` (scaled or MPa: the unit of the input).
/// Precondition: strain and stress have the same, non-zero size.
[[nodiscard]] Peak find_peak(std::span<const double> strain, std::span<const double> stress);

/// Relative drop after the peak, (sigma_p - min_{eps > eps_p} sigma) / sigma_p:
/// 0 when the curve never falls below its peak (or ends at it), 1 when the
/// stress falls to zero. Dimensionless.
[[nodiscard]] double post_peak_drop(std::span<const double> stress, const Peak& peak);

/// How the elastic window of the fit is chosen.
///
/// Automatic rule (default): the points before the peak from the first one at
/// which sigma >= lower_fraction sigma_p to the first one at which
/// sigma >= upper_fraction sigma_p (10 % to 50 %). The lower bound skips the
/// start-up transient (the load reaching the top layer, seating of the
/// clamps); the upper bound stays below the softening from the first
/// microcracks. If that window holds fewer than `min_points`, it is widened
/// towards the peak, then towards zero strain.
/// User rule: `strain_range` = [a, b] (every point with a <= eps <= b).
struct ModulusOptions {
  double lower_fraction = 0.1;
  double upper_fraction = 0.5;
  std::optional<std::pair<double, double>> strain_range;
  std::size_t min_points = 5;
};

/// A least-squares line sigma = E eps + b over the window.
struct ModulusFit {
  bool ok = false;
  std::string message;          ///< why the fit failed, or which rule chose the window
  double modulus = 0.0;         ///< E, in the unit of the stress input per unit strain
  double modulus_stderr = 0.0;  ///< standard error of E from the residuals
  double intercept = 0.0;       ///< b
  double r_squared = 0.0;
  double strain_lo = 0.0;  ///< the window [strain_lo, strain_hi] that was fitted
  double strain_hi = 0.0;
  std::size_t first = 0;  ///< index range [first, last] of the points used
  std::size_t last = 0;
  std::size_t n_points = 0;
};

/// Fits E to the elastic part of the curve (see ModulusOptions), by ordinary
/// least squares: E = S_xy / S_xx, se(E) = sqrt(SSR / ((n - 2) S_xx)).
[[nodiscard]] ModulusFit fit_modulus(std::span<const double> strain, std::span<const double> stress,
                                     const ModulusOptions& options = {});

}  // namespace cgdem::analysis

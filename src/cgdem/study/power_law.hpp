#pragma once
/// \file power_law.hpp
/// Power-law fits y = A x^b of a study (docs/model.md section 7, item 8: E and
/// sigma_p against Z phi), by least squares on ln y = ln A + b ln x.
///
/// Two uncertainties of the exponent b are given:
/// - the fit covariance: var(b) = s^2 / S_uu with s^2 = RSS / (n - 2) the
///   residual variance and S_uu = sum (u - mean u)^2, u = ln x (the textbook
///   standard error of an ordinary least-squares slope, exact for Gaussian
///   scatter in ln y);
/// - a bootstrap over realizations: the cases of each group (one group per
///   packing fraction, its members the seeds) are resampled with replacement,
///   the fit is repeated, and the standard deviation of the exponents is taken.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace cgdem::study {

/// The result of a power-law fit. NaN where undefined (too few points).
struct PowerLawFit {
  bool ok = false;             ///< at least two distinct usable points
  std::size_t n = 0;           ///< points used (x > 0 and y > 0, finite)
  double exponent = 0.0;       ///< b
  double exponent_err = 0.0;   ///< standard error of b from the fit covariance (n >= 3)
  double log_prefactor = 0.0;  ///< ln A
  double log_prefactor_err = 0.0;
  double covariance = 0.0;  ///< cov(ln A, b)
  double r_squared = 0.0;   ///< of the log-log fit
};

/// Fits y = A x^b to the points with x > 0 and y > 0 (others are left out).
[[nodiscard]] PowerLawFit fit_power_law(std::span<const double> x, std::span<const double> y);

/// A bootstrap estimate of the exponent's spread.
struct BootstrapResult {
  double exponent_std = 0.0;  ///< standard deviation of b over the resamples (NaN if < 2)
  double exponent_mean = 0.0;
  std::size_t resamples = 0;  ///< resamples with a defined fit
};

/// Resamples the points of each of `groups` (indices into x, y) with
/// replacement `n_resamples` times, refitting each time. Deterministic for a
/// given `seed` (the portable generator of core/rng.hpp).
[[nodiscard]] BootstrapResult bootstrap_power_law(
    std::span<const double> x, std::span<const double> y,
    const std::vector<std::vector<std::size_t>>& groups, std::size_t n_resamples,
    std::uint64_t seed);

}  // namespace cgdem::study

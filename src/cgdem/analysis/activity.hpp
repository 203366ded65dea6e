#pragma once
/// \file activity.hpp
/// Microcrack activity: bonds broken per strain step (docs/model.md section 7, item 2).

#include <cstddef>
#include <span>
#include <vector>

namespace cgdem::analysis {

/// One strain step [strain_lo, strain_hi).
struct ActivityBin {
  double strain_lo = 0.0;
  double strain_hi = 0.0;
  std::size_t breaks = 0;  ///< bonds broken with strain_lo <= eps < strain_hi
};

/// Counts the breaks at strains `break_strains` in steps of `step` (default
/// 3e-4) from 0 to the step that holds max(strain_end, the last break):
///   A_k = #{ b : k step <= eps_b < (k + 1) step }.
/// Dimensionless strains.
[[nodiscard]] std::vector<ActivityBin> microcrack_activity(std::span<const double> break_strains,
                                                           double step, double strain_end);

}  // namespace cgdem::analysis

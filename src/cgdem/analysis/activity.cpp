#include "cgdem/analysis/activity.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cgdem::analysis {

std::vector<ActivityBin> microcrack_activity(std::span<const double> break_strains, double step,
                                             double strain_end) {
  if (!(step > 0.0)) throw std::invalid_argument("activity step must be positive");
  double top = std::max(strain_end, 0.0);
  for (double e : break_strains) top = std::max(top, e);
  // Bins up to the one holding `top`; a curve that ends on a bin edge gets no empty extra bin.
  const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil(top / step - 1e-9)));
  std::vector<ActivityBin> bins(n);
  for (std::size_t k = 0; k < n; ++k) {
    bins[k].strain_lo = static_cast<double>(k) * step;
    bins[k].strain_hi = static_cast<double>(k + 1) * step;
  }
  for (double e : break_strains) {
    const double f = std::floor(std::max(e, 0.0) / step);
    const std::size_t k = std::min(n - 1, static_cast<std::size_t>(f));
    ++bins[k].breaks;
  }
  return bins;
}

}  // namespace cgdem::analysis

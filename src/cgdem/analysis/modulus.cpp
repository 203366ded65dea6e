#include "cgdem/analysis/modulus.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace cgdem::analysis {

Peak find_peak(std::span<const double> strain, std::span<const double> stress) {
  Peak p;
  if (stress.empty()) return p;
  const auto it = std::max_element(stress.begin(), stress.end());  // the first of equal maxima
  p.index = static_cast<std::size_t>(it - stress.begin());
  p.stress = *it;
  p.strain = strain[p.index];
  return p;
}

double post_peak_drop(std::span<const double> stress, const Peak& peak) {
  if (stress.empty() || peak.stress <= 0.0) return 0.0;
  double low = peak.stress;
  for (std::size_t k = peak.index; k < stress.size(); ++k) low = std::min(low, stress[k]);
  return std::clamp((peak.stress - low) / peak.stress, 0.0, 1.0);
}

namespace {

void least_squares(std::span<const double> x, std::span<const double> y, std::size_t a,
                   std::size_t b, ModulusFit& f) {
  const std::size_t n = b - a + 1;
  double mx = 0, my = 0;
  for (std::size_t k = a; k <= b; ++k) {
    mx += x[k];
    my += y[k];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0, sxy = 0, syy = 0;
  for (std::size_t k = a; k <= b; ++k) {
    sxx += (x[k] - mx) * (x[k] - mx);
    sxy += (x[k] - mx) * (y[k] - my);
    syy += (y[k] - my) * (y[k] - my);
  }
  f.first = a;
  f.last = b;
  f.n_points = n;
  f.strain_lo = x[a];
  f.strain_hi = x[b];
  if (sxx <= 0.0) {
    f.ok = false;
    f.message = "the fit window has no spread in strain";
    return;
  }
  f.modulus = sxy / sxx;
  f.intercept = my - f.modulus * mx;
  const double ssr = std::max(0.0, syy - f.modulus * sxy);
  f.r_squared = syy > 0 ? 1.0 - ssr / syy : 1.0;
  f.modulus_stderr = n > 2 ? std::sqrt(ssr / (static_cast<double>(n - 2) * sxx)) : 0.0;
  f.ok = true;
}

}  // namespace

ModulusFit fit_modulus(std::span<const double> strain, std::span<const double> stress,
                       const ModulusOptions& o) {
  ModulusFit f;
  const std::size_t n = std::min(strain.size(), stress.size());
  if (n < 3) {
    f.message = fmt::format("only {} points on the stress-strain curve", n);
    return f;
  }
  if (o.strain_range) {
    const auto [lo, hi] = *o.strain_range;
    std::size_t a = n, b = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (strain[k] >= lo && strain[k] <= hi) {
        a = std::min(a, k);
        b = std::max(b, k);
      }
    }
    if (a == n || b < a + 2) {
      f.message = fmt::format("fewer than 3 points with {} <= strain <= {}", lo, hi);
      return f;
    }
    least_squares(strain, stress, a, b, f);
    if (f.ok) f.message = fmt::format("user window {} <= strain <= {}", lo, hi);
    return f;
  }
  const Peak p = find_peak(strain.first(n), stress.first(n));
  if (p.stress <= 0.0) {
    f.message = "the stress never rises above zero";
    return f;
  }
  std::size_t a = 0;
  while (a < p.index && stress[a] < o.lower_fraction * p.stress) ++a;
  std::size_t b = a;
  while (b < p.index && stress[b] < o.upper_fraction * p.stress) ++b;
  const std::size_t want = std::max<std::size_t>(o.min_points, 3);
  const std::size_t rule_points = b - a + 1;
  while (b - a + 1 < want && b < p.index) ++b;
  while (b - a + 1 < want && a > 0) --a;
  if (b - a + 1 < 3) {
    f.message = fmt::format("only {} points before the peak", p.index + 1);
    return f;
  }
  least_squares(strain, stress, a, b, f);
  if (f.ok) {
    f.message = fmt::format("automatic: from {:g} to {:g} of the peak stress, before the peak",
                            o.lower_fraction, o.upper_fraction);
    if (b - a + 1 > rule_points) {
      f.message += fmt::format(" (widened from {} to {} points)", rule_points, b - a + 1);
    }
  }
  return f;
}

}  // namespace cgdem::analysis

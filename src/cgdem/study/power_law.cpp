#include "cgdem/study/power_law.hpp"

#include <cmath>
#include <limits>

#include "cgdem/core/rng.hpp"

namespace cgdem::study {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool usable(double x, double y) {
  return std::isfinite(x) && std::isfinite(y) && x > 0.0 && y > 0.0;
}

}  // namespace

PowerLawFit fit_power_law(std::span<const double> x, std::span<const double> y) {
  PowerLawFit f;
  f.exponent = f.exponent_err = f.log_prefactor = f.log_prefactor_err = f.covariance = f.r_squared =
      kNaN;
  std::vector<double> u, v;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (!usable(x[i], y[i])) continue;
    u.push_back(std::log(x[i]));
    v.push_back(std::log(y[i]));
  }
  f.n = u.size();
  if (f.n < 2) return f;
  const double n = static_cast<double>(f.n);
  double ub = 0.0, vb = 0.0;
  for (std::size_t i = 0; i < f.n; ++i) {
    ub += u[i];
    vb += v[i];
  }
  ub /= n;
  vb /= n;
  double suu = 0.0, suv = 0.0, svv = 0.0;
  for (std::size_t i = 0; i < f.n; ++i) {
    suu += (u[i] - ub) * (u[i] - ub);
    suv += (u[i] - ub) * (v[i] - vb);
    svv += (v[i] - vb) * (v[i] - vb);
  }
  if (!(suu > 0.0)) return f;  // all x equal: no slope
  f.ok = true;
  f.exponent = suv / suu;
  f.log_prefactor = vb - f.exponent * ub;
  double rss = 0.0;
  for (std::size_t i = 0; i < f.n; ++i) {
    const double r = v[i] - (f.log_prefactor + f.exponent * u[i]);
    rss += r * r;
  }
  f.r_squared = svv > 0.0 ? 1.0 - rss / svv : 1.0;
  if (f.n >= 3) {
    const double s2 = rss / (n - 2.0);
    f.exponent_err = std::sqrt(s2 / suu);
    f.log_prefactor_err = std::sqrt(s2 * (1.0 / n + ub * ub / suu));
    f.covariance = -ub * s2 / suu;
  }
  return f;
}

BootstrapResult bootstrap_power_law(std::span<const double> x, std::span<const double> y,
                                    const std::vector<std::vector<std::size_t>>& groups,
                                    std::size_t n_resamples, std::uint64_t seed) {
  BootstrapResult b;
  b.exponent_std = b.exponent_mean = kNaN;
  Rng rng(seed);
  std::vector<double> xs, ys, exps;
  for (std::size_t r = 0; r < n_resamples; ++r) {
    xs.clear();
    ys.clear();
    for (const auto& g : groups) {
      for (std::size_t k = 0; k < g.size(); ++k) {
        const auto pick = static_cast<std::size_t>(rng.uniform() * static_cast<double>(g.size()));
        const std::size_t i = g[pick < g.size() ? pick : g.size() - 1];
        xs.push_back(x[i]);
        ys.push_back(y[i]);
      }
    }
    const PowerLawFit f = fit_power_law(xs, ys);
    if (f.ok) exps.push_back(f.exponent);
  }
  b.resamples = exps.size();
  if (exps.size() < 2) return b;
  double m = 0.0;
  for (double e : exps) m += e;
  m /= static_cast<double>(exps.size());
  double s = 0.0;
  for (double e : exps) s += (e - m) * (e - m);
  b.exponent_mean = m;
  b.exponent_std = std::sqrt(s / static_cast<double>(exps.size() - 1));
  return b;
}

}  // namespace cgdem::study

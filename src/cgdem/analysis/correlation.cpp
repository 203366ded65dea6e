#include "cgdem/analysis/correlation.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace cgdem::analysis {

namespace {

/// theta' bin of c = |cos theta| in [0, 1]: bin k holds cos((k+1) dtheta) < c <= cos(k dtheta).
/// A table over c gives the smallest bin a table cell can hold; at most a step
/// or two up finds the bin, so no acos per pair.
class FoldedAngleBins {
 public:
  explicit FoldedAngleBins(std::size_t n_half) : k_(n_half), cos_edge_(n_half + 1) {
    const double dt = 0.5 * std::numbers::pi / static_cast<double>(n_half);
    for (std::size_t k = 0; k <= n_half; ++k) cos_edge_[k] = std::cos(static_cast<double>(k) * dt);
    cos_edge_[0] = 1.0;
    cos_edge_[n_half] = 0.0;
    table_.resize(kTable);
    for (std::size_t t = 0; t < kTable; ++t) {
      const double c_hi = static_cast<double>(t + 1) / static_cast<double>(kTable);
      auto k = static_cast<std::size_t>(std::floor(std::acos(std::min(1.0, c_hi)) / dt));
      k = std::min(k, n_half - 1);
      table_[t] = static_cast<std::uint32_t>(k > 0 ? k - 1 : 0);  // one below, against rounding
    }
  }
  [[nodiscard]] std::size_t operator()(double c) const noexcept {
    const auto t = std::min(kTable - 1, static_cast<std::size_t>(c * static_cast<double>(kTable)));
    std::size_t k = table_[t];
    while (k + 1 < k_ && c <= cos_edge_[k + 1]) ++k;
    return k;
  }

 private:
  static constexpr std::size_t kTable = 8192;
  std::size_t k_;
  std::vector<double> cos_edge_;
  std::vector<std::uint32_t> table_;
};

/// 8-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr std::array<double, 8> kGaussX{
    -0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
    0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
constexpr std::array<double, 8> kGaussW{0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                        0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                        0.2223810344533745, 0.1012285362903763};

}  // namespace

std::vector<std::uint64_t> folded_pair_histogram(std::span<const Vec3> points, std::size_t n_delta,
                                                 std::size_t n_half, double delta_max,
                                                 int threads) {
  if (n_delta == 0 || n_half == 0 || !(delta_max > 0))
    throw std::invalid_argument("empty correlation map");
  const std::size_t n = points.size();
  const std::size_t bins = n_delta * n_half;
  std::vector<double> x(n), y(n), z(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = points[i].x;
    y[i] = points[i].y;
    z[i] = points[i].z;
  }
  const FoldedAngleBins angle(n_half);
  const double inv_dd = static_cast<double>(n_delta) / delta_max;
  const double dmax2 = delta_max * delta_max;
  const int nt = threads > 0 ? threads : omp_get_max_threads();
  std::vector<std::vector<std::uint64_t>> local(static_cast<std::size_t>(nt));
#pragma omp parallel num_threads(nt)
  {
    std::vector<std::uint64_t> h(bins, 0);
    // Blocks of partners: the distances and cosines of a block first, in a loop
    // without branches that the compiler vectorises (sqrt and division are most
    // of the cost), then the binning.
    constexpr std::size_t kBlock = 256;
    std::array<double, kBlock> rb{}, cb{};
    // Pairs (i, j > i): rows get shorter, so hand them out dynamically.
#pragma omp for schedule(dynamic, 8)
    for (std::size_t i = 0; i < n; ++i) {
      const double xi = x[i], yi = y[i], zi = z[i];
      for (std::size_t j0 = i + 1; j0 < n; j0 += kBlock) {
        const std::size_t m = std::min(kBlock, n - j0);
        const double* xj = x.data() + j0;
        const double* yj = y.data() + j0;
        const double* zj = z.data() + j0;
        for (std::size_t q = 0; q < m; ++q) {
          const double dx = xj[q] - xi, dy = yj[q] - yi, dz = zj[q] - zi;
          const double r2 = dx * dx + dy * dy + dz * dz;
          const double r = std::sqrt(r2);
          rb[q] = r2 < dmax2 ? r : -1.0;  // -1: beyond delta_max, not counted
          cb[q] = std::abs(dz) / (r > 0.0 ? r : 1.0);
        }
        for (std::size_t q = 0; q < m; ++q) {
          if (rb[q] < 0.0) continue;
          const std::size_t kd = std::min(n_delta - 1, static_cast<std::size_t>(rb[q] * inv_dd));
          const double c = rb[q] > 0.0 ? cb[q] : 1.0;
          ++h[kd * n_half + angle(c)];
        }
      }
    }
    local[static_cast<std::size_t>(omp_get_thread_num())] = std::move(h);
  }
  std::vector<std::uint64_t> total(bins, 0);
  for (const auto& h : local) {
    if (h.empty()) continue;
    for (std::size_t b = 0; b < bins; ++b) total[b] += h[b];
  }
  return total;
}

std::vector<double> random_pair_reference(const Cylinder& cyl, std::size_t n_delta,
                                          std::size_t n_theta, double delta_max, double n_pairs) {
  const double R = cyl.radius, H = cyl.height;
  const double V = cyl.volume();
  auto lens = [R](double rho) {
    if (rho >= 2 * R) return 0.0;
    return 2 * R * R * std::acos(rho / (2 * R)) - 0.5 * rho * std::sqrt(4 * R * R - rho * rho);
  };
  // f(delta, theta) delta^2 sin(theta), the density per unit delta and theta after the phi
  // integral.
  auto integrand = [&](double d, double t) {
    const double s = std::sin(t), c = std::abs(std::cos(t));
    return 2 * std::numbers::pi * lens(d * s) * std::max(0.0, H - d * c) * d * d * s / (V * V);
  };
  const double dd = delta_max / static_cast<double>(n_delta);
  const double dt = std::numbers::pi / static_cast<double>(n_theta);
  constexpr int kSub = 4;
  std::vector<double> ref(n_delta * n_theta, 0.0);
  for (std::size_t a = 0; a < n_delta; ++a) {
    for (std::size_t b = 0; b < n_theta; ++b) {
      double sum = 0.0;
      for (int sa = 0; sa < kSub; ++sa) {
        const double d0 = (static_cast<double>(a) + static_cast<double>(sa) / kSub) * dd;
        const double hd = 0.5 * dd / kSub;
        for (int sb = 0; sb < kSub; ++sb) {
          const double t0 = (static_cast<double>(b) + static_cast<double>(sb) / kSub) * dt;
          const double ht = 0.5 * dt / kSub;
          for (std::size_t p = 0; p < kGaussX.size(); ++p) {
            for (std::size_t q = 0; q < kGaussX.size(); ++q) {
              sum += kGaussW[p] * kGaussW[q] *
                     integrand(d0 + hd * (1 + kGaussX[p]), t0 + ht * (1 + kGaussX[q])) * hd * ht;
            }
          }
        }
      }
      ref[a * n_theta + b] = n_pairs * sum;
    }
  }
  return ref;
}

CorrelationMap damage_correlation(std::span<const Vec3> points, const Cylinder& cyl,
                                  const CorrelationOptions& o) {
  if (o.n_theta < 2 || o.n_theta % 2 != 0) throw std::invalid_argument("n_theta must be even");
  CorrelationMap m;
  m.n_delta = o.n_delta;
  m.n_theta = o.n_theta;
  m.cylinder = cyl;
  m.delta_max = o.delta_max > 0 ? o.delta_max
                                : std::sqrt(4 * cyl.radius * cyl.radius + cyl.height * cyl.height);
  m.d_delta = m.delta_max / static_cast<double>(m.n_delta);
  m.d_theta = std::numbers::pi / static_cast<double>(m.n_theta);
  m.n_points = points.size();
  m.n_pairs = m.n_points > 1 ? m.n_points * (m.n_points - 1) / 2 : 0;
  const std::size_t half = m.n_theta / 2;
  const auto folded = folded_pair_histogram(points, m.n_delta, half, m.delta_max, o.threads);
  const std::size_t bins = m.n_delta * m.n_theta;
  m.count.assign(bins, 0.0);
  for (std::size_t a = 0; a < m.n_delta; ++a) {
    for (std::size_t k = 0; k < half; ++k) {
      const double v = 0.5 * static_cast<double>(folded[a * half + k]);
      m.count[a * m.n_theta + k] = v;                    // theta in [k, k+1) dtheta
      m.count[a * m.n_theta + (m.n_theta - 1 - k)] = v;  // and its mirror pi - theta
    }
  }
  m.reference =
      random_pair_reference(cyl, m.n_delta, m.n_theta, m.delta_max, static_cast<double>(m.n_pairs));
  m.density.assign(bins, 0.0);
  m.normalised.assign(bins, std::numeric_limits<double>::quiet_NaN());
  const double np = static_cast<double>(m.n_pairs);
  for (std::size_t b = 0; b < bins; ++b) {
    if (np > 0) m.density[b] = m.count[b] / (np * m.d_delta * m.d_theta);
    if (m.reference[b] > 1e-9 * np && np > 0) m.normalised[b] = m.count[b] / m.reference[b];
  }
  return m;
}

AngularSignature angular_signature(const CorrelationMap& m, double delta_lo, double delta_hi) {
  AngularSignature s;
  s.delta_lo = delta_lo;
  s.delta_hi = delta_hi;
  const std::size_t half = m.n_theta / 2;
  std::vector<double> c(half, 0.0), r(half, 0.0);
  for (std::size_t a = 0; a < m.n_delta; ++a) {
    const double centre = (static_cast<double>(a) + 0.5) * m.d_delta;
    if (centre < delta_lo || centre > delta_hi) continue;
    for (std::size_t k = 0; k < m.n_theta; ++k) {
      const std::size_t f = k < half ? k : m.n_theta - 1 - k;
      c[f] += m.count[a * m.n_theta + k];
      r[f] += m.reference[a * m.n_theta + k];
    }
  }
  double call = 0, rall = 0;
  for (std::size_t k = 0; k < half; ++k) {
    call += c[k];
    rall += r[k];
  }
  s.pairs = call;
  if (!(call > 0) || !(rall > 0)) return s;
  const double g_all = call / rall;
  const double deg = std::numbers::pi / 180.0;
  auto sector = [&](double lo, double hi) {
    double cs = 0, rs = 0;
    for (std::size_t k = 0; k < half; ++k) {
      const double t = (static_cast<double>(k) + 0.5) * m.d_theta;
      if (t >= lo * deg && t <= hi * deg) {
        cs += c[k];
        rs += r[k];
      }
    }
    return rs > 0 ? cs / rs / g_all : std::numeric_limits<double>::quiet_NaN();
  };
  s.theta.resize(half);
  s.g.resize(half);
  double best = -1.0;
  for (std::size_t k = 0; k < half; ++k) {
    s.theta[k] = (static_cast<double>(k) + 0.5) * m.d_theta;
    s.g[k] = r[k] > 0 ? c[k] / r[k] / g_all : 0.0;
    if (s.g[k] > best) {
      best = s.g[k];
      s.theta_peak = s.theta[k];
    }
  }
  s.strength = best - 1.0;
  s.diagonal = sector(30, 60);
  s.horizontal = sector(75, 90);
  s.vertical = sector(0, 20);
  s.ok = true;
  return s;
}

}  // namespace cgdem::analysis

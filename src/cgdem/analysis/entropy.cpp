#include "cgdem/analysis/entropy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "cgdem/analysis/compression_frame.hpp"

namespace cgdem::analysis {

double rectangle_disk_area(double x0, double x1, double y0, double y1, double radius) {
  const double r = radius;
  const double a = std::max(x0, -r), b = std::min(x1, r);
  if (!(a < b) || !(y0 < y1)) return 0.0;
  // (r - x)(r + x) rather than r^2 - x^2: no cancellation near the rim.
  auto s = [r](double x) { return std::sqrt(std::max(0.0, (r - x) * (r + x))); };
  // Antiderivative of sqrt(R^2 - x^2); atan2 rather than asin(x / r), whose
  // slope is infinite at the rim (an error of 1e-8 there from one rounding).
  auto F = [r, &s](double x) {
    const double h = s(x);
    return 0.5 * (x * h + r * r * std::atan2(x, h));
  };
  // Between breakpoints the top edge is y1 or s(x), the bottom edge y0 or -s(x).
  std::vector<double> xs{a, b};
  for (double y : {y0, y1}) {
    if (std::abs(y) < r) {
      const double w = std::sqrt(r * r - y * y);
      for (double x : {-w, w}) {
        if (x > a && x < b) xs.push_back(x);
      }
    }
  }
  std::sort(xs.begin(), xs.end());
  double area = 0.0;
  for (std::size_t k = 0; k + 1 < xs.size(); ++k) {
    const double u = xs[k], v = xs[k + 1];
    if (!(u < v)) continue;
    const double m = 0.5 * (u + v);
    const double sm = s(m);
    const double top = std::min(y1, sm), bottom = std::max(y0, -sm);
    if (top <= bottom) continue;
    const double arc = F(v) - F(u);  // integral of s over [u, v]
    area += (y1 < sm ? y1 * (v - u) : arc) - (y0 > -sm ? y0 * (v - u) : -arc);
  }
  return area;
}

std::vector<double> cell_probabilities(const Cylinder& cyl, const EntropyGrid& g, double clamp) {
  const double r = cyl.radius;
  const double hz = cyl.height / g.nz, lo = clamp, hi = cyl.height - clamp;
  if (!(hi > lo)) throw std::invalid_argument("the clamped layers leave no free part");
  const double hx = 2 * r / g.nx, hy = 2 * r / g.ny;
  std::vector<double> p(g.size(), 0.0);
  const double disk = std::numbers::pi * r * r;
  for (int iy = 0; iy < g.ny; ++iy) {
    for (int ix = 0; ix < g.nx; ++ix) {
      double a = rectangle_disk_area(-r + ix * hx, -r + (ix + 1) * hx, -r + iy * hy,
                                     -r + (iy + 1) * hy, r);
      // A cell that only touches the circle (at a corner, up to rounding) is outside.
      if (a < 1e-12 * hx * hy) a = 0.0;
      a /= disk;
      for (int iz = 0; iz < g.nz; ++iz) {
        // The share of the layer's height inside [lo, hi].
        const double f =
            std::max(0.0, std::min(hi, (iz + 1) * hz) - std::max(lo, iz * hz)) / (hi - lo);
        p[static_cast<std::size_t>(ix + g.nx * (iy + g.ny * iz))] = a * (f < 1e-12 ? 0.0 : f);
      }
    }
  }
  return p;
}

std::size_t cell_index(const Vec3& r, const Cylinder& cyl, const EntropyGrid& g) {
  const double R = cyl.radius;
  double x = r.x, y = r.y;
  const double rho = std::hypot(x, y);
  if (rho > R) {
    // Just inside the circle, so the cell it lands in has a non-zero share of the disk.
    const double f = R / rho * (1.0 - 1e-12);
    x *= f;
    y *= f;
  }
  auto bin = [](double u, double lo, double width, int n) {
    const double k = std::floor((u - lo) / width);
    return static_cast<std::size_t>(std::clamp(k, 0.0, static_cast<double>(n - 1)));
  };
  const std::size_t ix = bin(x, -R, 2 * R / g.nx, g.nx);
  const std::size_t iy = bin(y, -R, 2 * R / g.ny, g.ny);
  const std::size_t iz = bin(r.z, 0.0, cyl.height / g.nz, g.nz);
  return ix + static_cast<std::size_t>(g.nx) * (iy + static_cast<std::size_t>(g.ny) * iz);
}

double expected_entropy_sum(std::span<const double> p, std::size_t n) {
  if (n < 2) return 0.0;
  const double dn = static_cast<double>(n);
  const double lg_n1 = std::lgamma(dn + 1.0);
  double total = 0.0;
  for (double pi : p) {
    if (pi <= 0.0) continue;
    if (pi >= 1.0) continue;  // every break in this cell: q ln q = 0
    // E[f(K)], f(k) = -(k/n) ln(k/n), K ~ Bin(n, p): sum over mean +- 12 sd (the rest < 1e-30).
    const double mean = dn * pi, sd = std::sqrt(dn * pi * (1.0 - pi));
    const auto k0 = static_cast<std::size_t>(std::max(1.0, std::floor(mean - 12.0 * sd - 5.0)));
    const auto k1 = static_cast<std::size_t>(std::min(dn, std::ceil(mean + 12.0 * sd + 5.0)));
    const double lp = std::log(pi), lq = std::log1p(-pi);
    double e = 0.0;
    for (std::size_t k = k0; k <= k1; ++k) {
      const double dk = static_cast<double>(k);
      const double log_pmf =
          lg_n1 - std::lgamma(dk + 1.0) - std::lgamma(dn - dk + 1.0) + dk * lp + (dn - dk) * lq;
      const double q = dk / dn;
      e += std::exp(log_pmf) * (-q * std::log(q));
    }
    total += e;
  }
  return total;
}

double entropy_sum(std::span<const std::size_t> cells, std::size_t n_cells) {
  if (cells.empty()) return 0.0;
  std::vector<std::size_t> count(n_cells, 0);
  for (std::size_t c : cells) ++count[c];
  const double n = static_cast<double>(cells.size());
  double s = 0.0;
  for (std::size_t k : count) {
    if (k == 0) continue;
    const double q = static_cast<double>(k) / n;
    s -= q * std::log(q);
  }
  return s;
}

std::vector<EntropyWindow> configuration_entropy(std::span<const Vec3> positions,
                                                 std::span<const double> strains,
                                                 const Cylinder& cyl, double strain_end,
                                                 const EntropyOptions& o) {
  if (o.windows < 1) throw std::invalid_argument("entropy needs at least one strain window");
  if (positions.size() != strains.size())
    throw std::invalid_argument("positions and strains differ in size");
  double top = std::max(strain_end, 0.0);
  for (double e : strains) top = std::max(top, e);
  const std::vector<double> p = cell_probabilities(cyl, o.grid, o.clamp);
  const CompressionFrame frame{cyl.height, o.clamp};
  const auto nw = static_cast<std::size_t>(o.windows);
  std::vector<std::vector<std::size_t>> cells(nw);
  const double width = top > 0 ? top / static_cast<double>(nw) : 1.0;
  for (std::size_t b = 0; b < positions.size(); ++b) {
    const double e = strains[b];
    Vec3 r = positions[b];
    if (o.frame == EntropyFrame::affine) r.z = frame.reference_z(r.z, e);
    // Breaks of bonds across a clamp boundary sit up to ~D/2 inside the clamp.
    r.z = std::clamp(r.z, o.clamp, cyl.height - o.clamp);
    const auto w = std::min(nw - 1, static_cast<std::size_t>(std::max(0.0, std::floor(e / width))));
    cells[w].push_back(cell_index(r, cyl, o.grid));
  }
  std::vector<EntropyWindow> out(nw);
  for (std::size_t w = 0; w < nw; ++w) {
    EntropyWindow& x = out[w];
    x.strain_lo = static_cast<double>(w) * width;
    x.strain_hi = static_cast<double>(w + 1) * width;
    x.n_breaks = cells[w].size();
    std::vector<std::size_t> sorted = cells[w];
    std::sort(sorted.begin(), sorted.end());
    x.occupied_cells =
        static_cast<std::size_t>(std::unique(sorted.begin(), sorted.end()) - sorted.begin());
    x.sum = entropy_sum(cells[w], o.grid.size());
    x.s0 = expected_entropy_sum(p, x.n_breaks);
    x.entropy = x.s0 > 0 ? x.sum / x.s0 : std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

}  // namespace cgdem::analysis

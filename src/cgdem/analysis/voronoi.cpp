#include "cgdem/analysis/voronoi.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <voro++/voro++.hh>

namespace cgdem::analysis {

VoronoiCells radical_voronoi(std::span<const Vec3> centres, std::span<const double> radii,
                             const VoronoiBox& box) {
  if (centres.size() != radii.size())
    throw std::invalid_argument("centres and radii differ in size");
  const std::size_t n = centres.size();
  VoronoiCells out;
  out.volume.assign(n, 0.0);
  out.computed.assign(n, 0);
  out.offsets.assign(n + 1, 0);
  if (n == 0) return out;
  const Vec3 l = box.hi - box.lo;
  if (!(l.x > 0 && l.y > 0 && l.z > 0)) throw std::invalid_argument("empty Voronoi container");
  // Voro++ is fastest with about five particles per block.
  const double scale = std::cbrt(static_cast<double>(n) / 5.0 / (l.x * l.y * l.z));
  auto blocks = [scale](double len) {
    return std::max(1, static_cast<int>(std::lround(len * scale)));
  };
  voro::container_poly con(box.lo.x, box.hi.x, box.lo.y, box.hi.y, box.lo.z, box.hi.z, blocks(l.x),
                           blocks(l.y), blocks(l.z), box.periodic_x, box.periodic_y, box.periodic_z,
                           8);
  for (std::size_t i = 0; i < n; ++i) {
    con.put(static_cast<int>(i), centres[i].x, centres[i].y, centres[i].z, radii[i]);
  }
  std::vector<std::vector<int>> nb(n);
  voro::c_loop_all loop(con);
  voro::voronoicell_neighbor cell;
  if (loop.start()) {
    do {
      if (con.compute_cell(cell, loop)) {
        const auto i = static_cast<std::size_t>(loop.pid());
        out.volume[i] = cell.volume();
        out.computed[i] = 1;
        cell.neighbors(nb[i]);
      }
    } while (loop.inc());
  }
  for (std::size_t i = 0; i < n; ++i) out.offsets[i + 1] = out.offsets[i] + nb[i].size();
  out.neighbours.reserve(out.offsets[n]);
  for (auto& v : nb) out.neighbours.insert(out.neighbours.end(), v.begin(), v.end());
  return out;
}

LocalPacking local_packing(const Snapshot& s, const LocalPackingOptions& o) {
  LocalPacking out;
  out.step = s.step;
  out.strain = s.strain;
  const std::size_t n = s.position.size();
  out.n_particles = n;
  if (n == 0) return out;
  VoronoiBox box;
  box.lo = box.hi = s.position[0];
  for (const Vec3& r : s.position) {
    box.lo = {std::min(box.lo.x, r.x), std::min(box.lo.y, r.y), std::min(box.lo.z, r.z)};
    box.hi = {std::max(box.hi.x, r.x), std::max(box.hi.y, r.y), std::max(box.hi.z, r.z)};
  }
  const Vec3 m{o.margin, o.margin, o.margin};
  box.lo -= m;
  box.hi += m;
  std::vector<double> radii(n);
  for (std::size_t i = 0; i < n; ++i) radii[i] = 0.5 * s.diameter[i];
  const VoronoiCells cells = radical_voronoi(s.position, radii, box);
  // Rule 2: the free surface beads (cells on the container walls; the clamped
  // beads on the end faces are rule 1's), then shells of their face neighbours.
  std::vector<std::uint8_t> surface(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (s.family[i] != 0) continue;
    for (std::size_t k = cells.offsets[i]; k < cells.offsets[i + 1]; ++k) {
      if (cells.neighbours[k] < 0) surface[i] = 1;
    }
  }
  for (int shell = 0; shell < o.surface_shells; ++shell) {
    std::vector<std::uint8_t> next = surface;
    for (std::size_t i = 0; i < n; ++i) {
      if (surface[i]) continue;
      for (std::size_t k = cells.offsets[i]; k < cells.offsets[i + 1]; ++k) {
        const int j = cells.neighbours[k];
        if (j >= 0 && surface[static_cast<std::size_t>(j)]) next[i] = 1;
      }
    }
    surface.swap(next);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (s.family[i] != 0) {
      ++out.n_clamped;
      continue;
    }
    if (!cells.computed[i] || !(cells.volume[i] > 0.0)) {
      ++out.n_failed;
      continue;
    }
    if (surface[i]) {
      ++out.n_surface;
      continue;
    }
    bool clamped = false;
    for (std::size_t k = cells.offsets[i]; k < cells.offsets[i + 1]; ++k) {
      const int j = cells.neighbours[k];
      if (j >= 0 && s.family[static_cast<std::size_t>(j)] != 0) clamped = true;
    }
    if (clamped) {
      ++out.n_next_to_clamped;
      continue;
    }
    const double d = s.diameter[i];
    out.id.push_back(s.id[i]);
    out.phi.push_back(std::numbers::pi / 6.0 * d * d * d / cells.volume[i]);
  }
  return out;
}

Distribution distribution(std::span<const double> values) {
  Distribution d;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  d.value.assign(values.begin(), values.end());
  std::sort(d.value.begin(), d.value.end());
  const std::size_t n = d.value.size();
  if (n == 0) {
    d.median = d.mean = d.q25 = d.q75 = nan;
    return d;
  }
  d.ccdf.resize(n);
  for (std::size_t k = 0; k < n; ++k)
    d.ccdf[k] = static_cast<double>(n - k) / static_cast<double>(n);
  auto quantile = [&](double q) {
    const double pos = q * static_cast<double>(n - 1);
    const auto a = static_cast<std::size_t>(std::floor(pos));
    const std::size_t b = std::min(n - 1, a + 1);
    return d.value[a] + (pos - static_cast<double>(a)) * (d.value[b] - d.value[a]);
  };
  d.median = quantile(0.5);
  d.q25 = quantile(0.25);
  d.q75 = quantile(0.75);
  double sum = 0.0;
  for (double v : d.value) sum += v;
  d.mean = sum / static_cast<double>(n);
  return d;
}

DilatancyTrend dilatancy_trend(std::span<const double> strains, std::span<const double> medians,
                               double threshold) {
  DilatancyTrend t;
  t.threshold = threshold;
  std::vector<double> x, y;
  for (std::size_t k = 0; k < std::min(strains.size(), medians.size()); ++k) {
    if (std::isfinite(medians[k])) {
      x.push_back(strains[k]);
      y.push_back(medians[k]);
    }
  }
  t.n_snapshots = x.size();
  if (x.size() < 2) {
    t.message = fmt::format("needs the median phi_l at two snapshots or more, has {}", x.size());
    return t;
  }
  const auto n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    mx += x[k];
    my += y[k];
  }
  mx /= n;
  my /= n;
  double sxx = 0, sxy = 0, syy = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    sxx += (x[k] - mx) * (x[k] - mx);
    sxy += (x[k] - mx) * (y[k] - my);
    syy += (y[k] - my) * (y[k] - my);
  }
  if (!(sxx > 0)) {
    t.message = "all snapshots at the same strain";
    return t;
  }
  t.slope = sxy / sxx;
  const double ssr = std::max(0.0, syy - t.slope * sxy);
  t.slope_stderr = x.size() > 2 ? std::sqrt(ssr / ((n - 2) * sxx)) : 0.0;
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  t.change = t.slope * (*hi - *lo);
  t.sign = t.change < -threshold ? "dilatant" : (t.change > threshold ? "compactant" : "none");
  t.ok = true;
  t.message = fmt::format("least-squares slope of the median phi_l over {} snapshots", x.size());
  return t;
}

}  // namespace cgdem::analysis

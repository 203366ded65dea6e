#include "cgdem/prepare/bonding.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "cgdem/core/error.hpp"
#include "cgdem/law/griffith.hpp"
#include "cgdem/neighbor/cell_grid.hpp"

namespace cgdem {

namespace {

/// A pair i < j and its surface gap.
struct Gap {
  std::uint32_t i;
  std::uint32_t j;
  double gap;
};

/// delta_n = |r_i - r_j| - (D_i + D_j)/2 (docs/model.md section 3), computed the
/// same way by both searches so that they agree bit for bit.
double surface_gap(const Particles& p, std::size_t i, std::size_t j) {
  return norm(p.position[i] - p.position[j]) - 0.5 * (p.diameter[i] + p.diameter[j]);
}

/// Calls f(i, j) for every pair i < j whose centres may be closer than
/// (D_i + D_j)/2 + cutoff, by a cell grid (cells of D_max + cutoff, no
/// periodicity); f must test the gap itself. Pairs come in increasing i,
/// but j is not sorted.
template <class F>
void for_candidate_pairs(const Particles& p, double cutoff, F&& f) {
  const std::size_t n = p.size();
  if (n < 2) return;
  Vec3 lo = p.position[0];
  Vec3 hi = p.position[0];
  double d_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& r = p.position[i];
    lo = {std::min(lo.x, r.x), std::min(lo.y, r.y), std::min(lo.z, r.z)};
    hi = {std::max(hi.x, r.x), std::max(hi.y, r.y), std::max(hi.z, r.z)};
    d_max = std::max(d_max, p.diameter[i]);
  }
  // A little more than the largest reach, so that rounding cannot lose a pair.
  const double reach = (d_max + std::max(cutoff, 0.0)) * (1.0 + 1e-9) + 1e-12;
  // At most ~4 N cells, however spread out the beads are.
  const double volume = (hi.x - lo.x + reach) * (hi.y - lo.y + reach) * (hi.z - lo.z + reach);
  const double edge = std::max(reach, std::cbrt(volume / (4.0 * static_cast<double>(n))));
  const auto cells_along = [&](double extent) {
    return std::max(1, static_cast<int>(std::floor(extent / edge)) + 1);
  };
  CellGrid grid(cells_along(hi.x - lo.x), cells_along(hi.y - lo.y), cells_along(hi.z - lo.z));
  const double inv_edge = 1.0 / edge;
  grid.bin(p.position, lo, inv_edge);
  for (std::uint32_t i = 0; i < n; ++i) {
    grid.for_each_near(i, [&](std::uint32_t j) {
      if (j > i) f(i, j);
    });
  }
}

/// Every pair with gap < cutoff, sorted by (i, j).
std::vector<Gap> gaps_below(const Particles& p, double cutoff) {
  std::vector<Gap> out;
  for_candidate_pairs(p, cutoff, [&](std::uint32_t i, std::uint32_t j) {
    const double gap = surface_gap(p, i, j);
    if (gap < cutoff) out.push_back({i, j, gap});
  });
  std::sort(out.begin(), out.end(),
            [](const Gap& a, const Gap& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
  return out;
}

Bond make_bond(const Particles& p, std::uint32_t i, std::uint32_t j, double gap,
               double bond_diameter, CapHeightRule cap_rule) {
  Bond b;
  b.i = i;
  b.j = j;
  b.rest_gap = gap;
  b.length = bond_length(gap, p.diameter[i], p.diameter[j], bond_diameter, cap_rule);
  b.s_b = {};
  b.intact = true;
  return b;
}

}  // namespace

Bonds bond_pairs(const Particles& particles, double cutoff, double bond_diameter,
                 CapHeightRule cap_rule) {
  const std::vector<Gap> gaps = gaps_below(particles, cutoff);
  Bonds bonds;
  bonds.reserve(gaps.size());
  for (const Gap& g : gaps) {
    bonds.push_back(make_bond(particles, g.i, g.j, g.gap, bond_diameter, cap_rule));
  }
  return bonds;
}

Bonds bond_pairs_brute_force(const Particles& particles, double cutoff, double bond_diameter,
                             CapHeightRule cap_rule) {
  Bonds bonds;
  const std::size_t n = particles.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double gap = surface_gap(particles, i, j);
      if (gap < cutoff) {
        bonds.push_back(make_bond(particles, static_cast<std::uint32_t>(i),
                                  static_cast<std::uint32_t>(j), gap, bond_diameter, cap_rule));
      }
    }
  }
  return bonds;
}

double cutoff_for_mean_z(const Particles& particles, double target_z) {
  const std::size_t n = particles.size();
  if (n < 2) throw InputError("bond cutoff for a target Z: the sample has fewer than 2 particles");
  if (!(target_z >= 0.0)) {
    throw InputError(
        fmt::format("bond cutoff for a target Z: Z = {} must be non-negative", target_z));
  }
  constexpr double kMaxCutoff = 1.0;
  std::vector<double> g;
  for (const Gap& x : gaps_below(particles, kMaxCutoff)) g.push_back(x.gap);
  std::sort(g.begin(), g.end());
  // Z = 2 n_bonds / N: the cutoff must let exactly k pairs through, i.e. lie
  // in (g[k-1], g[k]] (g sorted; "gap < cutoff" bonds), and in [0, 1].
  const double wanted = target_z * static_cast<double>(n) / 2.0;
  const auto k = static_cast<std::size_t>(std::llround(wanted));
  const auto fail = [&](const char* why) {
    throw InputError(fmt::format(
        "bond cutoff for a target Z = {}: not reachable with a cutoff in [0, {}] ({}; "
        "cutoff 0 gives Z = {:.3f}, cutoff {} gives Z = {:.3f})",
        target_z, kMaxCutoff, why,
        2.0 * static_cast<double>(std::lower_bound(g.begin(), g.end(), 0.0) - g.begin()) /
            static_cast<double>(n),
        kMaxCutoff, 2.0 * static_cast<double>(g.size()) / static_cast<double>(n)));
  };
  if (k > g.size()) fail("too many bonds wanted");
  const double below = k == 0 ? -std::numeric_limits<double>::infinity() : g[k - 1];
  const double above = k == g.size() ? kMaxCutoff : g[k];
  if (above <= 0.0 && k < g.size()) fail("too few bonds wanted: more pairs overlap");
  if (!(below < above)) fail("equal gaps");
  double cutoff = k == 0 ? 0.0 : 0.5 * (below + above);
  if (k == g.size()) cutoff = kMaxCutoff;
  cutoff = std::clamp(cutoff, 0.0, kMaxCutoff);
  // The midpoint rounds into the interval, but make sure of it.
  if (!(cutoff > below && cutoff <= above)) fail("no representable cutoff");
  return cutoff;
}

}  // namespace cgdem

#include "cgdem/analysis/profiles.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

namespace cgdem::analysis {

namespace {

std::size_t layer_of(double z0, double height, std::size_t n_bins) {
  const double k = std::floor(z0 / height * static_cast<double>(n_bins));
  return static_cast<std::size_t>(std::clamp(k, 0.0, static_cast<double>(n_bins - 1)));
}

std::unordered_map<std::uint32_t, std::int32_t> bonds_by_id(const Snapshot& s) {
  std::unordered_map<std::uint32_t, std::int32_t> m;
  m.reserve(s.id.size());
  for (std::size_t i = 0; i < s.id.size(); ++i) m.emplace(s.id[i], s.bonds[i]);
  return m;
}

}  // namespace

Profile vertical_profile(const Snapshot& s, const Snapshot* ref, const CompressionFrame& frame,
                         std::size_t n_bins) {
  const double height = frame.height;
  if (n_bins == 0 || !(height > 0))
    throw std::invalid_argument("profile needs layers and a height");
  Profile p;
  p.step = s.step;
  p.strain = s.strain;
  p.bins.resize(n_bins);
  for (std::size_t k = 0; k < n_bins; ++k) {
    p.bins[k].z0_lo = height * static_cast<double>(k) / static_cast<double>(n_bins);
    p.bins[k].z0_hi = height * static_cast<double>(k + 1) / static_cast<double>(n_bins);
  }
  std::unordered_map<std::uint32_t, std::int32_t> z_ref;
  if (ref) z_ref = bonds_by_id(*ref);
  std::vector<double> sz(n_bins, 0), sdz(n_bins, 0), su(n_bins, 0), sres(n_bins, 0);
  for (std::size_t i = 0; i < s.id.size(); ++i) {
    const double z0 = s.position0[i].z;
    const std::size_t k = layer_of(z0, height, n_bins);
    const double uz = s.position[i].z - z0;
    ++p.bins[k].n;
    sz[k] += s.bonds[i];
    if (ref) {
      const auto it = z_ref.find(s.id[i]);
      if (it != z_ref.end()) sdz[k] += s.bonds[i] - it->second;
    }
    su[k] += uz;
    sres[k] += uz - frame.uniform_uz(z0, s.strain);
  }
  for (std::size_t k = 0; k < n_bins; ++k) {
    if (p.bins[k].n == 0) continue;
    const auto c = static_cast<double>(p.bins[k].n);
    p.bins[k].mean_z = sz[k] / c;
    p.bins[k].mean_dz = sdz[k] / c;
    p.bins[k].mean_uz = su[k] / c;
    p.bins[k].mean_uz_residual = sres[k] / c;
  }
  return p;
}

CoordinationMap coordination_map(const Snapshot& anchor, std::span<const BreakRecord> breaks,
                                 std::span<const double> levels, double height,
                                 std::size_t n_bins) {
  if (n_bins == 0 || !(height > 0))
    throw std::invalid_argument("profile needs layers and a height");
  CoordinationMap m;
  m.strains.assign(levels.begin(), levels.end());
  m.z0_edges.resize(n_bins + 1);
  for (std::size_t k = 0; k <= n_bins; ++k) {
    m.z0_edges[k] = height * static_cast<double>(k) / static_cast<double>(n_bins);
  }
  std::unordered_map<std::uint32_t, std::size_t> layer;
  layer.reserve(anchor.id.size());
  std::vector<double> count(n_bins, 0.0), sum(n_bins, 0.0);
  for (std::size_t i = 0; i < anchor.id.size(); ++i) {
    const std::size_t k = layer_of(anchor.position0[i].z, height, n_bins);
    layer.emplace(anchor.id[i], k);
    count[k] += 1;
    sum[k] += anchor.bonds[i];
  }
  // Back to Z(0): add the breaks the anchor has already seen.
  std::vector<std::size_t> order(breaks.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return breaks[a].strain < breaks[b].strain;
  });
  for (const BreakRecord& b : breaks) {
    if (b.step > anchor.step) continue;
    for (std::uint32_t id : {b.id_i, b.id_j}) {
      const auto it = layer.find(id);
      if (it != layer.end()) sum[it->second] += 1;
    }
  }
  m.mean_z.assign(levels.size() * n_bins, 0.0);
  std::size_t next = 0;
  for (std::size_t l = 0; l < levels.size(); ++l) {
    while (next < order.size() && breaks[order[next]].strain <= levels[l]) {
      const BreakRecord& b = breaks[order[next]];
      for (std::uint32_t id : {b.id_i, b.id_j}) {
        const auto it = layer.find(id);
        if (it != layer.end())
          sum[it->second] -= 1;
        else
          ++m.unknown_ids;
      }
      ++next;
    }
    for (std::size_t k = 0; k < n_bins; ++k) {
      m.mean_z[l * n_bins + k] = count[k] > 0 ? sum[k] / count[k] : 0.0;
    }
  }
  return m;
}

std::vector<SectionBead> cross_section(const Snapshot& s, const Snapshot& ref,
                                       const CompressionFrame& frame, double half_width) {
  const auto z_ref = bonds_by_id(ref);
  std::vector<SectionBead> out;
  for (std::size_t i = 0; i < s.id.size(); ++i) {
    if (std::abs(s.position[i].y) > half_width) continue;
    SectionBead b;
    b.id = s.id[i];
    b.x = s.position[i].x;
    b.y = s.position[i].y;
    b.z = s.position[i].z;
    b.x0 = s.position0[i].x;
    b.z0 = s.position0[i].z;
    b.diameter = s.diameter[i];
    b.family = s.family[i];
    b.bonds = s.bonds[i];
    const auto it = z_ref.find(s.id[i]);
    b.d_bonds = it != z_ref.end() ? s.bonds[i] - it->second : 0;
    b.uz_residual = (b.z - b.z0) - frame.uniform_uz(b.z0, s.strain);
    out.push_back(b);
  }
  return out;
}

}  // namespace cgdem::analysis

#include "cgdem/sim/particle_order.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace cgdem {

void sort_spatially(Particles& p, Bonds& bonds, ParticleOrder rule) {
  const std::size_t n = p.size();
  if (n == 0) return;
  Vec3 lo = p.position[0];
  Vec3 hi = lo;
  for (const auto& r : p.position) {
    lo = {std::min(lo.x, r.x), std::min(lo.y, r.y), std::min(lo.z, r.z)};
    hi = {std::max(hi.x, r.x), std::max(hi.y, r.y), std::max(hi.z, r.z)};
  }
  auto spread = [](std::uint64_t v) {  // 21 bits -> every third bit
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
  };
  // Slabs: the axes from the longest extent to the shortest (ties: z, y, x).
  const Vec3 e = hi - lo;
  const std::array<double, 3> ext{e.x, e.y, e.z};
  std::array<int, 3> axes{2, 1, 0};
  std::stable_sort(axes.begin(), axes.end(), [&ext](int a, int b) {
    return ext[static_cast<std::size_t>(a)] > ext[static_cast<std::size_t>(b)];
  });
  std::vector<std::uint64_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 r = p.position[i] - lo;
    const std::array<double, 3> c{r.x, r.y, r.z};
    const auto cell = [&c](int axis) {  // 21 bits per axis
      return static_cast<std::uint64_t>(c[static_cast<std::size_t>(axis)]) & 0x1fffff;
    };
    key[i] = rule == ParticleOrder::slabs
                 ? cell(axes[0]) << 42 | cell(axes[1]) << 21 | cell(axes[2])
                 : spread(cell(0)) | spread(cell(1)) << 1 | spread(cell(2)) << 2;
  }
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
  std::stable_sort(order.begin(), order.end(),
                   [&key](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
  p.permute(order);
  std::vector<std::uint32_t> new_index(n);
  for (std::size_t k = 0; k < n; ++k) new_index[order[k]] = static_cast<std::uint32_t>(k);
  for (auto& b : bonds) {
    const std::uint32_t a = new_index[b.i];
    const std::uint32_t c = new_index[b.j];
    b.i = std::min(a, c);
    b.j = std::max(a, c);
  }
  std::sort(bonds.begin(), bonds.end(),
            [](const Bond& x, const Bond& y) { return x.i != y.i ? x.i < y.i : x.j < y.j; });
}

}  // namespace cgdem

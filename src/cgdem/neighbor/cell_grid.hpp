#pragma once
/// \file cell_grid.hpp
/// Particles binned into a box of cells, and the search of the particles in
/// the cells around one: the neighbour search of the pair list, the bonding
/// and the packing. Each chooses its cells (their size, and which particle
/// goes where); the grid keeps the members of every cell in ascending order
/// and visits the cells around a cell in ascending order, each once, so that
/// a search visits its candidates in an order that depends only on the bins.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "cgdem/core/vec3.hpp"

namespace cgdem {

class CellGrid {
 public:
  CellGrid() = default;
  /// nx * ny * nz cells; cell (x, y, z) is number (z ny + y) nx + x. A
  /// periodic axis wraps around (its first and last cells are neighbours).
  CellGrid(int nx, int ny, int nz, bool periodic_x = false, bool periodic_y = false)
      : nx_(nx), ny_(ny), nz_(nz), periodic_x_(periodic_x), periodic_y_(periodic_y) {}

  [[nodiscard]] int nx() const noexcept { return nx_; }
  [[nodiscard]] int ny() const noexcept { return ny_; }
  [[nodiscard]] int nz() const noexcept { return nz_; }
  [[nodiscard]] std::size_t cells() const noexcept {
    return static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) *
           static_cast<std::size_t>(nz_);
  }
  [[nodiscard]] int index(int cx, int cy, int cz) const noexcept {
    return (cz * ny_ + cy) * nx_ + cx;
  }
  /// The cell along one axis of a coordinate: floor((x - origin) / size),
  /// clamped to [0, cells - 1] in floating point first, so that a far or
  /// non-finite coordinate never overflows the cast.
  [[nodiscard]] static int axis_cell(double x, double origin, double inv_size, int cells) noexcept {
    const double c = (x - origin) * inv_size;
    return c >= 1.0 ? std::min(cells - 1, static_cast<int>(std::min(c, 1e9))) : 0;
  }

  /// Bins the particles 0 .. n - 1, particle i in cell `cell_of[i]`.
  void bin(std::vector<std::int32_t> cell_of) {
    cell_of_ = std::move(cell_of);
    start_.assign(cells() + 1, 0);
    for (const std::int32_t c : cell_of_) ++start_[static_cast<std::size_t>(c) + 1];
    for (std::size_t c = 0; c + 1 < start_.size(); ++c) start_[c + 1] += start_[c];
    ids_.resize(cell_of_.size());
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < cell_of_.size(); ++i)
      ids_[fill[static_cast<std::size_t>(cell_of_[i])]++] = static_cast<std::uint32_t>(i);
  }

  /// Bins points by position: point i in the cell of axis_cell along each
  /// axis, the grid's corner at `lo`, its cells 1 / inv_size wide.
  void bin(std::span<const Vec3> position, const Vec3& lo, double inv_size) {
    std::vector<std::int32_t> cell_of(position.size());
    for (std::size_t i = 0; i < position.size(); ++i) {
      const Vec3& r = position[i];
      cell_of[i] = index(axis_cell(r.x, lo.x, inv_size, nx_), axis_cell(r.y, lo.y, inv_size, ny_),
                         axis_cell(r.z, lo.z, inv_size, nz_));
    }
    bin(std::move(cell_of));
  }

  [[nodiscard]] std::int32_t cell_of(std::uint32_t i) const noexcept { return cell_of_[i]; }

  /// Calls f(j) for every particle j in the cell of particle i and the cells
  /// next to it (i itself included), by ascending cell, then ascending j.
  template <class F>
  void for_each_near(std::uint32_t i, F&& f) const {
    const int c = cell_of_[i];
    const int cx = c % nx_;
    const int cy = (c / nx_) % ny_;
    const int cz = c / (nx_ * ny_);
    std::array<int, 27> near{};
    std::size_t n = 0;
    bool wrapped = false;
    for (int z = std::max(0, cz - 1); z <= std::min(nz_ - 1, cz + 1); ++z) {
      for (int dy = -1; dy <= 1; ++dy) {
        const int y = along(cy + dy, ny_, periodic_y_, wrapped);
        if (y < 0) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = along(cx + dx, nx_, periodic_x_, wrapped);
          if (x >= 0) near[n++] = index(x, y, z);
        }
      }
    }
    // A cell wrapped around a periodic axis breaks the ascending order, and
    // an axis of fewer than three cells meets a cell twice.
    if (wrapped) {
      const auto end = near.begin() + static_cast<std::ptrdiff_t>(n);
      std::sort(near.begin(), end);
      n = static_cast<std::size_t>(std::unique(near.begin(), end) - near.begin());
    }
    for (std::size_t q = 0; q < n; ++q) {
      const auto cc = static_cast<std::size_t>(near[q]);
      for (std::uint32_t k = start_[cc]; k < start_[cc + 1]; ++k) f(ids_[k]);
    }
  }

 private:
  // The cell v along an axis of `cells` cells: wrapped around a periodic
  // one (noting it), or -1 outside a non-periodic one.
  static int along(int v, int cells, bool periodic, bool& wrapped) noexcept {
    if (v >= 0 && v < cells) return v;
    if (!periodic) return -1;
    wrapped = true;
    return (v + cells) % cells;
  }

  int nx_ = 1, ny_ = 1, nz_ = 1;
  bool periodic_x_ = false, periodic_y_ = false;
  std::vector<std::int32_t> cell_of_;
  std::vector<std::uint32_t> start_;  // cell c holds ids_[start_[c] .. start_[c + 1])
  std::vector<std::uint32_t> ids_;
};

}  // namespace cgdem

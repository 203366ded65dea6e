// The cell grid (neighbor/cell_grid.hpp): for_each_near visits every
// particle of the cell and its neighbour cells exactly once, periodic axes
// wrap (also with one or two cells, where a neighbour cell repeats), and the
// visit goes by ascending cell, then ascending particle: the order the
// packing's Gauss-Seidel sweeps depend on.

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "cgdem/neighbor/cell_grid.hpp"

namespace cgdem {
namespace {

struct Case {
  int nx, ny, nz;
  bool px, py;
};

// Whether cells a and b are neighbours (or the same) along one axis of n cells.
bool near_along(int a, int b, int n, bool periodic) {
  const int d = a > b ? a - b : b - a;
  return d <= 1 || (periodic && n - d <= 1);
}

class CellGridVisit : public ::testing::TestWithParam<Case> {};

TEST_P(CellGridVisit, EveryNeighbourOnceInAscendingOrder) {
  const Case g = GetParam();
  CellGrid grid(g.nx, g.ny, g.nz, g.px, g.py);
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(grid.cells()) - 1);
  const std::size_t n = 4 * grid.cells() + 3;
  std::vector<std::int32_t> cell_of(n);
  for (auto& c : cell_of) c = pick(rng);
  grid.bin(cell_of);
  const auto coords = [&](int c) {
    return std::tuple{c % g.nx, (c / g.nx) % g.ny, c / (g.nx * g.ny)};
  };
  for (std::uint32_t i = 0; i < n; ++i) {
    std::vector<std::uint32_t> seen;
    grid.for_each_near(i, [&](std::uint32_t j) { seen.push_back(j); });
    // The expected set, by brute force over all particles.
    const auto [ix, iy, iz] = coords(cell_of[i]);
    std::set<std::uint32_t> expected;
    for (std::uint32_t j = 0; j < n; ++j) {
      const auto [jx, jy, jz] = coords(cell_of[j]);
      if (near_along(ix, jx, g.nx, g.px) && near_along(iy, jy, g.ny, g.py) &&
          near_along(iz, jz, g.nz, false))
        expected.insert(j);
    }
    EXPECT_EQ(std::set<std::uint32_t>(seen.begin(), seen.end()), expected) << "particle " << i;
    EXPECT_EQ(seen.size(), expected.size()) << "a particle visited twice, particle " << i;
    for (std::size_t q = 1; q < seen.size(); ++q) {
      const auto a = std::pair{cell_of[seen[q - 1]], seen[q - 1]};
      const auto b = std::pair{cell_of[seen[q]], seen[q]};
      EXPECT_LT(a, b) << "not by ascending cell, then particle: particle " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, CellGridVisit,
                         ::testing::Values(Case{4, 3, 5, false, false}, Case{4, 3, 5, true, true},
                                           Case{1, 2, 3, true, true}, Case{2, 1, 1, true, false},
                                           Case{5, 5, 2, true, true}, Case{3, 3, 3, true, true}));

TEST(CellGrid, AxisCellClampsFarAndNonFiniteCoordinates) {
  EXPECT_EQ(CellGrid::axis_cell(2.5, 0.0, 1.0, 4), 2);
  EXPECT_EQ(CellGrid::axis_cell(-7.0, 0.0, 1.0, 4), 0);
  EXPECT_EQ(CellGrid::axis_cell(1e300, 0.0, 1.0, 4), 3);
  EXPECT_EQ(CellGrid::axis_cell(std::numeric_limits<double>::quiet_NaN(), 0.0, 1.0, 4), 0);
  EXPECT_EQ(CellGrid::axis_cell(std::numeric_limits<double>::infinity(), 0.0, 1.0, 4), 3);
}

}  // namespace
}  // namespace cgdem

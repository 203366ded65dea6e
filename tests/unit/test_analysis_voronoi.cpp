// Local packing fraction by the radical Voronoi tessellation (docs/model.md
// section 7, item 4): volumes fill the container, the exclusion rule, and a
// dilated lattice gives a falling median.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "cgdem/analysis/voronoi.hpp"
#include "cgdem/core/rng.hpp"
#include "support.hpp"

namespace cgdem::analysis {
namespace {

using test::near;

/// A simple cubic lattice nx x ny x nz of spacing a, beads of diameter d;
/// the bottom layer family 1, the top layer family 2.
Snapshot cubic_lattice(int nx, int ny, int nz, double a, double d) {
  Snapshot s;
  std::uint32_t id = 0;
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const Vec3 r{a * i, a * j, a * k};
        s.id.push_back(id++);
        s.position0.push_back(r);
        s.position.push_back(r);
        s.diameter.push_back(d);
        s.bonds.push_back(6);
        s.family.push_back(k == 0 ? 1 : (k == nz - 1 ? 2 : 0));
      }
    }
  }
  return s;
}

TEST(AnalysisVoronoi, PeriodicBoxVolumesSumToTheBox) {
  // Random polydisperse spheres in a periodic box: the radical cells tile it.
  Rng rng(1);
  const Vec3 l{10.0, 8.0, 12.0};
  std::vector<Vec3> c(500);
  std::vector<double> r(500);
  for (std::size_t i = 0; i < c.size(); ++i) {
    c[i] = {rng.uniform(0, l.x), rng.uniform(0, l.y), rng.uniform(0, l.z)};
    r[i] = rng.uniform(0.3, 0.6);
  }
  VoronoiBox box{{0, 0, 0}, l, true, true, true};
  const VoronoiCells v = radical_voronoi(c, r, box);
  double sum = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_EQ(v.computed[i], 1);
    sum += v.volume[i];
  }
  // Floating-point rounding of Voro++'s cell volumes only.
  EXPECT_TRUE(near(sum, l.x * l.y * l.z, 1e-10));
  // Periodic: no cell has a wall.
  for (int n : v.neighbours) EXPECT_GE(n, 0);
}

TEST(AnalysisVoronoi, WalledBoxVolumesSumToTheBox) {
  Rng rng(2);
  const Vec3 l{6.0, 7.0, 5.0};
  std::vector<Vec3> c(300);
  std::vector<double> r(300, 0.5);
  for (auto& x : c) x = {rng.uniform(0, l.x), rng.uniform(0, l.y), rng.uniform(0, l.z)};
  const VoronoiCells v = radical_voronoi(c, r, VoronoiBox{{0, 0, 0}, l});
  double sum = 0;
  for (double x : v.volume) sum += x;
  EXPECT_TRUE(near(sum, l.x * l.y * l.z, 1e-10));
}

TEST(AnalysisVoronoi, ExclusionRuleOnALattice) {
  // 8 x 8 x 10 simple cubic: the outer columns touch the walls (surface), the
  // next ring touches them (the default shell), the layers 0 and 9 are
  // clamped and the layers 1 and 8 touch them: 4 x 4 x 6 remain, each with a
  // unit cube cell, phi_l = pi/6 exactly.
  const Snapshot s = cubic_lattice(8, 8, 10, 1.0, 1.0);
  const LocalPacking p = local_packing(s);
  EXPECT_EQ(p.n_particles, 640u);
  EXPECT_EQ(p.n_clamped, 128u);
  EXPECT_EQ(p.n_surface, 8u * (64u - 16u));
  EXPECT_EQ(p.n_next_to_clamped, 2u * 16u);
  EXPECT_EQ(p.phi.size(), 96u);
  for (double phi : p.phi) EXPECT_TRUE(near(phi, std::numbers::pi / 6, 1e-10));
  // Without the shell only the outer columns go: 6 x 6 x 6 remain.
  LocalPackingOptions o;
  o.surface_shells = 0;
  const LocalPacking q = local_packing(s, o);
  EXPECT_EQ(q.phi.size(), 216u);
  EXPECT_EQ(q.n_surface, 8u * 28u);
}

TEST(AnalysisVoronoi, DilatedLatticeGivesAFallingMedian) {
  // A slightly disordered lattice (jitter 0.02 D) dilated uniformly by s: every
  // cell scales by s^3, so the median phi_l falls as 1/s^3 (rounding only).
  Snapshot s = cubic_lattice(8, 8, 10, 1.0, 1.0);
  Rng rng(3);
  for (auto& r : s.position)
    r += Vec3{rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02)};
  std::vector<double> strain, med;
  double first = 0;
  for (double f : {1.0, 1.02, 1.05, 1.1}) {
    Snapshot d = s;
    for (auto& r : d.position) r = r * f;
    const LocalPacking p = local_packing(d);
    const Distribution q = distribution(p.phi);
    if (f == 1.0) first = q.median;
    EXPECT_TRUE(near(q.median, first / (f * f * f), 1e-9));
    strain.push_back(f - 1.0);
    med.push_back(q.median);
  }
  const DilatancyTrend t = dilatancy_trend(strain, med);
  ASSERT_TRUE(t.ok);
  EXPECT_EQ(t.sign, "dilatant");
  EXPECT_LT(t.slope, 0.0);
  const std::vector<double> rising(med.rbegin(), med.rend());
  EXPECT_EQ(dilatancy_trend(strain, rising).sign, "compactant");
  EXPECT_EQ(dilatancy_trend(strain, std::vector<double>(4, 0.5)).sign, "none");
}

TEST(AnalysisVoronoi, DistributionIsTheComplementaryCdf) {
  const std::vector<double> v{3.0, 1.0, 4.0, 2.0};
  const Distribution d = distribution(v);
  EXPECT_EQ(d.value, (std::vector<double>{1, 2, 3, 4}));
  EXPECT_EQ(d.ccdf, (std::vector<double>{1.0, 0.75, 0.5, 0.25}));
  EXPECT_DOUBLE_EQ(d.median, 2.5);
  EXPECT_DOUBLE_EQ(d.mean, 2.5);
  EXPECT_TRUE(std::isnan(distribution(std::vector<double>{}).median));
}

}  // namespace
}  // namespace cgdem::analysis

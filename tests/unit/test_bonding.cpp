// Bonding, docs/model.md sections 4 and 5 step 3: every pair within the cutoff
// gap, by a cell list that must agree exactly with the O(N^2) search, and
// the cutoff that yields a given mean Z.

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <vector>

#include "cgdem/core/error.hpp"
#include "cgdem/core/params.hpp"
#include "cgdem/core/rng.hpp"
#include "cgdem/law/griffith.hpp"
#include "cgdem/prepare/bonding.hpp"
#include "cgdem/prepare/cylinder.hpp"
#include "cgdem/prepare/packing.hpp"
#include "cgdem/prepare/prepare_sample.hpp"
#include "support.hpp"

namespace cgdem {
namespace {

using test::near;

constexpr double kBondDiameter = 0.375311;

/// A small packed cylinder (R = 5, H = 10) at phi.
Particles small_cylinder(double phi, std::uint64_t seed) {
  PackingOptions o;
  o.phi = phi;
  o.seed = seed;
  Particles p = grow_packing({12.0, 12.0, 10.0}, o);
  cut_cylinder(p, Cylinder{5.0, 10.0}, SelectRule::centre);
  return p;
}

double mean_z(const Bonds& bonds, std::size_t n) {
  return 2.0 * static_cast<double>(bonds.size()) / static_cast<double>(n);
}

void expect_identical(const Bonds& a, const Bonds& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].i, b[k].i);
    EXPECT_EQ(a[k].j, b[k].j);
    // Bit for bit: both compute the gap by the same expression.
    EXPECT_EQ(std::memcmp(&a[k].rest_gap, &b[k].rest_gap, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&a[k].length, &b[k].length, sizeof(double)), 0);
    EXPECT_EQ(a[k].s_b, b[k].s_b);
    EXPECT_EQ(a[k].intact, b[k].intact);
  }
}

TEST(Bonding, TwoBeadsGetOneBondWithRestGapAndPillarLength) {
  Particles p;
  p.add(0, {0.0, 0.0, 0.0}, 1.0);
  p.add(1, {1.05, 0.0, 0.0}, 1.0);  // gap 0.05
  p.add(2, {0.0, 0.0, 2.0}, 1.0);   // gap 1 from bead 0: not bonded
  const Bonds b = bond_pairs(p, 0.1, kBondDiameter, CapHeightRule::mean_diameter);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].i, 0u);
  EXPECT_EQ(b[0].j, 1u);
  EXPECT_TRUE(near(b[0].rest_gap, 0.05, 1e-12));
  // l = 2 w + delta_0 with w = 0.036551 (docs/model.md section 4, 5 digits).
  EXPECT_TRUE(near(b[0].length, 2.0 * 0.036551 + 0.05, 1e-4));
  EXPECT_EQ(b[0].s_b, Vec3{});
  EXPECT_TRUE(b[0].intact);
}

TEST(Bonding, OverlappingPairsAreBondedAndTheCutoffIsStrict) {
  Particles p;
  p.add(0, {0.0, 0.0, 0.0}, 1.0);
  p.add(1, {0.0, 0.99, 0.0}, 1.0);  // overlap 0.01
  p.add(2, {0.0, 0.0, 1.5}, 1.0);   // gap 0.5 to bead 0
  Bonds b = bond_pairs(p, 0.0, kBondDiameter, CapHeightRule::mean_diameter);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_TRUE(near(b[0].rest_gap, -0.01, 1e-9));
  // Exactly at the cutoff: not bonded ("gap below the cutoff").
  const double gap02 = norm(p.position[0] - p.position[2]) - 1.0;
  b = bond_pairs(p, gap02, kBondDiameter, CapHeightRule::mean_diameter);
  EXPECT_EQ(b.size(), 1u);
  expect_identical(b,
                   bond_pairs_brute_force(p, gap02, kBondDiameter, CapHeightRule::mean_diameter));
}

TEST(Bonding, CellListEqualsBruteForceExactly) {
  const Particles packed = small_cylinder(0.58, 3);
  // Random points with many overlaps, in an elongated region (uneven cells).
  Particles loose;
  Rng rng(9);
  for (std::uint32_t i = 0; i < 800; ++i) {
    loose.add(i, {rng.uniform(-2.0, 7.0), rng.uniform(0.0, 3.0), rng.uniform(-20.0, 20.0)},
              0.5 + rng.uniform());
  }
  for (const Particles* p : std::array<const Particles*, 2>{&packed, &loose}) {
    for (const double cutoff : {0.0, 0.05, 0.1, 0.3, 1.0}) {
      for (const auto rule : {CapHeightRule::mean_diameter, CapHeightRule::pair_mean}) {
        const Bonds fast = bond_pairs(*p, cutoff, kBondDiameter, rule);
        const Bonds slow = bond_pairs_brute_force(*p, cutoff, kBondDiameter, rule);
        expect_identical(fast, slow);
        for (std::size_t k = 1; k < fast.size(); ++k) {
          ASSERT_TRUE(fast[k - 1].i < fast[k].i ||
                      (fast[k - 1].i == fast[k].i && fast[k - 1].j < fast[k].j));
        }
      }
    }
  }
  // And the packing's own Z at the default cutoff is that of a dense random
  // packing (about 7 at phi 0.58, fewer in this small cylinder's surface).
  const double z =
      mean_z(bond_pairs(packed, 0.1, kBondDiameter, CapHeightRule::mean_diameter), packed.size());
  EXPECT_GT(z, 5.0);
  EXPECT_LT(z, 8.0);
}

TEST(Bonding, PairMeanRuleTakesTheCapFromThePairsDiameter) {
  Particles p;
  p.add(0, {0.0, 0.0, 0.0}, 1.2);
  p.add(1, {1.2, 0.0, 0.0}, 1.0);  // gap 1.2 - 1.1 = 0.1
  const Bonds b = bond_pairs(p, 0.2, kBondDiameter, CapHeightRule::pair_mean);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].length,
            bond_length(b[0].rest_gap, 1.2, 1.0, kBondDiameter, CapHeightRule::pair_mean));
  EXPECT_NE(b[0].length,
            bond_length(b[0].rest_gap, 1.2, 1.0, kBondDiameter, CapHeightRule::mean_diameter));
}

TEST(Bonding, CutoffForMeanZHitsTheTarget) {
  const Particles p = small_cylinder(0.58, 4);
  for (const double target : {2.0, 5.0, 6.5, 7.9, 9.0}) {
    const double cutoff = cutoff_for_mean_z(p, target);
    EXPECT_GE(cutoff, 0.0);
    EXPECT_LE(cutoff, 1.0);
    const Bonds b = bond_pairs(p, cutoff, kBondDiameter, CapHeightRule::mean_diameter);
    // The required 0.05; by construction Z = 2k/N with k = round(target N/2),
    // within 1/N (~0.001) of the target (plus rounding of the division).
    EXPECT_TRUE(near(mean_z(b, p.size()), target, 0.0, 0.05)) << "target " << target;
    EXPECT_TRUE(
        near(mean_z(b, p.size()), target, 0.0, 1.0 / static_cast<double>(p.size()) + 1e-12));
  }
  // More bonds than a cutoff of 1 D gives, or a negative Z: not reachable.
  EXPECT_THROW((void)cutoff_for_mean_z(p, 40.0), InputError);
  EXPECT_THROW((void)cutoff_for_mean_z(p, -1.0), InputError);
}

TEST(Bonding, CutoffForMeanZAtZeroIsZeroWithoutOverlaps) {
  Particles p;
  p.add(0, {0.0, 0.0, 0.0}, 1.0);
  p.add(1, {1.05, 0.0, 0.0}, 1.0);
  EXPECT_EQ(cutoff_for_mean_z(p, 0.0), 0.0);
  // One pair of two beads: Z = 1 exactly when bonded.
  const double c = cutoff_for_mean_z(p, 1.0);
  EXPECT_GT(c, 0.05);
  EXPECT_EQ(bond_pairs(p, c, kBondDiameter, CapHeightRule::mean_diameter).size(), 1u);
}

TEST(Bonding, PrepareSampleChoosesTheCutoffForTargetZ) {
  Config config;
  config.sample.radius = 5.0;
  config.sample.height = 10.0;
  config.sample.target_z = 7.9;
  const Sample s = prepare_sample(config);
  EXPECT_NE(s.bond_cutoff, config.sample.bond_cutoff);
  // The required 0.05 (see CutoffForMeanZHitsTheTarget).
  EXPECT_TRUE(near(mean_z(s.bonds, s.particles.size()), 7.9, 0.0, 0.05));
  expect_identical(s.bonds, bond_pairs(s.particles, s.bond_cutoff, config.material.bond_diameter,
                                       config.bond.cap_height));
}

}  // namespace
}  // namespace cgdem

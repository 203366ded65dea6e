// The anti-crack detector (docs/model.md section 7, item 5) on synthetic
// damage: a thin horizontal layer with a displacement jump, the same layer
// without the jump, diffuse damage, an inclined shear band, and a layer that
// spreads around the section as the strain grows.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "cgdem/analysis/anticrack.hpp"
#include "cgdem/core/rng.hpp"

namespace cgdem::analysis {
namespace {

constexpr double kH = 29.4, kClamp = 2.5, kRadius = 10.5;

CompressionFrame frame() {
  return CompressionFrame{kH, kClamp};
}

/// `n` breaks uniform in the free part and in strain [0, 0.2].
void add_diffuse(std::vector<LagrangianBreak>& out, std::size_t n, Rng& rng) {
  for (std::size_t k = 0; k < n; ++k) {
    out.push_back({rng.uniform(0.0, 0.2), rng.uniform(kClamp, kH - kClamp),
                   rng.uniform(-std::numbers::pi, std::numbers::pi)});
  }
}

/// `n` breaks in the layer [lo, hi) of z_0, in strain [e0, 0.2].
void add_layer(std::vector<LagrangianBreak>& out, std::size_t n, double lo, double hi, double e0,
               Rng& rng) {
  for (std::size_t k = 0; k < n; ++k) {
    out.push_back({rng.uniform(e0, 0.2), rng.uniform(lo, hi),
                   rng.uniform(-std::numbers::pi, std::numbers::pi)});
  }
}

/// The residual profile at strain eps of a sample whose layer at z_b took
/// `share` of the shortening eps H on top of a uniform compression: the
/// material below it is displaced up by share eps H against the material above.
ResidualProfile jump_profile(double eps, double z_b, double share) {
  ResidualProfile p;
  p.strain = eps;
  for (int k = 0; k < 29; ++k) {
    const double z0 = k + 0.5;
    double r = 0.0;
    if (z0 > kClamp && z0 < kH - kClamp) {
      // A free part that is uniform on each side, with the jump at z_b.
      r = (z0 < z_b ? share : 0.0) * eps * kH -
          share * eps * kH * (kH - kClamp - z_b) / (kH - 2 * kClamp);
    }
    p.z0.push_back(z0);
    p.residual.push_back(r);
    p.n.push_back(250);
  }
  return p;
}

TEST(AnalysisAntiCrack, FindsAThinLayerWithAJump) {
  Rng rng(3);
  std::vector<LagrangianBreak> b;
  add_diffuse(b, 2000, rng);
  add_layer(b, 400, 14.0, 16.0, 0.1, rng);
  const ResidualProfile p = jump_profile(0.2, 15.0, 0.4);
  const AntiCrack a = detect_anticrack(b, {&p, 1}, frame(), 0.2);
  ASSERT_TRUE(a.evaluated);
  EXPECT_TRUE(a.thin_layer) << a.detail;
  EXPECT_TRUE(a.jump) << a.detail;
  EXPECT_TRUE(a.found);
  // The layer is found where it was put, about as wide (layers of ~1 D).
  EXPECT_LE(a.z0_lo, 14.5);
  EXPECT_GE(a.z0_hi, 15.5);
  EXPECT_LE(a.width, 4.0);
  // 2000 uniform breaks over 24.4 D give ~164 in 2 D; the layer adds 400.
  EXPECT_GT(a.contrast, 2.5);
  // The jump is the share put in, within the blur of the 3 D windows each side.
  EXPECT_NEAR(a.jump_share, 0.4, 0.05);
  // Onset after the layer's breaks start (0.1), and it spans every sector.
  EXPECT_GT(a.onset_strain, 0.1);
  EXPECT_GE(a.span_strain, a.onset_strain);
  EXPECT_EQ(a.sectors_damaged, 8u);
}

TEST(AnalysisAntiCrack, ALayerWithoutAJumpIsNotAnAntiCrack) {
  Rng rng(4);
  std::vector<LagrangianBreak> b;
  add_diffuse(b, 2000, rng);
  add_layer(b, 400, 14.0, 16.0, 0.1, rng);
  const ResidualProfile p = jump_profile(0.2, 15.0, 0.0);
  const AntiCrack a = detect_anticrack(b, {&p, 1}, frame(), 0.2);
  EXPECT_TRUE(a.thin_layer);
  EXPECT_FALSE(a.jump) << a.detail;
  EXPECT_FALSE(a.found);
}

TEST(AnalysisAntiCrack, DiffuseDamageIsNotABand) {
  // The negative case: many breaks, uniform in height (Poisson scatter only),
  // with a residual jump that a clamp effect could give. No layer may stand out.
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    Rng rng(seed);
    std::vector<LagrangianBreak> b;
    add_diffuse(b, 3000, rng);
    const ResidualProfile p = jump_profile(0.2, 15.0, 0.4);
    const AntiCrack a = detect_anticrack(b, {&p, 1}, frame(), 0.2);
    EXPECT_FALSE(a.thin_layer) << "seed " << seed << ": " << a.detail;
    EXPECT_FALSE(a.found);
    EXPECT_LT(a.contrast, 1.6);
  }
}

TEST(AnalysisAntiCrack, AnInclinedShearBandIsTooWide) {
  // Breaks on the plane z = 14.7 + x (45 degrees) across the section: their
  // heights spread over 2R, far beyond a thin layer.
  Rng rng(5);
  std::vector<LagrangianBreak> b;
  add_diffuse(b, 500, rng);
  for (int k = 0; k < 2000; ++k) {
    double x = 0, y = 0;
    do {
      x = rng.uniform(-kRadius, kRadius);
      y = rng.uniform(-kRadius, kRadius);
    } while (x * x + y * y > kRadius * kRadius);
    const double z0 = std::clamp(14.7 + x + rng.uniform(-0.5, 0.5), kClamp, kH - kClamp);
    b.push_back({rng.uniform(0.05, 0.2), z0, std::atan2(y, x)});
  }
  const ResidualProfile p = jump_profile(0.2, 15.0, 0.0);
  const AntiCrack a = detect_anticrack(b, {&p, 1}, frame(), 0.2);
  EXPECT_FALSE(a.thin_layer) << a.detail;
  EXPECT_FALSE(a.found);
}

TEST(AnalysisAntiCrack, TheStrainWindowInWhichItSpansTheSection) {
  // The layer's breaks start at strain 0.1 in sector 0 and reach sector k at
  // 0.1 + 0.01 k: it spans the eight sectors from about 0.17 (two breaks each).
  Rng rng(6);
  std::vector<LagrangianBreak> b;
  add_diffuse(b, 1000, rng);
  for (int s = 0; s < 8; ++s) {
    const double lo = -std::numbers::pi + s * std::numbers::pi / 4;
    for (int k = 0; k < 60; ++k) {
      b.push_back({rng.uniform(0.1 + 0.01 * s, 0.2), rng.uniform(20.0, 21.5),
                   rng.uniform(lo + 0.01, lo + std::numbers::pi / 4 - 0.01)});
    }
  }
  const ResidualProfile p = jump_profile(0.2, 20.7, 0.3);
  const AntiCrack a = detect_anticrack(b, {&p, 1}, frame(), 0.2);
  ASSERT_TRUE(a.found) << a.detail;
  EXPECT_GT(a.span_strain, 0.17);
  EXPECT_LT(a.span_strain, 0.19);
  EXPECT_LT(a.onset_strain, a.span_strain);
}

TEST(AnalysisAntiCrack, TooFewBreaksAreNotEvaluated) {
  Rng rng(7);
  std::vector<LagrangianBreak> b;
  add_layer(b, 30, 14.0, 15.0, 0.0, rng);
  const AntiCrack a = detect_anticrack(b, {}, frame(), 0.2);
  EXPECT_FALSE(a.evaluated);
  EXPECT_FALSE(a.found);
}

}  // namespace
}  // namespace cgdem::analysis

// Damage correlation (docs/model.md section 7, item 6): pairs in a 45 degree plane
// peak at theta = pi/4 and 3 pi/4, pairs in a horizontal plane at pi/2, and
// random points give a normalised map near 1.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "cgdem/analysis/correlation.hpp"
#include "cgdem/core/rng.hpp"
#include "support.hpp"

namespace cgdem::analysis {
namespace {

using test::near;
constexpr double kPi = std::numbers::pi;
const Cylinder kDefault{10.5027, 29.4177};

Vec3 uniform_in_cylinder(Rng& rng, const Cylinder& c) {
  for (;;) {
    const double x = rng.uniform(-c.radius, c.radius), y = rng.uniform(-c.radius, c.radius);
    if (x * x + y * y <= c.radius * c.radius) return {x, y, rng.uniform(0.0, c.height)};
  }
}

/// Sum over delta of count / sum of reference, per theta bin.
std::vector<double> angular_ratio(const CorrelationMap& m) {
  std::vector<double> c(m.n_theta, 0), r(m.n_theta, 0), g(m.n_theta, 0);
  for (std::size_t a = 0; a < m.n_delta; ++a) {
    for (std::size_t k = 0; k < m.n_theta; ++k) {
      c[k] += m.count[a * m.n_theta + k];
      r[k] += m.reference[a * m.n_theta + k];
    }
  }
  for (std::size_t k = 0; k < m.n_theta; ++k) g[k] = r[k] > 0 ? c[k] / r[k] : 0;
  return g;
}

TEST(AnalysisCorrelation, ReferenceHoldsEveryPair) {
  // The pair-separation density integrates to 1 over the cylinder's diagonal;
  // the quadrature's error at the kinks (rho = 2R, |dz| = H) is below 1e-5.
  const double diag =
      std::sqrt(4 * kDefault.radius * kDefault.radius + kDefault.height * kDefault.height);
  const auto ref = random_pair_reference(kDefault, 60, 36, diag, 1e6);
  double s = 0;
  for (double v : ref) s += v;
  EXPECT_TRUE(near(s, 1e6, 1e-5));
}

TEST(AnalysisCorrelation, InclinedPlanePeaksAtQuarterPi) {
  // Breaks on the plane z - H/2 = x (45 degrees to the axis): every pair
  // direction lies in the plane, theta in [pi/4, 3pi/4], with the density
  // diverging at both ends (the dip direction). 38 theta bins put pi/4 and
  // 3pi/4 at bin centres.
  Rng rng(1);
  std::vector<Vec3> p;
  while (p.size() < 1500) {
    const Vec3 u = uniform_in_cylinder(rng, kDefault);
    p.push_back({u.x, u.y, 0.5 * kDefault.height + u.x});
  }
  CorrelationOptions o;
  o.n_theta = 38;
  const CorrelationMap m = damage_correlation(p, kDefault, o);
  EXPECT_EQ(m.n_pairs, 1500u * 1499u / 2u);
  const auto g = angular_ratio(m);
  const auto quarter = static_cast<std::size_t>(kPi / 4 / m.d_theta);    // bin holding pi/4
  const auto three = static_cast<std::size_t>(3 * kPi / 4 / m.d_theta);  // and 3pi/4
  std::size_t best_lo = 0, best_hi = m.n_theta / 2;
  for (std::size_t k = 0; k < m.n_theta / 2; ++k) best_lo = g[k] > g[best_lo] ? k : best_lo;
  for (std::size_t k = m.n_theta / 2; k < m.n_theta; ++k) best_hi = g[k] > g[best_hi] ? k : best_hi;
  EXPECT_EQ(best_lo, quarter);
  EXPECT_EQ(best_hi, three);
  // No pair points more steeply than the plane's dip.
  for (std::size_t a = 0; a < m.n_delta; ++a) {
    for (std::size_t k = 0; k < quarter; ++k) EXPECT_EQ(m.count[a * m.n_theta + k], 0.0);
  }
  const AngularSignature s = angular_signature(m, 2.0, 15.0);
  EXPECT_TRUE(near(s.theta_peak, kPi / 4, 0.0, 0.5 * m.d_theta));
  EXPECT_GT(s.strength, 1.0);
}

TEST(AnalysisCorrelation, HorizontalPlanePeaksAtHalfPi) {
  Rng rng(2);
  std::vector<Vec3> p;
  for (int k = 0; k < 1500; ++k) {
    Vec3 u = uniform_in_cylinder(rng, kDefault);
    u.z = 12.0;
    p.push_back(u);
  }
  const CorrelationMap m = damage_correlation(p, kDefault, {});
  const auto g = angular_ratio(m);
  std::size_t best = 0;
  for (std::size_t k = 0; k < m.n_theta; ++k) best = g[k] > g[best] ? k : best;
  // The peak bin touches pi/2 (an edge: the map is symmetric about it).
  EXPECT_LE(static_cast<double>(best) * m.d_theta, kPi / 2 + 1e-12);
  EXPECT_GE(static_cast<double>(best + 1) * m.d_theta, kPi / 2 - 1e-12);
  // Every pair is horizontal: only the two bins beside pi/2 hold counts.
  double total = 0, beside = 0;
  for (std::size_t a = 0; a < m.n_delta; ++a) {
    for (std::size_t k = 0; k < m.n_theta; ++k) {
      total += m.count[a * m.n_theta + k];
      if (k == m.n_theta / 2 - 1 || k == m.n_theta / 2) beside += m.count[a * m.n_theta + k];
    }
  }
  EXPECT_EQ(beside, total);
  const AngularSignature s = angular_signature(m, 2.0, 15.0);
  EXPECT_TRUE(near(s.theta_peak, kPi / 2, 0.0, 0.5 * m.d_theta + 1e-12));
}

TEST(AnalysisCorrelation, RandomPointsGiveANormalisedMapNearOne) {
  Rng rng(3);
  std::vector<Vec3> p(3000);
  for (auto& v : p) v = uniform_in_cylinder(rng, kDefault);
  CorrelationOptions o;
  o.n_delta = 12;
  o.n_theta = 12;
  const CorrelationMap m = damage_correlation(p, kDefault, o);
  // Every pair lies within the diagonal, so counts and reference have the same total.
  double c = 0, r = 0;
  for (std::size_t b = 0; b < m.count.size(); ++b) {
    c += m.count[b];
    r += m.reference[b];
  }
  EXPECT_TRUE(near(c, r, 1e-5));
  // Per bin: pairs of n points are not independent (U-statistic), so the
  // relative scatter is about sqrt(1/ref + 4/n) ~ 0.04 for the bins that
  // expect >= 2000 pairs; 0.15 is about 4 of those.
  double dev = 0;
  int bins = 0;
  for (std::size_t b = 0; b < m.count.size(); ++b) {
    if (m.reference[b] < 2000) continue;
    EXPECT_TRUE(near(m.normalised[b], 1.0, 0.15)) << "bin " << b << " reference " << m.reference[b];
    dev += std::abs(m.normalised[b] - 1.0);
    ++bins;
  }
  ASSERT_GT(bins, 50);
  EXPECT_LT(dev / bins, 0.04);  // the mean deviation: about 0.8 sd
  const AngularSignature s = angular_signature(m, 2.0, 15.0);
  EXPECT_LT(s.strength, 0.1);  // the failure-mode rule calls >= 0.15 correlated
}

TEST(AnalysisCorrelation, ThreadCountDoesNotChangeTheCounts) {
  Rng rng(4);
  std::vector<Vec3> p(2000);
  for (auto& v : p) v = uniform_in_cylinder(rng, kDefault);
  const auto one = folded_pair_histogram(p, 60, 18, 40.0, 1);
  const auto two = folded_pair_histogram(p, 60, 18, 40.0, 2);
  EXPECT_EQ(one, two);
  std::uint64_t total = 0;
  for (auto v : one) total += v;
  EXPECT_EQ(total, 2000u * 1999u / 2u);
}

}  // namespace
}  // namespace cgdem::analysis

// Young's modulus and peak (docs/model.md section 7, item 1) and the microcrack
// activity (item 2) on synthetic curves.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "cgdem/analysis/activity.hpp"
#include "cgdem/analysis/modulus.hpp"
#include "cgdem/core/rng.hpp"
#include "support.hpp"

namespace cgdem::analysis {
namespace {

using test::near;

/// Linear with slope e up to 0.005, softening to a peak 0.007 e at 0.009,
/// then a fall to 0.3 of the peak and a plateau; sampled every 1e-4.
void brittle_curve(double e, double noise, std::uint64_t seed, std::vector<double>& x,
                   std::vector<double>& y) {
  Rng rng(seed);
  const double peak = 0.007 * e;
  for (int k = 0; k <= 300; ++k) {
    const double s = 1e-4 * k;
    double v = 0;
    if (s <= 0.005)
      v = e * s;
    else if (s <= 0.009)
      v = e * s - e * (s - 0.005) * (s - 0.005) / (2 * 0.004);
    else
      v = std::max(0.3 * peak, peak - 3 * e * (s - 0.009));
    x.push_back(s);
    y.push_back(v + noise * peak * rng.normal());
  }
}

TEST(AnalysisModulus, RecoversTheSlopeOfANoisyCurve) {
  const double e = 0.35;
  std::vector<double> x, y;
  brittle_curve(e, 0.005, 42, x, y);
  const ModulusFit f = fit_modulus(x, y);
  ASSERT_TRUE(f.ok) << f.message;
  // The window, 10 % to 50 % of the peak (0.0007 to 0.0035 without noise),
  // lies on the linear part (up to 0.005).
  EXPECT_GE(f.strain_lo, 0.0005);
  EXPECT_LE(f.strain_hi, 0.0040);
  // Noise of 0.5 % of the peak over ~29 points: se(E)/E ~ 0.8 %. Four
  // standard errors, and the reported se itself within a factor 2 of that.
  EXPECT_TRUE(near(f.modulus, e, 0.0, 4 * f.modulus_stderr));
  EXPECT_GT(f.modulus_stderr, 0.004 * e);
  EXPECT_LT(f.modulus_stderr, 0.016 * e);
  EXPECT_GT(f.r_squared, 0.99);
}

TEST(AnalysisModulus, UserWindowAndPeak) {
  std::vector<double> x, y;
  brittle_curve(1.0, 0.0, 1, x, y);
  ModulusOptions o;
  o.strain_range = std::make_pair(0.001, 0.004);
  const ModulusFit f = fit_modulus(x, y, o);
  ASSERT_TRUE(f.ok);
  EXPECT_TRUE(near(f.modulus, 1.0, 1e-9));  // exact line: rounding only
  EXPECT_TRUE(near(f.intercept, 0.0, 0.0, 1e-12));
  EXPECT_EQ(f.n_points, 31u);
  const Peak p = find_peak(x, y);
  EXPECT_TRUE(near(p.strain, 0.009, 0.0, 1e-12));
  EXPECT_TRUE(near(p.stress, 0.007, 1e-12));
  EXPECT_TRUE(near(post_peak_drop(y, p), 0.7, 1e-9));
}

TEST(AnalysisModulus, TooShortCurvesSayWhy) {
  const std::vector<double> x{0.0, 1e-4}, y{0.0, 1e-5};
  const ModulusFit f = fit_modulus(x, y);
  EXPECT_FALSE(f.ok);
  EXPECT_FALSE(f.message.empty());
}

TEST(AnalysisActivity, CountsBreaksPerStrainStep) {
  const std::vector<double> eps{0.0, 0.0001, 0.00029, 0.0003, 0.0011, 0.0011};
  const auto a = microcrack_activity(eps, 3e-4, 0.0012);
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a[0].breaks, 3u);
  EXPECT_EQ(a[1].breaks, 1u);
  EXPECT_EQ(a[2].breaks, 0u);
  EXPECT_EQ(a[3].breaks, 2u);
  EXPECT_TRUE(near(a[3].strain_hi, 0.0012, 1e-12));
}

}  // namespace
}  // namespace cgdem::analysis

// Power-law fits of a study (study/power_law.hpp): exponents and their
// uncertainties recovered from synthetic data with known answers.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "cgdem/core/rng.hpp"
#include "cgdem/study/power_law.hpp"
#include "support.hpp"

namespace cgdem::study {
namespace {

/// x from 1 to 10, geometric, n points.
std::vector<double> geom(std::size_t n) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i)
    x[i] = std::pow(10.0, static_cast<double>(i) / static_cast<double>(n - 1));
  return x;
}

double s_uu(const std::vector<double>& x) {
  double m = 0.0;
  for (double v : x) m += std::log(v);
  m /= static_cast<double>(x.size());
  double s = 0.0;
  for (double v : x) s += (std::log(v) - m) * (std::log(v) - m);
  return s;
}

TEST(PowerLaw, ExactDataGiveTheExponentAndNoError) {
  const auto x = geom(8);
  std::vector<double> y;
  for (double v : x) y.push_back(2.5 * std::pow(v, 1.7));
  const PowerLawFit f = fit_power_law(x, y);
  ASSERT_TRUE(f.ok);
  EXPECT_EQ(f.n, 8u);
  // Only rounding in log/exp: a few ulps of ln y ~ 1e-15 relative.
  EXPECT_TRUE(test::near(f.exponent, 1.7, 1e-12));
  EXPECT_TRUE(test::near(std::exp(f.log_prefactor), 2.5, 1e-12));
  EXPECT_LT(f.exponent_err, 1e-12);
  EXPECT_TRUE(test::near(f.r_squared, 1.0, 1e-12));
}

TEST(PowerLaw, UnusablePointsAreLeftOut) {
  const std::vector<double> x = {1.0, 2.0, 0.0, 4.0, -1.0, 8.0, NAN};
  const std::vector<double> y = {3.0, 12.0, 5.0, 48.0, 1.0, NAN, 2.0};  // y = 3 x^2 where usable
  const PowerLawFit f = fit_power_law(x, y);
  ASSERT_TRUE(f.ok);
  EXPECT_EQ(f.n, 3u);
  EXPECT_TRUE(test::near(f.exponent, 2.0, 1e-12));
}

TEST(PowerLaw, TooFewPointsHaveNoError) {
  const PowerLawFit two =
      fit_power_law(std::vector<double>{1.0, 2.0}, std::vector<double>{1.0, 4.0});
  ASSERT_TRUE(two.ok);
  EXPECT_TRUE(test::near(two.exponent, 2.0, 1e-12));
  EXPECT_TRUE(std::isnan(two.exponent_err));  // n - 2 = 0 degrees of freedom
  const PowerLawFit flat =
      fit_power_law(std::vector<double>{3.0, 3.0, 3.0}, std::vector<double>{1.0, 2.0, 3.0});
  EXPECT_FALSE(flat.ok);  // all x equal: no slope
  EXPECT_FALSE(fit_power_law(std::vector<double>{}, std::vector<double>{}).ok);
}

// Many synthetic studies with Gaussian scatter sigma in ln y: the exponents
// average to the true one, their spread is the textbook sigma / sqrt(S_uu),
// and the reported standard error estimates that spread.
TEST(PowerLaw, StandardErrorMatchesTheSpreadOfTheExponent) {
  const double xi = 3.2, a = 0.15, sigma = 0.1;
  const auto x = geom(20);
  const double expected_sd = sigma / std::sqrt(s_uu(x));
  constexpr int kTrials = 4000;
  Rng rng(7);
  double sum = 0.0, sum2 = 0.0, sum_err = 0.0;
  std::vector<double> y(x.size());
  for (int t = 0; t < kTrials; ++t) {
    for (std::size_t i = 0; i < x.size(); ++i)
      y[i] = a * std::pow(x[i], xi) * std::exp(sigma * rng.normal());
    const PowerLawFit f = fit_power_law(x, y);
    sum += f.exponent;
    sum2 += f.exponent * f.exponent;
    sum_err += f.exponent_err;
  }
  const double mean = sum / kTrials;
  const double sd = std::sqrt(sum2 / kTrials - mean * mean);
  // The mean of 4000 estimates has a standard error expected_sd / 63: 5 of them.
  EXPECT_TRUE(test::near(mean, xi, 0.0, 5.0 * expected_sd / std::sqrt(kTrials)));
  // The sample sd of 4000 Gaussian values has a relative error 1/sqrt(8000) = 1.1 %: allow 5 %.
  EXPECT_TRUE(test::near(sd, expected_sd, 0.05));
  // E[s] for 18 degrees of freedom is c4 sigma with c4 = 0.986; allow 4 % around c4.
  EXPECT_TRUE(test::near(sum_err / kTrials, 0.986 * expected_sd, 0.04));
}

// A bootstrap over seeds (resampling within each phi) estimates the same
// spread as the fit covariance when the scatter is independent per case.
TEST(PowerLaw, BootstrapOverSeedsAgreesWithTheCovariance) {
  const double xi = 2.0, sigma = 0.1;
  std::vector<double> x, y;
  std::vector<std::vector<std::size_t>> groups;
  Rng rng(11);
  for (int g = 0; g < 10; ++g) {
    groups.emplace_back();
    const double xg = 1.5 + 0.4 * g;
    for (int s = 0; s < 30; ++s) {
      groups.back().push_back(x.size());
      x.push_back(xg * std::exp(0.01 * rng.normal()));
      y.push_back(std::pow(x.back(), xi) * std::exp(sigma * rng.normal()));
    }
  }
  const PowerLawFit f = fit_power_law(x, y);
  const BootstrapResult b = bootstrap_power_law(x, y, groups, 2000, 5);
  EXPECT_EQ(b.resamples, 2000u);
  EXPECT_TRUE(test::near(f.exponent, xi, 0.0, 4.0 * f.exponent_err));
  EXPECT_TRUE(test::near(b.exponent_mean, f.exponent, 0.0, 0.2 * f.exponent_err));
  // Both estimate one spread: each from 300 points (about 4 % error) and the bootstrap
  // with 2000 resamples (1.6 %) and a bias sqrt(29/30) from resampling 30 per group: 15 %.
  EXPECT_TRUE(test::near(b.exponent_std, f.exponent_err, 0.15));
  // Deterministic for a seed.
  const BootstrapResult again = bootstrap_power_law(x, y, groups, 2000, 5);
  EXPECT_EQ(again.exponent_std, b.exponent_std);
}

TEST(PowerLaw, BootstrapOfOneSeedPerGroupHasNoSpread) {
  // With one case per phi every resample is the original data.
  const std::vector<double> x = {1.0, 2.0, 3.0}, y = {1.0, 3.9, 9.2};
  const BootstrapResult b = bootstrap_power_law(x, y, {{0}, {1}, {2}}, 50, 1);
  EXPECT_EQ(b.resamples, 50u);
  EXPECT_EQ(b.exponent_std, 0.0);
}

}  // namespace
}  // namespace cgdem::study

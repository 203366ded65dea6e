// Configuration entropy of the breaks (docs/model.md section 7, item 3): S = 1 for
// uniformly random breaks, S = 0 for breaks in one cell, and the exact S_0.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "cgdem/analysis/entropy.hpp"
#include "cgdem/core/rng.hpp"
#include "support.hpp"

namespace cgdem::analysis {
namespace {

using test::near;

Vec3 uniform_in_cylinder(Rng& rng, const Cylinder& c) {
  for (;;) {
    const double x = rng.uniform(-c.radius, c.radius), y = rng.uniform(-c.radius, c.radius);
    if (x * x + y * y <= c.radius * c.radius) return {x, y, rng.uniform(0.0, c.height)};
  }
}

const Cylinder kDefault{10.5027, 29.4177};

TEST(AnalysisEntropy, RectangleDiskAreaIsExact) {
  const double r = 2.0;
  // A square well inside, the whole disk, a half disk and a quarter: closed forms.
  EXPECT_TRUE(near(rectangle_disk_area(-0.5, 0.5, -0.5, 0.5, r), 1.0, 1e-14));
  EXPECT_TRUE(near(rectangle_disk_area(-3, 3, -3, 3, r), std::numbers::pi * r * r, 1e-14));
  EXPECT_TRUE(near(rectangle_disk_area(0, 3, -3, 3, r), 0.5 * std::numbers::pi * r * r, 1e-14));
  EXPECT_TRUE(near(rectangle_disk_area(0, 3, 0, 3, r), 0.25 * std::numbers::pi * r * r, 1e-14));
  EXPECT_EQ(rectangle_disk_area(1.9, 3, 1.9, 3, r), 0.0);  // the corner beyond the circle
  // The cells of a 10 x 10 grid add up to the disk (rounding only).
  double sum = 0;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j)
      sum += rectangle_disk_area(-r + 0.4 * i, -r + 0.4 * (i + 1), -r + 0.4 * j, -r + 0.4 * (j + 1),
                                 r);
  }
  EXPECT_TRUE(near(sum, std::numbers::pi * r * r, 1e-13));
}

TEST(AnalysisEntropy, CellProbabilitiesSumToOne) {
  const auto p = cell_probabilities(kDefault, {});
  double s = 0;
  int outside = 0;
  for (double v : p) {
    s += v;
    outside += v == 0.0;
  }
  EXPECT_TRUE(near(s, 1.0, 1e-13));
  // In each corner of a 10 x 10 layer, three cells miss the circle: the corner
  // one ((0.8R)^2 * 2 > R^2) and its two neighbours, which touch it at
  // (0.6R, 0.8R) and (0.8R, 0.6R) only.
  EXPECT_EQ(outside, 4 * 3 * 15);
}

TEST(AnalysisEntropy, ExactS0MatchesMonteCarlo) {
  // S_0(n) is computed from the binomial marginals; compare with the mean of
  // the sum over 4000 draws of n = 30 uniform breaks.
  const EntropyGrid g;
  const auto p = cell_probabilities(kDefault, g);
  const std::size_t n = 30;
  Rng rng(7);
  const int draws = 4000;
  double mean = 0, m2 = 0;
  std::vector<std::size_t> cells(n);
  for (int d = 0; d < draws; ++d) {
    for (auto& c : cells) c = cell_index(uniform_in_cylinder(rng, kDefault), kDefault, g);
    const double s = entropy_sum(cells, g.size());
    mean += s;
    m2 += s * s;
  }
  mean /= draws;
  const double sd = std::sqrt(m2 / draws - mean * mean);
  // Four standard errors of the Monte Carlo mean (about 1e-3 here).
  EXPECT_TRUE(near(expected_entropy_sum(p, n), mean, 0.0, 4.0 * sd / std::sqrt(draws)));
}

TEST(AnalysisEntropy, UniformBreaksGiveOne) {
  const std::size_t n = 20000;
  Rng rng(11);
  std::vector<Vec3> r(n);
  std::vector<double> eps(n, 0.0);
  for (auto& v : r) v = uniform_in_cylinder(rng, kDefault);
  EntropyOptions o;
  o.windows = 1;
  const auto w = configuration_entropy(r, eps, kDefault, 0.0, o);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].n_breaks, n);
  // Finite-sample fluctuation of the sum (delta method):
  //   Var = (sum p ln^2 p - (sum p ln p)^2) / n + (M - 1) / (2 n^2),
  // M the cells inside. S_0 removes the bias exactly, so |S - 1| should stay
  // within 4 sd / S_0; that is below 1 % here.
  const auto p = cell_probabilities(kDefault, o.grid);
  double a = 0, b = 0, m = 0;
  for (double pi : p) {
    if (pi <= 0) continue;
    a += pi * std::log(pi) * std::log(pi);
    b += pi * std::log(pi);
    m += 1;
  }
  const double dn = static_cast<double>(n);
  const double sd = std::sqrt((a - b * b) / dn + (m - 1) / (2 * dn * dn));
  const double tol = 4 * sd / w[0].s0;
  EXPECT_LT(tol, 0.01);
  EXPECT_TRUE(near(w[0].entropy, 1.0, 0.0, tol));
}

TEST(AnalysisEntropy, BreaksInOneCellGiveZero) {
  std::vector<Vec3> r(500, Vec3{1.0, -2.0, 14.0});
  std::vector<double> eps(500, 0.01);
  const auto w = configuration_entropy(r, eps, kDefault, 0.02, {});
  // All 500 in window 10 (0.01 / 0.001); the sum is exactly 0.
  ASSERT_EQ(w.size(), 20u);
  EXPECT_EQ(w[10].n_breaks, 500u);
  EXPECT_EQ(w[10].occupied_cells, 1u);
  EXPECT_TRUE(near(w[10].entropy, 0.0, 0.0, 1e-15));
  EXPECT_TRUE(std::isnan(w[0].entropy));  // no breaks: undefined, not 0 or 1
}

TEST(AnalysisEntropy, ABandLowersTheEntropy) {
  // Breaks in a horizontal band one cell thick: 100 of the ~1300 cells, S ~ ln 100 / ln 1300.
  Rng rng(3);
  std::vector<Vec3> r(20000);
  std::vector<double> eps(r.size(), 0.0);
  for (auto& v : r) {
    v = uniform_in_cylinder(rng, kDefault);
    v.z = 14.0 + 0.5 * rng.uniform();
  }
  EntropyOptions o;
  o.windows = 1;
  const auto w = configuration_entropy(r, eps, kDefault, 0.0, o);
  EXPECT_LT(w[0].entropy, 0.7);
  EXPECT_GT(w[0].entropy, 0.5);
}

TEST(AnalysisEntropy, AffineFrameFollowsTheCompression) {
  // At strain 0.1 the sample spans z in [0.1 H, H]; uniform breaks there are
  // uniform in the affine frame (S = 1) but leave the bottom cells empty in
  // the fixed frame (S < 1). Tolerance as in UniformBreaksGiveOne.
  Rng rng(5);
  const double e = 0.1;
  std::vector<Vec3> r(20000);
  std::vector<double> eps(r.size(), e);
  for (auto& v : r) {
    v = uniform_in_cylinder(rng, kDefault);
    v.z = e * kDefault.height + (1 - e) * v.z;
  }
  EntropyOptions o;
  o.windows = 1;
  const auto affine = configuration_entropy(r, eps, kDefault, e, o);
  o.frame = EntropyFrame::fixed;
  const auto fixed = configuration_entropy(r, eps, kDefault, e, o);
  EXPECT_TRUE(near(affine[0].entropy, 1.0, 0.0, 0.01));
  EXPECT_LT(fixed[0].entropy, affine[0].entropy - 0.005);
}

TEST(AnalysisEntropy, FreeRegionBetweenClampsIsTheRandomReference) {
  // Uniform breaks in the free part z in [c + eps H, H - c] of a compressed
  // sample with rigid clamps of depth c: S = 1 in the clamp-aware frame (the
  // tolerance of UniformBreaksGiveOne), S < 1 against the whole cylinder.
  Rng rng(6);
  const double e = 0.05, c = 2.5, H = kDefault.height;
  std::vector<Vec3> r(20000);
  std::vector<double> eps(r.size(), e);
  for (auto& v : r) {
    v = uniform_in_cylinder(rng, kDefault);
    v.z = c + e * H + (H - 2 * c - e * H) * v.z / H;
  }
  EntropyOptions o;
  o.windows = 1;
  o.clamp = c;
  const auto free_part = configuration_entropy(r, eps, kDefault, e, o);
  EXPECT_TRUE(near(free_part[0].entropy, 1.0, 0.0, 0.01));
  o.clamp = 0.0;
  const auto whole = configuration_entropy(r, eps, kDefault, e, o);
  EXPECT_LT(whole[0].entropy, free_part[0].entropy - 0.01);
  // Cell probabilities of the free part still sum to 1.
  double s = 0;
  for (double p : cell_probabilities(kDefault, o.grid, c)) s += p;
  EXPECT_TRUE(near(s, 1.0, 1e-13));
}

}  // namespace
}  // namespace cgdem::analysis

// Keeping a tangential spring in the current tangent plane (docs/model.md section 3,
// Luding 2008): the normal component is removed and the length restored.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cgdem/core/vec3.hpp"
#include "cgdem/law/tangent_plane.hpp"
#include "support.hpp"

namespace cgdem {
namespace {

using test::near;

TEST(TangentPlane, KeepsTheLengthAndMakesTheSpringNormalToN) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 1000; ++trial) {
    Vec3 n{g(rng), g(rng), g(rng)};
    n *= 1.0 / norm(n);
    const Vec3 s0 = 0.05 * Vec3{g(rng), g(rng), g(rng)};
    Vec3 s = s0;
    rotate_to_tangent_plane(s, n);
    const Vec3 proj = s0 - dot(s0, n) * n;
    if (norm(proj) < 1e-3 * norm(s0)) continue;  // (nearly) along n: see below
    // A projection and a sqrt rescale round at a few ulp; the length of the
    // projection, |s|^2 - (s.n)^2, loses the digits of |s|^2 / |t|^2 when s is far
    // from the plane (a spring arbitrarily tilted, not the one-step tilt of a
    // real pair, TangentPlane.OneStepOfRotation): tolerance 1e-15 x that ratio.
    const double amplification = norm2(s0) / norm2(proj);
    EXPECT_TRUE(near(norm(s), norm(s0), 1e-15 * amplification + 1e-15)) << trial;
    EXPECT_TRUE(near(dot(s, n), 0.0, 0.0, 1e-14 * norm(s0) * std::sqrt(amplification))) << trial;
    // It points along the projection of the old spring on the plane.
    EXPECT_TRUE(near(norm(cross(s, proj)), 0.0, 0.0, 1e-13 * norm(s) * norm(proj))) << trial;
    EXPECT_GT(dot(s, proj), 0.0);
  }
}

TEST(TangentPlane, OneStepOfRotation) {
  // The use in the pair loop: a spring in the old tangent plane, the normal turned
  // by a small angle (1e-3 rad, a pair rolling 0.02 D in one step would be fast):
  // length and tangency to a few ulp.
  const Vec3 n_old{0.0, 0.0, 1.0};
  const double a = 1e-3;
  const Vec3 n{std::sin(a), 0.0, std::cos(a)};
  for (const Vec3& s0 : {Vec3{0.01, 0.0, 0.0}, Vec3{0.0, 0.02, 0.0}, Vec3{0.003, -0.004, 0.0}}) {
    ASSERT_EQ(dot(s0, n_old), 0.0);
    Vec3 s = s0;
    rotate_to_tangent_plane(s, n);
    EXPECT_TRUE(near(norm(s), norm(s0), 1e-15));
    EXPECT_TRUE(near(dot(s, n), 0.0, 0.0, 1e-17));
  }
}

TEST(TangentPlane, ASpringAlreadyInThePlaneIsUnchanged) {
  Vec3 s{0.01, -0.02, 0.0};
  const Vec3 s0 = s;
  rotate_to_tangent_plane(s, {0.0, 0.0, 1.0});
  EXPECT_EQ(s, s0);
}

TEST(TangentPlane, ZeroAndParallelSpringsStayFinite) {
  Vec3 zero{};
  rotate_to_tangent_plane(zero, {1.0, 0.0, 0.0});
  EXPECT_EQ(zero, Vec3{});
  // A spring exactly along n has no tangential direction to keep: it is dropped
  // (no NaN from 0/0).
  Vec3 par{0.3, 0.0, 0.0};
  rotate_to_tangent_plane(par, {1.0, 0.0, 0.0});
  EXPECT_TRUE(is_finite(par));
  EXPECT_EQ(par, Vec3{});
}

TEST(TangentPlane, TiltedPlaneKnownAnswer) {
  // n at 45 degrees in x-z; s = (1, 0, 0): projection (1/2, 0, -1/2), rescaled to
  // length 1: (1/sqrt2, 0, -1/sqrt2).
  const double r = std::sqrt(0.5);
  Vec3 s{1.0, 0.0, 0.0};
  rotate_to_tangent_plane(s, {r, 0.0, r});
  // A handful of roundings of O(1) numbers (and n itself is unit only to 1 ulp): 1e-14.
  EXPECT_TRUE(near(s.x, r, 1e-14));
  EXPECT_TRUE(near(s.y, 0.0, 0.0, 1e-14));
  EXPECT_TRUE(near(s.z, -r, 1e-14));
}

}  // namespace
}  // namespace cgdem

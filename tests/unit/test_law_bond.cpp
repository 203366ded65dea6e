// The bond springs (docs/model.md section 3): normal spring about the rest gap while
// apart, the constant share k_n^bond delta_0 while overlapping, the tangential
// spring and dashpot, and the energy whose derivative gives the normal force.

#include <gtest/gtest.h>

#include "cgdem/core/vec3.hpp"
#include "cgdem/law/bond_law.hpp"
#include "support.hpp"

namespace cgdem {
namespace {

using test::near;

// Hand-computed values vs the law's arithmetic: rounding of a few operations.
constexpr double kRound = 1e-14;

TEST(BondLaw, NormalForceApartIsTheSpringAboutTheRestGap) {
  const BondLaw b{0.1, 0.00555556, 0.5};
  // F_n = -k_n (delta_n - delta_0): stretched pulls together (F_n < 0)...
  EXPECT_TRUE(near(b.normal(0.07, 0.05), -0.1 * 0.02, kRound));
  // ...compressed (but not touching) pushes apart...
  EXPECT_TRUE(near(b.normal(0.03, 0.05), 0.1 * 0.02, kRound));
  // ...and at the rest gap there is no force.
  EXPECT_EQ(b.normal(0.05, 0.05), 0.0);
}

TEST(BondLaw, NormalShareInContactIsItsValueAtTouching) {
  const BondLaw b{0.1, 0.00555556, 0.5};
  EXPECT_TRUE(near(b.normal_in_contact(0.05), 0.005, kRound));
  // Continuous at delta_n = 0: the apart branch tends to k_n delta_0.
  EXPECT_TRUE(near(b.normal(1e-300, 0.05), b.normal_in_contact(0.05), kRound));
  // A bond made at zero gap carries nothing once the beads touch.
  EXPECT_EQ(b.normal_in_contact(0.0), 0.0);
}

TEST(BondLaw, NormalForceIsMinusTheEnergyDerivativeApartAndInContact) {
  const BondLaw b{0.13, 0.007, 0.0};
  const double h = 1e-7;
  for (double delta_0 : {0.0, 0.02, 0.1}) {
    for (double gap : {0.001, 0.03, 0.08, 0.2, -0.001, -0.02, -0.1}) {
      const double fd =
          -(b.energy(gap + h, delta_0, {}) - b.energy(gap - h, delta_0, {})) / (2.0 * h);
      const double f = gap > 0.0 ? b.normal(gap, delta_0) : b.normal_in_contact(delta_0);
      // U is quadratic (apart) or linear (in contact) in delta_n, and the points
      // stay more than h from the kink at 0: no truncation error; rounding of
      // U (~1e-16 * 3e-3) over h = 1e-7 gives ~1e-11.
      EXPECT_TRUE(near(f, fd, 1e-7, 1e-10)) << "delta_0 " << delta_0 << " gap " << gap;
    }
  }
}

TEST(BondLaw, EnergyIsContinuousAtTouchingAndZeroAtRest) {
  const BondLaw b{0.1, 0.00555556, 0.5};
  const double delta_0 = 0.04;
  EXPECT_EQ(b.energy(delta_0, delta_0, {}), 0.0);
  // Both branches give (1/2) k_n delta_0^2 at delta_n = 0.
  EXPECT_TRUE(near(b.energy(0.0, delta_0, {}), 0.5 * 0.1 * delta_0 * delta_0, kRound));
  EXPECT_TRUE(near(b.energy(1e-300, delta_0, {}), 0.5 * 0.1 * delta_0 * delta_0, kRound));
  // Closed form in contact: (1/2) k delta_0^2 - k delta_0 delta_n.
  EXPECT_TRUE(near(b.energy(-0.01, delta_0, {}), 0.5 * 0.1 * 0.0016 + 0.1 * 0.04 * 0.01, kRound));
}

TEST(BondLaw, TangentialSpringAndDashpot) {
  const BondLaw b{0.1, 0.00555556, 0.5};
  const Vec3 s{0.01, -0.02, 0.0};
  const Vec3 vt{0.0, 0.001, 0.003};
  const Vec3 f = b.tangential(s, vt);
  EXPECT_TRUE(near(f.x, -0.00555556 * 0.01, kRound));
  EXPECT_TRUE(near(f.y, 0.00555556 * 0.02 - 0.5 * 0.001, kRound));
  EXPECT_TRUE(near(f.z, -0.5 * 0.003, kRound));
}

TEST(BondLaw, TangentialSpringIsMinusTheEnergyGradient) {
  const BondLaw b{0.1, 0.00555556, 0.0};
  const Vec3 s0{0.01, -0.02, 0.005};
  const Vec3 f = b.tangential(s0, {});
  const double h = 1e-7;
  const Vec3 e[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const double comp[3] = {f.x, f.y, f.z};
  for (int k = 0; k < 3; ++k) {
    const double fd =
        -(b.energy(0.05, 0.05, s0 + h * e[k]) - b.energy(0.05, 0.05, s0 - h * e[k])) / (2.0 * h);
    // Quadratic: rounding of U (~1e-16 * 1.5e-6) over h: ~1e-15; |F| ~ 1e-4.
    EXPECT_TRUE(near(comp[k], fd, 1e-7, 1e-13)) << k;
  }
}

}  // namespace
}  // namespace cgdem

// The glass-glass contact law (docs/model.md section 3): the linear spring-dashpot
// normal force, its energy, and the tangential spring with the Coulomb cap and
// the Cundall-Strack slip rule.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cgdem/core/vec3.hpp"
#include "cgdem/law/contact_law.hpp"
#include "support.hpp"

namespace cgdem {
namespace {

using test::near;

// Values computed by hand from the formulas differ from the law's own
// arithmetic only by the rounding of a few operations on O(1) numbers.
constexpr double kRound = 1e-14;

TEST(ContactLaw, NormalForceIsTheSpringDashpotOfModelMd) {
  const ContactLaw c{1.0, 0.0564236, 0.5, 0.5};
  // F_n = -k_n delta_n - zeta v_n.
  EXPECT_TRUE(near(c.normal(-0.01, 0.0), 0.01, kRound));
  EXPECT_TRUE(near(c.normal(-0.01, -0.2), 0.01 + 0.1, kRound));  // approaching: the dashpot resists
  EXPECT_TRUE(
      near(c.normal(-0.01, 0.2), 0.01 - 0.1, kRound));  // separating: it may pull (unclipped)
  const ContactLaw stiff{20.0, 1.0, 0.5, 0.0};
  EXPECT_TRUE(near(stiff.normal(-0.003, 7.0), 0.06, kRound));  // zeta = 0: no velocity term
  EXPECT_EQ(c.normal(0.0, 0.0), 0.0);                          // continuous at touching
}

TEST(ContactLaw, NormalForceIsMinusTheEnergyDerivative) {
  // With zeta = 0 the normal force is conservative: F_n = -dU/d(delta_n).
  const ContactLaw c{1.7, 0.3, 0.5, 0.0};
  const double h = 1e-6;
  for (double gap : {-0.001, -0.01, -0.05, -0.2}) {
    const double fd = -(c.energy(gap + h, {}) - c.energy(gap - h, {})) / (2.0 * h);
    // U is quadratic: the central difference has no truncation error, only the
    // rounding of U (~1e-16 * U ~ 1e-18 for U <= 0.034) divided by h = 1e-6: ~1e-12.
    EXPECT_TRUE(near(c.normal(gap, 0.0), fd, 1e-9, 1e-11)) << "gap " << gap;
  }
}

TEST(ContactLaw, TangentialSpringIsMinusTheEnergyGradientBelowTheCap) {
  const ContactLaw c{1.0, 0.0564236, 0.5, 0.0};
  const Vec3 s0{0.003, -0.002, 0.0007};
  const double h = 1e-7;
  Vec3 s = s0;
  const Vec3 f = c.tangential(s, {}, 1.0);  // cap mu |F_n| = 0.5, far above k_t |s| ~ 2e-4
  EXPECT_EQ(s, s0);                         // below the cap the spring is untouched
  const Vec3 e[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const double comp[3] = {f.x, f.y, f.z};
  for (int k = 0; k < 3; ++k) {
    const double fd =
        -(c.energy(-0.01, s0 + h * e[k]) - c.energy(-0.01, s0 - h * e[k])) / (2.0 * h);
    // Quadratic in s: only rounding, ~1e-16 * U(~5e-5) / h(1e-7) ~ 1e-13; |F| ~ 2e-4.
    EXPECT_TRUE(near(comp[k], fd, 1e-7, 1e-12)) << "component " << k;
  }
  // And the closed form -k_t s.
  EXPECT_TRUE(near(f.x, -c.k_t * s0.x, kRound));
  EXPECT_TRUE(near(f.y, -c.k_t * s0.y, kRound));
  EXPECT_TRUE(near(f.z, -c.k_t * s0.z, kRound));
}

TEST(ContactLaw, TangentialDashpotBelowTheCap) {
  const ContactLaw c{1.0, 0.05, 0.5, 0.5};
  Vec3 s{0.001, 0.0, 0.0};
  const Vec3 vt{0.0, 0.002, 0.0};
  const Vec3 f = c.tangential(s, vt, 1.0);
  EXPECT_TRUE(near(f.x, -0.05 * 0.001, kRound));
  EXPECT_TRUE(near(f.y, -0.5 * 0.002, kRound));
  EXPECT_EQ(f.z, 0.0);
}

TEST(ContactLaw, CoulombCapAndSlipRuleOnRandomTrials) {
  // |F_t| <= mu |F_n| always; when capped, the force keeps the trial direction
  // and the spring is shortened to s_c = -F_t / k_t (the spring alone gives the
  // capped force); when not capped, s_c is unchanged.
  const ContactLaw c{1.0, 0.0564236, 0.5, 0.5};
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int capped = 0;
  int free_ = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3 s0{0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng)};
    const Vec3 vt{0.02 * u(rng), 0.02 * u(rng), 0.02 * u(rng)};
    const double fn = 0.02 * u(rng);  // either sign: the cap uses |F_n|
    Vec3 s = s0;
    const Vec3 trial_f = -c.k_t * s0 - c.zeta * vt;
    const Vec3 f = c.tangential(s, vt, fn);
    const double cap = c.mu * std::abs(fn);
    // Rounding of a norm and one rescale: a few ulp of the cap.
    EXPECT_LE(norm(f), cap * (1.0 + 1e-14) + 1e-300) << "trial " << trial;
    if (norm(trial_f) > cap) {
      ++capped;
      EXPECT_TRUE(near(norm(f), cap, 1e-14));
      // Same direction as the trial force (rounding of a rescale).
      EXPECT_TRUE(near(norm(cross(f, trial_f)), 0.0, 0.0, 1e-14 * norm(f) * norm(trial_f)));
      EXPECT_GT(dot(f, trial_f), 0.0);
      // The spring points along -F_t and is never lengthened: s_c = -F_t / k_t
      // (the spring alone reproduces the capped force) when that shortens it,
      // otherwise it keeps its length (see contact_law.hpp).
      EXPECT_TRUE(near(norm(cross(s, f)), 0.0, 0.0, 1e-14 * norm(s) * norm(f)));
      EXPECT_LE(dot(s, f), 0.0);
      EXPECT_LE(norm(s), norm(s0) * (1.0 + 1e-15));
      if (cap / c.k_t <= norm(s0)) {
        const Vec3 back = -c.k_t * s;
        EXPECT_TRUE(near(back.x, f.x, 1e-13, 1e-18));
        EXPECT_TRUE(near(back.y, f.y, 1e-13, 1e-18));
        EXPECT_TRUE(near(back.z, f.z, 1e-13, 1e-18));
      } else {
        EXPECT_TRUE(near(norm(s), norm(s0), 1e-14));
      }
    } else {
      ++free_;
      EXPECT_EQ(s, s0);
      EXPECT_EQ(f, trial_f);
    }
  }
  // Both branches were exercised (otherwise the test says nothing).
  EXPECT_GT(capped, 100);
  EXPECT_GT(free_, 100);
}

TEST(ContactLaw, SlipRuleOnlyShortensTheSpring) {
  // docs/model.md section 3: when the cap acts, s_c is *shortened* so that the spring
  // alone gives the capped force. Shortening a spring can only release elastic
  // energy: the slip rule must never store energy the slip did not put in.
  // With the tangential dashpot in the trial force, the cap can act while the
  // spring is still short (zeta |v_t| > mu |F_n|); setting s_c = -F_t / k_t then
  // LENGTHENS it. Here: a fresh contact (one step of slip, s_c = v_t dt) with the
  // default parameters, sliding at v_t = 0.02 under F_n = 0.01 (overlap 0.01):
  // the trial force is -k_t s - zeta v_t ~ -0.01005, capped to 0.005, and s_c
  // jumps from 8.9e-4 to 0.005 / k_t = 0.0886, storing (1/2) k_t s^2 = 2.2e-4,
  // more than the relative kinetic energy (1/2) m_eff v_t^2 = 1e-4 of the pair.
  const ContactLaw c{1.0, 0.0564236, 0.5, 0.5};
  const Vec3 vt{0.02, 0.0, 0.0};
  const Vec3 trial_spring = 0.0444 * vt;
  Vec3 s = trial_spring;
  const Vec3 f = c.tangential(s, vt, 0.01);
  EXPECT_TRUE(near(norm(f), 0.005, 1e-14));  // the cap did act (rounding of one rescale)
  EXPECT_LE(norm(s), norm(trial_spring));
  EXPECT_LE(c.energy(0.0, s), c.energy(0.0, trial_spring));
}

TEST(ContactLaw, CapWithoutNormalForceGivesNoFriction) {
  const ContactLaw c{1.0, 0.05, 0.5, 0.5};
  Vec3 s{0.1, 0.0, 0.0};
  const Vec3 f = c.tangential(s, {0.0, 0.3, 0.0}, 0.0);
  EXPECT_EQ(norm(f), 0.0);
  EXPECT_EQ(norm(s), 0.0);  // a fully slipping spring holds nothing
}

TEST(ContactLaw, EnergyClosedForm) {
  const ContactLaw c{2.0, 0.1, 0.5, 0.5};
  EXPECT_TRUE(
      near(c.energy(-0.03, {0.01, 0.02, 0.0}), 0.5 * 2.0 * 9e-4 + 0.5 * 0.1 * 5e-4, kRound));
}

}  // namespace
}  // namespace cgdem

// Bond geometry and the Griffith breaking rule (docs/model.md section 4):
//   (delta_n - delta_0)^2 + |s_b|^2 / 12 >= 2 G l / E_p,
// for both `bond.modulus` rules, at, just below and just above the threshold,
// in tension, in compression and in pure shear.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "cgdem/io/config.hpp"
#include "cgdem/law/griffith.hpp"
#include "support.hpp"

namespace cgdem {
namespace {

using test::near;

Griffith griffith_of(const Config& c) {
  return Griffith{c.material.surface_energy, c.material.bond_diameter,
                  c.material.bond_normal_stiffness, c.bond.modulus_rule, c.bond.modulus};
}

Config from_stiffness() {
  Config c = default_config();
  c.bond.modulus_rule = BondModulusRule::from_stiffness;
  return c;
}

double length_of(const Config& c, double delta_0) {
  return bond_length(delta_0, 1.0, 1.0, c.material.bond_diameter, c.bond.cap_height);
}

// The critical normal stretch from the formula of docs/model.md section 4, written
// out independently of Griffith::threshold.
double critical_stretch_formula(const Config& c, double delta_0) {
  const double d = c.material.bond_diameter;
  const double w = 0.5 - std::sqrt(0.25 - 0.25 * d * d);
  const double l = 2.0 * w + delta_0;
  const double area = std::numbers::pi * d * d / 4.0;
  const double E = c.bond.modulus_rule == BondModulusRule::material
                       ? c.bond.modulus
                       : c.material.bond_normal_stiffness * l / area;
  return std::sqrt(2.0 * c.material.surface_energy * l / E);
}

// Two computations of the same closed form in a different order: rounding only.
constexpr double kRound = 1e-13;

TEST(Griffith, CapHeightAndBondLength) {
  const Config c = default_config();
  const double d = c.material.bond_diameter;
  // docs/model.md prints w = 0.036551 (5 significant digits): half a unit of the last digit.
  EXPECT_TRUE(near(cap_height(1.0, d), 0.036551, 0.0, 5e-7));
  EXPECT_TRUE(near(cap_height(1.0, d), 0.5 - std::sqrt(0.25 - 0.25 * d * d), kRound));
  // l = 2 w + delta_0 with w from D = 1 (the Decision) whatever the pair...
  EXPECT_TRUE(near(bond_length(0.05, 0.98, 1.03, d, CapHeightRule::mean_diameter),
                   2.0 * cap_height(1.0, d) + 0.05, kRound));
  // ...or from the pair's mean diameter.
  EXPECT_TRUE(near(bond_length(0.05, 0.98, 1.03, d, CapHeightRule::pair_mean),
                   2.0 * cap_height(1.005, d) + 0.05, kRound));
  // A bigger bead has a flatter cap.
  EXPECT_LT(cap_height(1.2, d), cap_height(1.0, d));
}

TEST(Griffith, MaterialRuleCriticalStretchMatchesModelMd) {
  const Config c = default_config();
  ASSERT_EQ(c.bond.modulus_rule, BondModulusRule::material);
  const Griffith g = griffith_of(c);
  for (double delta_0 : {0.0, 0.03, 0.1}) {
    const double dr_c = std::sqrt(g.threshold(length_of(c, delta_0)));
    EXPECT_TRUE(near(dr_c, critical_stretch_formula(c, delta_0), kRound)) << delta_0;
  }
  // docs/model.md: 0.0532 D at delta_0 = 0 (3 significant digits: +-5e-5) and
  // 0.082 D at delta_0 = 0.1 D (2 significant digits: +-5e-4).
  EXPECT_TRUE(near(std::sqrt(g.threshold(length_of(c, 0.0))), 0.0532, 0.0, 5e-5));
  EXPECT_TRUE(near(std::sqrt(g.threshold(length_of(c, 0.1))), 0.082, 0.0, 5e-4));
  // Longer bonds tolerate more stretch (E_p is one value).
  EXPECT_GT(g.threshold(length_of(c, 0.1)), g.threshold(length_of(c, 0.0)));
}

TEST(Griffith, FromStiffnessRuleGivesOneThresholdForAllBonds) {
  const Config c = from_stiffness();
  const Griffith g = griffith_of(c);
  const double d = c.material.bond_diameter;
  const double expected = 2.0 * c.material.surface_energy * (std::numbers::pi * d * d / 4.0) /
                          c.material.bond_normal_stiffness;
  for (double delta_0 : {0.0, 0.02, 0.05, 0.1}) {
    const double l = length_of(c, delta_0);
    EXPECT_TRUE(near(g.threshold(l), expected, kRound)) << delta_0;
    EXPECT_TRUE(near(std::sqrt(g.threshold(l)), critical_stretch_formula(c, delta_0), kRound));
    // docs/model.md: 0.0164 D (3 significant digits: +-5e-5).
    EXPECT_TRUE(near(std::sqrt(g.threshold(l)), 0.0164, 0.0, 5e-5)) << delta_0;
    // E_p = k_n^bond l / (pi d^2 / 4).
    EXPECT_TRUE(near(g.young_modulus(l),
                     c.material.bond_normal_stiffness * l / (std::numbers::pi * d * d / 4.0),
                     kRound));
  }
}

// At, just below and just above: the bond breaks AT the threshold (>=), not
// only beyond it. "Just" is one part in 1e9 of the stretch, far above the
// rounding of dr^2 (1e-16) and far below any physical scale.
void expect_threshold_is_sharp(double dr_c, double s_c, double threshold, const char* what) {
  constexpr double eps = 1e-9;
  EXPECT_FALSE(Griffith::breaks(dr_c * (1.0 - eps), s_c * s_c * (1.0 - eps), threshold)) << what;
  EXPECT_TRUE(Griffith::breaks(dr_c * (1.0 + eps), s_c * s_c * (1.0 + eps), threshold)) << what;
}

TEST(Griffith, BreaksAtNotJustBelowTheCriticalStretch) {
  for (const Config& c : {default_config(), from_stiffness()}) {
    const Griffith g = griffith_of(c);
    for (double delta_0 : {0.0, 0.05, 0.1}) {
      const double thr = g.threshold(length_of(c, delta_0));
      const double dr_c = std::sqrt(thr);
      // Tension and compression ("dr enters squared").
      expect_threshold_is_sharp(dr_c, 0.0, thr, "tension");
      expect_threshold_is_sharp(-dr_c, 0.0, thr, "compression");
      // Pure shear at sqrt(12) times the normal critical value.
      expect_threshold_is_sharp(0.0, std::sqrt(12.0) * dr_c, thr, "shear");
      // A mixed point on the ellipse: 0.36 + 0.64 = 1.
      expect_threshold_is_sharp(0.6 * dr_c, std::sqrt(12.0 * 0.64) * dr_c, thr, "mixed");
      // Exactly at: the threshold set to dr^2 itself (no rounding in between):
      // the rule is ">=", the bond breaks AT the critical stretch.
      EXPECT_TRUE(Griffith::breaks(dr_c, 0.0, dr_c * dr_c));
      EXPECT_TRUE(Griffith::breaks(-dr_c, 0.0, dr_c * dr_c));
      // Far below: nothing.
      EXPECT_FALSE(Griffith::breaks(0.5 * dr_c, 0.0, thr));
      EXPECT_FALSE(Griffith::breaks(0.0, 0.25 * 12.0 * thr, thr));
    }
  }
}

TEST(Griffith, EnergyAtTheThresholdIsThePeelingEnergy) {
  // At the threshold, (1/2) V E_p (dr/l)^2 + (1/2) V E_g (|s|/(2l))^2 = U_s = (pi d^2/4) G,
  // for any split between normal and shear, and for both rules.
  for (const Config& c : {default_config(), from_stiffness()}) {
    const Griffith g = griffith_of(c);
    const double d = c.material.bond_diameter;
    const double U_s = std::numbers::pi * d * d / 4.0 * c.material.surface_energy;
    for (double delta_0 : {0.0, 0.05, 0.1}) {
      const double l = length_of(c, delta_0);
      const double thr = g.threshold(l);
      for (double f : {0.0, 0.3, 0.5, 0.9, 1.0}) {  // fraction of the criterion carried by dr^2
        const double dr = std::sqrt(f * thr);
        const double s2 = 12.0 * (1.0 - f) * thr;
        const auto e = g.energy(l, dr, s2);
        EXPECT_TRUE(near(e.normal + e.tangential, U_s, kRound))
            << "delta_0 " << delta_0 << " f " << f;
        EXPECT_TRUE(near(e.normal, f * U_s, kRound, 1e-20));
      }
    }
  }
}

TEST(Griffith, EnergyClosedForm) {
  const Config c = default_config();
  const Griffith g = griffith_of(c);
  const double d = c.material.bond_diameter;
  const double area = std::numbers::pi * d * d / 4.0;
  const double l = length_of(c, 0.05);
  const auto e = g.energy(l, 0.01, 0.004);
  EXPECT_TRUE(near(e.normal, 0.5 * area * l * c.bond.modulus * (0.01 / l) * (0.01 / l), kRound));
  EXPECT_TRUE(
      near(e.tangential, 0.5 * area * l * (c.bond.modulus / 3.0) * 0.004 / (4.0 * l * l), kRound));
}

}  // namespace
}  // namespace cgdem

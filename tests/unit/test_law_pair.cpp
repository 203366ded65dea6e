// One pair (docs/model.md sections 3 and 4): PairInteraction::evaluate composes the
// contact, the bond and the Griffith rule. Closed-form forces, force = -grad U
// for the conservative parts, action = reaction under relabelling, the torque
// balance (and what the lever arms without overlap leave unbalanced), the
// Coulomb cap, the slip-reducing sense of the torques, and the break.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cgdem/core/vec3.hpp"
#include "cgdem/law/pair_interaction.hpp"
#include "support.hpp"

namespace cgdem {
namespace {

using test::near;

// Few roundings of O(1) numbers between a hand formula and the law.
constexpr double kRound = 1e-13;

PairInteraction law(double zeta = 0.5) {
  PairInteraction p;
  p.contact = ContactLaw{1.0, 0.0564236, 0.5, zeta};
  p.bond = BondLaw{0.1, 0.00555556, zeta};
  p.dt = 0.0444;
  return p;
}

Vec3 unit(Vec3 v) {
  return v * (1.0 / norm(v));
}

// Two beads along the direction `n` (from j to i) at surface gap `gap`.
PairKinematics along(const Vec3& n, double gap, double d_i = 1.0, double d_j = 1.0) {
  PairKinematics k{};
  k.r_j = {0.3, -1.2, 2.0};
  k.r_i = k.r_j + (0.5 * (d_i + d_j) + gap) * n;
  k.d_i = d_i;
  k.d_j = d_j;
  return k;
}

TEST(PairInteraction, UnbondedApartHasNoForceAndForgetsTheContactSpring) {
  const PairInteraction p = law();
  Vec3 s_c{0.01, 0.0, 0.0};
  auto k = along(unit({1, 2, 3}), 0.01);
  k.v_i = {0.1, 0.0, 0.0};
  const PairResult r = p.evaluate(k, s_c, nullptr);
  EXPECT_EQ(r.force, Vec3{});
  EXPECT_EQ(r.lever, Vec3{});
  EXPECT_FALSE(r.touching);
  EXPECT_EQ(s_c, Vec3{});
}

TEST(PairInteraction, HeadOnContactClosedForm) {
  const PairInteraction p = law();
  const Vec3 n = unit({1, -2, 0.5});
  auto k = along(n, -0.01, 1.02, 0.97);
  k.v_i = -0.03 * n;  // approaching: v_n = -0.05
  k.v_j = 0.02 * n;
  Vec3 s_c{};
  const PairResult r = p.evaluate(k, s_c, nullptr);
  EXPECT_TRUE(r.touching);
  // F_n = -k_n delta_n - zeta v_n = 0.01 + 0.025, along n (pushes i away from j).
  const double fn = 0.01 + 0.5 * 0.05;
  EXPECT_TRUE(near(dot(r.force, n), fn, kRound));
  EXPECT_TRUE(near(norm(r.force - dot(r.force, n) * n), 0.0, 0.0, 1e-15));
  EXPECT_TRUE(near(norm(r.lever), 0.0, 0.0, 1e-15));
  EXPECT_TRUE(near(r.gap, -0.01, 1e-12));  // gap from |r_i - r_j| of O(1) coordinates
}

TEST(PairInteraction, BondedNormalForceApartAndInContact) {
  const PairInteraction p = law();
  const Vec3 n = unit({0.2, 0.3, -1.0});
  Vec3 s_c{};
  {
    BondState b{0.05, 1.0, {}, true};  // threshold 1: cannot break here
    const PairResult r = p.evaluate(along(n, 0.07), s_c, &b);
    // Apart: F_n = -k_n^bond (delta_n - delta_0), no dashpot on the normal.
    // The gap is recovered from |r_i - r_j| of O(1) coordinates (~4e-16 absolute)
    // on a stretch of 0.02: ~2e-14 relative; 1e-12 leaves room for a few roundings.
    EXPECT_TRUE(near(dot(r.force, n), -0.1 * 0.02, 1e-12));
    EXPECT_FALSE(r.touching);
    EXPECT_TRUE(b.intact);
  }
  {
    BondState b{0.05, 1.0, {}, true};
    auto k = along(n, -0.02);
    k.v_i = 0.01 * n;  // separating: v_n = 0.01
    const PairResult r = p.evaluate(k, s_c, &b);
    // Overlapping: F_n = -k_n^glass delta_n + k_n^bond delta_0 - zeta v_n.
    EXPECT_TRUE(near(dot(r.force, n), 0.02 + 0.1 * 0.05 - 0.5 * 0.01, 1e-12));
    EXPECT_TRUE(r.touching);
  }
}

// U(r_i) of the conservative normal part (zeta = 0, no tangential motion).
double pair_energy(const PairInteraction& p, const PairKinematics& k, double delta_0, bool bonded) {
  const double gap = norm(k.r_i - k.r_j) - 0.5 * (k.d_i + k.d_j);
  double u = gap <= 0.0 ? p.contact.energy(gap, {}) : 0.0;
  if (bonded) u += p.bond.energy(gap, delta_0, {});
  return u;
}

TEST(PairInteraction, ForceIsMinusTheGradientOfTheEnergy) {
  const PairInteraction p = law(0.0);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  const double h = 1e-6;
  for (bool bonded : {false, true}) {
    for (double gap : {-0.05, -0.01, -0.002, 0.002, 0.03, 0.09}) {
      if (!bonded && gap > 0.0) continue;
      const Vec3 n = unit({g(rng), g(rng), g(rng)});
      const PairKinematics k = along(n, gap, 1.01, 0.99);
      Vec3 s_c{};
      BondState b{0.04, 1.0, {}, true};
      const PairResult r = p.evaluate(k, s_c, bonded ? &b : nullptr);
      const Vec3 e[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
      const double f[3] = {r.force.x, r.force.y, r.force.z};
      for (int c = 0; c < 3; ++c) {
        PairKinematics kp = k, km = k;
        kp.r_i += h * e[c];
        km.r_i -= h * e[c];
        const double fd =
            -(pair_energy(p, kp, 0.04, bonded) - pair_energy(p, km, 0.04, bonded)) / (2.0 * h);
        // Central difference in position: truncation h^2/6 U''' with U''' ~ k_n/r^2 ~ 1
        // (the gap is nonlinear in r_i): ~2e-13; rounding of U (~1e-3 * 1e-16) / h:
        // ~1e-13; all points stay more than h from the kink at delta_n = 0.
        EXPECT_TRUE(near(f[c], fd, 1e-8, 1e-11))
            << "bonded " << bonded << " gap " << gap << " c " << c;
      }
    }
  }
}

// A general state: overlapping or bonded apart, with sliding and spins.
PairKinematics sliding_state(std::mt19937_64& rng, double gap) {
  std::normal_distribution<double> g(0.0, 1.0);
  PairKinematics k =
      along(unit({g(rng), g(rng), g(rng)}), gap, 1.0 + 0.02 * g(rng), 1.0 + 0.02 * g(rng));
  k.v_i = 0.05 * Vec3{g(rng), g(rng), g(rng)};
  k.v_j = 0.05 * Vec3{g(rng), g(rng), g(rng)};
  k.w_i = 0.05 * Vec3{g(rng), g(rng), g(rng)};
  k.w_j = 0.05 * Vec3{g(rng), g(rng), g(rng)};
  return k;
}

TEST(PairInteraction, ActionEqualsReactionUnderRelabelling) {
  // Evaluating (j, i) instead of (i, j), with the spring seen from j (-s), gives
  // the force on j = -(force on i), and the same lever c (both torques are
  // (D/2) c). The Simulation applies -force to j; this checks that it is what
  // the law itself says about j.
  const PairInteraction p = law();
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const double gap = trial % 2 ? -0.01 : 0.04;
    const PairKinematics k = sliding_state(rng, gap);
    PairKinematics swapped{k.r_j, k.r_i, k.v_j, k.v_i, k.w_j, k.w_i, k.d_j, k.d_i};
    Vec3 s1{0.001, 0.002, -0.001}, s2 = -s1;
    BondState b1{0.03, 1.0, {0.002, 0.0, 0.001}, true};
    BondState b2{0.03, 1.0, -b1.s_b, true};
    const PairResult r1 = p.evaluate(k, s1, gap > 0.0 ? &b1 : nullptr);
    const PairResult r2 = p.evaluate(swapped, s2, gap > 0.0 ? &b2 : nullptr);
    // Same operations on negated inputs, except that n is computed from r_j - r_i
    // and r_i - r_j separately: equal to rounding.
    for (auto [a, e] : {std::pair{r2.force.x, -r1.force.x},
                        {r2.force.y, -r1.force.y},
                        {r2.force.z, -r1.force.z},
                        {r2.lever.x, r1.lever.x},
                        {r2.lever.y, r1.lever.y},
                        {r2.lever.z, r1.lever.z}}) {
      EXPECT_TRUE(near(a, e, 1e-10, 1e-15)) << trial;
    }
    EXPECT_TRUE(near(s2.x, -s1.x, 1e-10, 1e-17));
    EXPECT_TRUE(near(b2.s_b.y, -b1.s_b.y, 1e-10, 1e-17));
  }
}

TEST(PairInteraction, TorqueBalanceAboutTheOriginLeavesOnlyTheGapTerm) {
  // r_i x F + r_j x (-F) + (D_i/2) c + (D_j/2) c
  //   = (r_i - r_j) x F + ((D_i + D_j)/2) (-n) x F_t = delta_n (n x F_t).
  // The lever arms ignore the overlap (and, for a bond, the gap), so the pair's
  // angular momentum is conserved exactly only for head-on forces or at
  // delta_n = 0; otherwise it changes at the rate delta_n (n x F_t). That is
  // the model as docs/model.md section 3 writes it; this test pins the exact identity.
  const PairInteraction p = law();
  std::mt19937_64 rng(5);
  int nonzero = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const double gap = trial % 2 ? -0.01 : 0.05;
    const PairKinematics k = sliding_state(rng, gap);
    Vec3 s_c{};
    BondState b{0.03, 1.0, {}, true};
    const PairResult r = p.evaluate(k, s_c, gap > 0.0 ? &b : nullptr);
    const Vec3 n = unit(k.r_i - k.r_j);
    const Vec3 ft = r.force - dot(r.force, n) * n;
    const Vec3 total = cross(k.r_i, r.force) + cross(k.r_j, -r.force) + (0.5 * k.d_i) * r.lever +
                       (0.5 * k.d_j) * r.lever;
    const Vec3 expected = r.gap * cross(n, ft);
    // Cancellation of r x F terms of size |r| |F| ~ 2.5 |F|: rounding ~1e-15 |F|.
    const double tol = 1e-13 * norm(r.force);
    EXPECT_TRUE(near(total.x, expected.x, 0.0, tol)) << trial;
    EXPECT_TRUE(near(total.y, expected.y, 0.0, tol)) << trial;
    EXPECT_TRUE(near(total.z, expected.z, 0.0, tol)) << trial;
    if (norm(expected) > 100.0 * tol) ++nonzero;
    // The torque lever is normal to n and to F_t: c = (-n) x F_t.
    EXPECT_TRUE(near(dot(r.lever, n), 0.0, 0.0, 1e-15));
  }
  EXPECT_GT(nonzero, 100);  // the gap term is really there (and was checked)
}

TEST(PairInteraction, CoulombCapInContact) {
  const PairInteraction p = law();
  std::mt19937_64 rng(9);
  int capped = 0;
  int kept = 0;
  for (int trial = 0; trial < 500; ++trial) {
    PairKinematics k = sliding_state(rng, -0.005);
    k.v_i += Vec3{0.3, 0.0, 0.0};  // fast sliding
    const Vec3 n = unit(k.r_i - k.r_j);
    Vec3 s_c{0.0, 0.1, 0.0};
    rotate_to_tangent_plane(s_c, n);
    BondState b{0.05, 1.0, {}, true};
    const PairResult r = p.evaluate(k, s_c, trial % 2 ? &b : nullptr);
    const double fn = dot(r.force, n);
    Vec3 ft = r.force - fn * n;
    // The bridge's own shear spring acts beside the glass, outside the cap
    // (bond.shear_in_contact = "spring"): take it out to see the friction.
    if (trial % 2 && b.intact) ft += p.bond.k_t * b.s_b;
    // |F_t| <= mu |F_n| (F_n including the bond's share), to rounding.
    EXPECT_LE(norm(ft), 0.5 * std::abs(fn) * (1.0 + 1e-12) + 1e-18) << trial;
    if (norm(ft) > 0.5 * std::abs(fn) * (1.0 - 1e-12)) {
      ++capped;
      // The slip rule: the stored spring points along -F_t and alone gives the
      // capped force, unless it was shorter than that (the dashpot made the trial
      // force exceed the cap), when it keeps its length (contact_law.hpp).
      const Vec3 spring = -p.contact.k_t * s_c;
      EXPECT_TRUE(near(norm(cross(spring, ft)), 0.0, 0.0, 1e-12 * norm(ft) * norm(spring) + 1e-18));
      EXPECT_GE(dot(spring, ft), 0.0);
      EXPECT_LE(norm(spring), norm(ft) * (1.0 + 1e-12)) << trial;
      if (norm(spring) < norm(ft) * (1.0 - 1e-12)) ++kept;
    }
    // The spring stays in the tangent plane.
    EXPECT_TRUE(near(dot(s_c, n), 0.0, 0.0, 1e-14));
  }
  EXPECT_GT(capped, 250);   // the cap really acted
  EXPECT_LT(kept, capped);  // and mostly shortened the spring to the cap
}

TEST(PairInteraction, TorquesSpinTheBeadsSoAsToReduceTheSlip) {
  // i above j (n = +z), i sliding along +x relative to j. Friction on i is -x;
  // the torques (D/2)(-n x F_t) on both beads make the contact points' rotational
  // velocity oppose the slip.
  const PairInteraction p = law();
  PairKinematics k = along({0, 0, 1}, -0.01);
  k.v_i = {0.05, 0.0, 0.0};
  Vec3 s_c{};
  const PairResult r = p.evaluate(k, s_c, nullptr);
  EXPECT_LT(r.force.x, 0.0);
  EXPECT_GT(r.lever.y, 0.0);                  // both torques along +y
  const Vec3 dw_i = (0.5 * k.d_i) * r.lever;  // angular accelerations x I
  const Vec3 dw_j = (0.5 * k.d_j) * r.lever;
  const Vec3 n{0, 0, 1};
  const Vec3 slip_change = cross(n, 0.5 * k.d_i * dw_i + 0.5 * k.d_j * dw_j);
  EXPECT_LT(dot(slip_change, Vec3{0.05, 0.0, 0.0}), 0.0);
  // And the spin alone produces a tangential velocity opposing that slip in the
  // law's own v_ij: a pure spin w_i = +y gives v_t = n x (D_i/2) w_i along -x.
  // (Slow enough that the force stays below the cap: 0.5 * 5e-4 << mu F_n = 0.005.)
  PairKinematics spin = along({0, 0, 1}, -0.01);
  spin.w_i = {0.0, 1e-3, 0.0};
  Vec3 s2{};
  const PairResult rs = p.evaluate(spin, s2, nullptr);
  EXPECT_TRUE(near(s2.x, -0.5e-3 * p.dt, 1e-12));  // the spring advanced by v_t dt
  EXPECT_GT(rs.force.x, 0.0);                      // and the force resists it
}

TEST(PairInteraction, BondTangentialSpringAdvancesAndActsApartOnly) {
  const PairInteraction p = law();
  PairKinematics k = along({1, 0, 0}, 0.05);
  k.v_i = {0.0, 0.01, 0.0};  // pure tangential slip
  Vec3 s_c{};
  BondState b{0.05, 1.0, {0.0, 0.002, 0.0}, true};
  const PairResult r = p.evaluate(k, s_c, &b);
  // s_b += v_t dt, then F_t = -k_t^bond s_b - zeta v_t.
  EXPECT_TRUE(near(b.s_b.y, 0.002 + 0.01 * 0.0444, 1e-13));
  EXPECT_TRUE(near(r.force.y, -0.00555556 * b.s_b.y - 0.5 * 0.01, 1e-12));
  EXPECT_TRUE(near(r.force.x, 0.0, 0.0, 1e-16));  // at the rest gap: no normal force
  // In contact s_b still integrates v_t (docs/model.md: s_b is the integral of v_t)
  // and, by default, the bond's spring (not its dashpot) acts beside the glass
  // contact's spring-dashpot; with bond.shear_in_contact = "none" only the glass
  // acts. Slow enough to stay below the cap: 0.5 * 0.001 + k_t s < mu F_n = 0.003.
  for (bool bond_shear : {true, false}) {
    PairInteraction q = p;
    q.bond_shear_in_contact = bond_shear;
    PairKinematics kc = along({1, 0, 0}, -0.001);
    kc.v_i = {0.0, 0.001, 0.0};
    Vec3 s_c2{};
    BondState bc{0.05, 1.0, {0.0, 0.002, 0.0}, true};
    const PairResult rc = q.evaluate(kc, s_c2, &bc);
    EXPECT_TRUE(near(bc.s_b.y, 0.002 + 0.001 * 0.0444, 1e-13));
    EXPECT_TRUE(near(s_c2.y, 0.001 * 0.0444, 1e-13));
    const double glass = -0.0564236 * s_c2.y - 0.5 * 0.001;
    const double bridge = bond_shear ? -0.00555556 * bc.s_b.y : 0.0;
    EXPECT_TRUE(near(rc.force.y, glass + bridge, 1e-12)) << bond_shear;
  }
}

TEST(PairInteraction, BondBreaksAtTheThresholdAndThenCarriesNothing) {
  const PairInteraction p = law();
  const double thr = 0.0532 * 0.0532;
  const double delta_0 = 0.05;
  // Tension just below / at-or-above: the stretch as the law recovers it from
  // positions carries a rounding of ~1e-16 / 0.05; 1e-9 relative is well clear.
  for (double f : {1.0 - 1e-9, 1.0 + 1e-9}) {
    BondState b{delta_0, thr, {}, true};
    Vec3 s_c{};
    const PairResult r = p.evaluate(along({0, 1, 0}, delta_0 + f * 0.0532), s_c, &b);
    const bool should = f > 1.0;
    EXPECT_EQ(r.broke, should) << f;
    EXPECT_EQ(b.intact, !should);
    if (should) {
      EXPECT_EQ(r.force, Vec3{});  // broken and apart: no force in this very step
      EXPECT_TRUE(near(r.break_dr, 0.0532 * f, 1e-9));
    } else {
      EXPECT_TRUE(near(r.force.y, -0.1 * 0.0532 * f, 1e-9));
    }
  }
  // Pure shear at sqrt(12) times the normal value (s_b already in the plane).
  for (double f : {1.0 - 1e-9, 1.0 + 1e-9}) {
    BondState b{delta_0, thr, {0.0, 0.0, std::sqrt(12.0 * thr) * f}, true};
    Vec3 s_c{};
    const PairResult r = p.evaluate(along({0, 1, 0}, delta_0), s_c, &b);
    EXPECT_EQ(r.broke, f > 1.0) << f;
    if (r.broke) {
      EXPECT_TRUE(near(r.break_s_b2, 12.0 * thr * f * f, 1e-12));
    }
  }
  // A bond that breaks while overlapping leaves the bare glass contact.
  {
    BondState b{0.03, 1e-4, {}, true};  // |dr| = 0.04 > 0.01
    Vec3 s_c{};
    const PairResult r = p.evaluate(along({1, 0, 0}, -0.01), s_c, &b);
    EXPECT_TRUE(r.broke);
    EXPECT_TRUE(near(r.force.x, 0.01, 1e-10));  // -k_n delta_n only, no k_n^bond delta_0
  }
}

}  // namespace
}  // namespace cgdem

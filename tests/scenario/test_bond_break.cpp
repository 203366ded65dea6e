// docs/model.md section 8: a bond stretched slowly breaks at exactly the critical
// stretch of section 4 (to within one step's increment of the stretch), in pure
// shear at sqrt(12) times that; the BreakEvent records the pair, the rest gap
// and energies that add up to U_s = (pi d^2 / 4) G (within one step's overshoot).
// Both `bond.modulus` rules. Through the real Simulation.
//
// Two rigs:
// - a chain bottom-clamped bead / free bead / top-clamped bead, pulled (or
//   pushed) by the loading of boundary/: the realistic quasi-static path;
// - two "heavy" beads (mass and inertia set to 1e20 after construction, so the
//   bond forces cannot change their motion: a kinematic rig) moved apart at a
//   fixed rate, or spun so that the contact points slide past each other while
//   the centres stay put: pure shear, dr = 0 exactly.

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "cgdem/io/config.hpp"
#include "cgdem/law/griffith.hpp"
#include "cgdem/sim/simulation.hpp"
#include "rig.hpp"
#include "support.hpp"

namespace cgdem {
namespace {

using test::index_of;
using test::make_bond;
using test::near;
using test::OneThread;

Griffith griffith_of(const Config& c) {
  return Griffith{c.material.surface_energy, c.material.bond_diameter,
                  c.material.bond_normal_stiffness, c.bond.modulus_rule, c.bond.modulus};
}

double peel_energy(const Config& c) {
  const double d = c.material.bond_diameter;
  return std::numbers::pi * d * d / 4.0 * c.material.surface_energy;
}

double gap_of(const Particles& p, std::size_t i, std::size_t j) {
  return norm(p.position[i] - p.position[j]) - 0.5 * (p.diameter[i] + p.diameter[j]);
}

struct Rule {
  BondModulusRule rule;
  double delta_0;
  double model_md;  ///< the critical stretch docs/model.md prints
  double digits;    ///< half a unit of its last printed digit
};

Config config_of(const Rule& r) {
  Config c = default_config();
  c.bond.modulus_rule = r.rule;
  return c;
}

// ---------------------------------------------------------------- heavy rig

class HeavyRig : public ::testing::TestWithParam<Rule> {};

struct HeavyResult {
  BreakEvent ev;
  double before;  ///< the criterion's variable (|dr| or |s_b|) one step before the break
  double at;      ///< and at the break
  std::uint64_t step;
  double dt;
};

// Runs the rig until the bond breaks. `shear`: spin the beads (pure shear);
// otherwise move them apart at `rate` (or together when rate < 0).
HeavyResult run_heavy(const Config& cfg, double delta_0, bool shear, double rate) {
  const Vec3 n{0.6, 0.0, 0.8};  // from bead 17 to bead 42
  const Vec3 c0{4.0, 3.0, 5.0};
  Sample s;
  s.cylinder = {10.0, 12.0};
  s.particles.add(17, c0, 1.0);  // ids != indices: the event must map them
  s.particles.add(42, c0 + (1.0 + delta_0) * n, 1.0);
  s.bonds.push_back(make_bond(cfg, s.particles, 0, 1));  // rest gap = the actual gap: dr = 0
  const double rest_gap = s.bonds[0].rest_gap;
  Simulation sim(s, cfg);
  auto& p = sim.particles();
  for (std::size_t k = 0; k < 2; ++k) {
    p.mass[k] = 1e20;     // forces of ~1e-2 change v by ~1e-24 per step: below the
    p.inertia[k] = 1e20;  // rounding of v ~ 1e-4; the motion is prescribed.
  }
  const std::size_t i = index_of(p, 42), j = index_of(p, 17);
  if (shear) {
    // w_i = w_j = W y: v_t = n x (D/2)(w_i + w_j) = W (n x y); centres fixed.
    p.omega[i] = {0.0, rate, 0.0};
    p.omega[j] = {0.0, rate, 0.0};
  } else {
    p.velocity[i] = 0.5 * rate * n;
    p.velocity[j] = -0.5 * rate * n;
  }
  HeavyResult out{};
  out.dt = sim.dt();
  double prev = 0.0;
  for (int step = 0; step < 200000; ++step) {
    sim.step();
    const double cur = shear ? norm(sim.bonds()[0].s_b) : std::abs(gap_of(p, 0, 1) - rest_gap);
    auto breaks = sim.take_breaks();
    if (!breaks.empty()) {
      EXPECT_EQ(breaks.size(), 1u);
      EXPECT_FALSE(sim.bonds()[0].intact);
      EXPECT_EQ(sim.intact_bonds(), 0u);
      out.ev = breaks[0];
      out.before = prev;
      out.at = cur;
      out.step = sim.step_count();
      return out;
    }
    EXPECT_TRUE(sim.bonds()[0].intact);
    prev = cur;
  }
  ADD_FAILURE() << "the bond never broke";
  return out;
}

TEST_P(HeavyRig, TensionBreaksAtTheCriticalStretch) {
  const OneThread one;
  const Rule r = GetParam();
  const Config cfg = config_of(r);
  const double l =
      bond_length(r.delta_0, 1.0, 1.0, cfg.material.bond_diameter, cfg.bond.cap_height);
  const double dr_c = std::sqrt(griffith_of(cfg).threshold(l));
  const double rate = 2e-4;  // relative speed: the stretch grows by rate dt = 8.9e-6 per step
  const HeavyResult h = run_heavy(cfg, r.delta_0, false, rate);
  // The break happens at the first step where the stretch reaches dr_c: not before
  // (the previous step was below) and not later (this step is at or above).
  EXPECT_LT(h.before, dr_c);
  EXPECT_GE(h.at, dr_c);
  // One step's increment is rate dt (the motion is prescribed): the overshoot is
  // at most that, plus rounding of the positions (~1e-15).
  const double increment = rate * h.dt;
  EXPECT_TRUE(near(h.at - h.before, increment, 1e-9, 1e-15));
  EXPECT_TRUE(near(h.at, dr_c, 0.0, increment));
  // And docs/model.md's printed values (their 2-3 significant digits).
  EXPECT_TRUE(near(h.at, r.model_md, 0.0, r.digits + increment));
  // The event names the two beads by id (in the engine's internal order).
  EXPECT_EQ(std::minmax(h.ev.id_i, h.ev.id_j), std::minmax(17u, 42u));
  EXPECT_EQ(h.ev.step, h.step);
  EXPECT_TRUE(near(h.ev.time, static_cast<double>(h.step) * h.dt, 1e-12));  // t = n dt
  EXPECT_TRUE(near(h.ev.rest_gap, r.delta_0, 0.0, 1e-14));  // the gap of |r| ~ 1: rounding
  // U_s <= energy <= U_s (dr / dr_c)^2: the overshoot of one step, ~2 increment / dr_c.
  const double U_s = peel_energy(cfg);
  const double e = h.ev.normal_energy + h.ev.tangential_energy;
  EXPECT_GE(e, U_s * (1.0 - 1e-12));  // 1e-12: rounding of the energy formula
  EXPECT_LE(e, U_s * (h.at / dr_c) * (h.at / dr_c) * (1.0 + 1e-12));
  EXPECT_TRUE(near(h.ev.tangential_energy, 0.0, 0.0, 1e-20 + 1e-12 * U_s));  // pure tension
}

TEST_P(HeavyRig, PureShearBreaksAtSqrt12TimesTheCriticalStretch) {
  const OneThread one;
  const Rule r = GetParam();
  const Config cfg = config_of(r);
  const double l =
      bond_length(r.delta_0, 1.0, 1.0, cfg.material.bond_diameter, cfg.bond.cap_height);
  const double s_c = std::sqrt(12.0) * std::sqrt(griffith_of(cfg).threshold(l));
  const double W = 4e-4;  // |v_t| = D W = 4e-4: s_b grows by 1.8e-5 per step
  const HeavyResult h = run_heavy(cfg, r.delta_0, true, W);
  EXPECT_LT(h.before, s_c);
  EXPECT_GE(h.at, s_c);
  const double increment = W * h.dt;
  EXPECT_TRUE(near(h.at - h.before, increment, 1e-9));  // s_b += v_t dt exactly, in a fixed plane
  EXPECT_TRUE(near(h.at, s_c, 0.0, increment));
  EXPECT_TRUE(near(h.at / std::sqrt(12.0), r.model_md, 0.0, r.digits + increment));
  EXPECT_EQ(std::minmax(h.ev.id_i, h.ev.id_j), std::minmax(17u, 42u));
  const double U_s = peel_energy(cfg);
  EXPECT_GE(h.ev.tangential_energy, U_s * (1.0 - 1e-12));
  EXPECT_LE(h.ev.tangential_energy, U_s * (h.at / s_c) * (h.at / s_c) * (1.0 + 1e-12));
  // dr = 0 to rounding of the gap (~1e-16): its energy is ~1e-30.
  EXPECT_TRUE(near(h.ev.normal_energy, 0.0, 0.0, 1e-12 * U_s));
  // The midpoint of the two (fixed) centres.
  EXPECT_TRUE(near(h.ev.midpoint.x, 4.0 + 0.5 * (1.0 + r.delta_0) * 0.6, 1e-14));
  EXPECT_TRUE(near(h.ev.midpoint.z, 5.0 + 0.5 * (1.0 + r.delta_0) * 0.8, 1e-14));
}

TEST_P(HeavyRig, CompressionBreaksTooWhenTheGapAllowsIt) {
  const OneThread one;
  // "dr enters squared: a bond closed far enough breaks too" -- if dr_c < delta_0,
  // before the beads touch.
  const Rule r = GetParam();
  const Config cfg = config_of(r);
  const double l =
      bond_length(r.delta_0, 1.0, 1.0, cfg.material.bond_diameter, cfg.bond.cap_height);
  const double dr_c = std::sqrt(griffith_of(cfg).threshold(l));
  if (dr_c >= r.delta_0) GTEST_SKIP() << "the beads touch before the bond is closed that far";
  const double rate = -2e-4;
  const HeavyResult h = run_heavy(cfg, r.delta_0, false, rate);
  EXPECT_LT(h.before, dr_c);
  EXPECT_GE(h.at, dr_c);
  // Within one step's closure 2e-4 dt; the energy within twice that relative.
  EXPECT_TRUE(near(h.at, dr_c, 0.0, 2e-4 * h.dt));
  EXPECT_TRUE(near(h.ev.normal_energy, peel_energy(cfg), 2.0 * 2e-4 * h.dt / dr_c));
}

INSTANTIATE_TEST_SUITE_P(BothRules, HeavyRig,
                         ::testing::Values(Rule{BondModulusRule::material, 0.0, 0.0532, 5e-5},
                                           Rule{BondModulusRule::material, 0.1, 0.082, 5e-4},
                                           Rule{BondModulusRule::from_stiffness, 0.0, 0.0164, 5e-5},
                                           Rule{BondModulusRule::from_stiffness, 0.1, 0.0164,
                                                5e-5}));

// ---------------------------------------------------------------- loaded chain

// Bottom-clamped A, free B, top-clamped C on a vertical line; the loading moves A
// at `velocity` (negative: downwards, pulling). Bond A-B has rest gap delta_ab,
// B-C delta_bc. Returns the first break and the stretch of the bond that broke
// one step before and at the break.
struct ChainResult {
  BreakEvent ev;
  double before = 0.0, at = 0.0;  // |dr| of the bond that broke, step before / at
  double max_increment = 0.0;     // largest step-to-step change of either |dr|
  double height = 0.0;            // H of the sample (for the strain)
  double dt = 0.0;
  std::size_t breaks = 0;
};

ChainResult load_chain(const Config& base, double delta_ab, double delta_bc, double velocity) {
  Config cfg = base;
  cfg.loading.clamp_depth = 0.5;
  cfg.loading.velocity = velocity;
  Sample s;
  const double zA = 0.25, zB = zA + 1.0 + delta_ab, zC = zB + 1.0 + delta_bc;
  s.cylinder = {5.0, zC + 0.25};  // H: A within 0.5 of the bottom, C within 0.5 of the top
  s.particles.add(0, {0.0, 0.0, zA}, 1.0);
  s.particles.add(1, {0.0, 0.0, zB}, 1.0);
  s.particles.add(2, {0.0, 0.0, zC}, 1.0);
  s.bonds.push_back(make_bond(cfg, s.particles, 0, 1));
  s.bonds.push_back(make_bond(cfg, s.particles, 1, 2));
  Simulation sim(s, cfg);
  const auto& p = sim.particles();
  const std::size_t at[3] = {index_of(p, 0), index_of(p, 1), index_of(p, 2)};
  EXPECT_EQ(p.family[at[0]], Family::bottom);
  EXPECT_EQ(p.family[at[1]], Family::free);
  EXPECT_EQ(p.family[at[2]], Family::top);
  ChainResult out;
  out.height = s.cylinder.height;
  out.dt = sim.dt();
  double prev[2] = {0.0, 0.0};
  for (int step = 0; step < 400000; ++step) {
    sim.step();
    double dr[2];
    for (std::size_t b = 0; b < 2; ++b) {
      dr[b] = std::abs(gap_of(p, at[b], at[b + 1]) - s.bonds[b].rest_gap);
      if (step > 0) out.max_increment = std::max(out.max_increment, std::abs(dr[b] - prev[b]));
    }
    auto brk = sim.take_breaks();
    if (!brk.empty()) {
      out.ev = brk[0];
      out.breaks = brk.size();
      const std::uint32_t b = std::min(brk[0].id_i, brk[0].id_j);  // bond (b, b+1) by id
      out.before = prev[b];
      out.at = dr[b];
      return out;
    }
    prev[0] = dr[0];
    prev[1] = dr[1];
  }
  ADD_FAILURE() << "no break";
  return out;
}

TEST(LoadedChain, PulledBondBreaksAtTheCriticalStretch) {
  const OneThread one;
  // Material rule: B-C (delta_0 = 0) breaks at 0.0532 while A-B (delta_0 = 0.1,
  // critical 0.082) carries the same force, hence the same stretch: B-C goes first.
  const Config cfg = default_config();
  const double v = -1e-4;
  const ChainResult r = load_chain(cfg, 0.1, 0.0, v);
  const double l = bond_length(0.0, 1.0, 1.0, cfg.material.bond_diameter, cfg.bond.cap_height);
  const double dr_c = std::sqrt(griffith_of(cfg).threshold(l));
  EXPECT_EQ(r.breaks, 1u);
  EXPECT_EQ(std::minmax(r.ev.id_i, r.ev.id_j), std::minmax(1u, 2u));
  EXPECT_TRUE(near(r.ev.rest_gap, 0.0, 0.0, 1e-15));  // rounding of a gap of O(1) coordinates
  // At, not before: the previous step was below, this one at or above.
  EXPECT_LT(r.before, dr_c);
  EXPECT_GE(r.at, dr_c);
  // Quasi-static: B moves at v/2 plus an oscillation of velocity amplitude v/2
  // (it starts at rest), so one step changes a stretch by at most ~ |v| dt = 4.4e-6
  // (5 % margin for the discrete scheme); the break is within one such step.
  EXPECT_LT(r.max_increment, 1.05 * std::abs(v) * r.dt);
  EXPECT_TRUE(near(r.at, dr_c, 0.0, r.at - r.before));
  const double U_s = peel_energy(cfg);
  EXPECT_GE(r.ev.normal_energy, U_s * (1.0 - 1e-12));  // rounding of the energy formula
  EXPECT_LE(r.ev.normal_energy, U_s * (r.at / dr_c) * (r.at / dr_c) * (1.0 + 1e-12));
  EXPECT_EQ(r.ev.tangential_energy, 0.0);  // on the axis: no tangential motion at all
  // The strain of the event: displacement of the bottom layer v t over H.
  EXPECT_TRUE(near(r.ev.strain, v * r.ev.time / r.height, 1e-12));
  EXPECT_TRUE(near(r.ev.time, static_cast<double>(r.ev.step) * r.dt, 1e-12));
}

TEST(LoadedChain, FromStiffnessBondClosedFarEnoughBreaks) {
  const OneThread one;
  // From-stiffness: the threshold is 0.0164 for every bond, less than delta_0 = 0.1:
  // pushing A up closes both bonds; one breaks at |dr| = 0.0164, before any contact.
  Config cfg = default_config();
  cfg.bond.modulus_rule = BondModulusRule::from_stiffness;
  const double v = 1e-4;
  const ChainResult r = load_chain(cfg, 0.1, 0.1, v);
  const double l = bond_length(0.1, 1.0, 1.0, cfg.material.bond_diameter, cfg.bond.cap_height);
  const double dr_c = std::sqrt(griffith_of(cfg).threshold(l));
  ASSERT_GE(r.breaks, 1u);
  // Both bonds carry the same force; which goes first is decided by B's small
  // oscillation. Whichever it is, it broke at its critical closure.
  EXPECT_LT(r.before, dr_c);
  EXPECT_GE(r.at, dr_c);
  EXPECT_LT(r.max_increment, 1.05 * v * r.dt);
  EXPECT_TRUE(near(r.at, dr_c, 0.0, r.at - r.before));
  EXPECT_TRUE(near(r.ev.rest_gap, 0.1, 1e-12));
  const double U_s = peel_energy(cfg);
  EXPECT_GE(r.ev.normal_energy, U_s * (1.0 - 1e-12));
  EXPECT_LE(r.ev.normal_energy, U_s * (r.at / dr_c) * (r.at / dr_c) * (1.0 + 1e-12));
}

}  // namespace
}  // namespace cgdem

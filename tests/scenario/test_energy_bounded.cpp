// docs/model.md section 8: with zeta = 0 and no breaking, the total energy (kinetic +
// elastic, from Simulation::observe) stays bounded over 10^6 steps.
//
// A bonded tetrahedron (rest gaps 0.03) with random velocities and spins; fast
// enough that its bonds keep closing into glass contact and opening again, or
// slow enough that they never do. Coulomb slip is dissipative even with zeta = 0,
// so with friction "bounded" means: never (materially) above the start.
//
// Also a two-bead case for the bond's tangential spring across a contact. s_b
// integrates v_t since the bond was made; were its spring silent while the beads
// overlap (bond.shear_in_contact = "none", docs/model.md section 3 as written), the
// 1/2 k_t^bond (|s_open|^2 - |s_close|^2) gained in contact would appear from
// nothing at the opening (measured +3.2 % for the pair below, and x 2000 in
// 2 10^5 steps for the tetrahedron). With the spring acting ("spring", the
// default) that energy is paid for by the work of the spring.

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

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

Config conservative_config() {
  Config cfg = default_config();
  cfg.loading.clamp_depth = 0.0;
  cfg.material.damping = 0.0;
  cfg.material.surface_energy = 1e6;  // Griffith threshold ~1e4 D^2: nothing breaks
  return cfg;
}

struct Record {
  double e0 = 0.0, e_max = 0.0, e_min = 0.0, e_last = 0.0;
  std::size_t contact_samples = 0, samples = 0;
  bool finite = true;
  std::size_t breaks = 0;
};

Record run_tetrahedron(const Config& cfg, double speed, std::uint64_t steps) {
  const double a = 1.03;  // bonded at rest gap 0.03
  const Vec3 o{5.0, 5.0, 5.0};
  Sample s;
  s.cylinder = {10.0, 12.0};
  s.particles.add(0, o, 1.0);
  s.particles.add(1, o + Vec3{a, 0.0, 0.0}, 1.0);
  s.particles.add(2, o + Vec3{0.5 * a, a * std::sqrt(3.0) / 2.0, 0.0}, 1.0);
  s.particles.add(3, o + Vec3{0.5 * a, a * std::sqrt(3.0) / 6.0, a * std::sqrt(2.0 / 3.0)}, 1.0);
  for (std::uint32_t i = 0; i < 4; ++i) {
    for (std::uint32_t j = i + 1; j < 4; ++j) s.bonds.push_back(make_bond(cfg, s.particles, i, j));
  }
  Simulation sim(s, cfg);
  auto& p = sim.particles();
  std::mt19937_64 rng(2024);
  std::normal_distribution<double> g(0.0, 1.0);
  for (std::uint32_t id = 0; id < 4; ++id) {
    const std::size_t i = index_of(p, id);
    p.velocity[i] = speed * Vec3{g(rng), g(rng), g(rng)};
    p.omega[i] = 2.0 * speed * Vec3{g(rng), g(rng), g(rng)};
  }
  auto energy = [&] {
    const Observables ob = sim.observe();
    return std::pair{ob.kinetic_energy + ob.elastic_energy, ob.contacts};
  };
  Record r;
  r.e0 = r.e_max = r.e_min = energy().first;
  for (std::uint64_t n = 1; n <= steps; ++n) {
    sim.step();
    if (n % 20 == 0) {
      const auto [e, contacts] = energy();
      r.finite = r.finite && std::isfinite(e);
      r.e_max = std::max(r.e_max, e);
      r.e_min = std::min(r.e_min, e);
      r.e_last = e;
      ++r.samples;
      if (contacts > 0) ++r.contact_samples;
    }
  }
  r.breaks = sim.take_breaks().size();
  EXPECT_EQ(sim.intact_bonds(), 6u);
  return r;
}

TEST(EnergyBounded, TenToTheSixStepsWithContactsAndFriction) {
  // The default material (friction, tangential springs) with zeta = 0: 10^6 steps.
  // Slip dissipates, so the energy may fall (it does, to ~30 %); it must never rise
  // materially above the start. Measured: at most +1.1 %, early on. Two sources
  // explain that much, neither a blow-up: (i) Verlet's error at each opening or
  // closing of a contact (the stiffness jumps from 0.1 to 1.1 between steps), of
  // either sign: a random walk that reaches +-1 % over 10^6 steps even without any
  // tangential force (EnergyBounded.FrictionlessNormalForcesOnly); (ii) the bond's
  // tangential spring across a contact (EnergyBounded.BondedPairSlidingThroughAContact).
  // A 3 % band still catches any steady source (a drift of 3e-8 per step).
  const OneThread one;
  const Record r = run_tetrahedron(conservative_config(), 0.03, 1000000);
  RecordProperty("e_max_over_e0", std::to_string(r.e_max / r.e0));
  RecordProperty("e_last_over_e0", std::to_string(r.e_last / r.e0));
  EXPECT_TRUE(r.finite);
  EXPECT_EQ(r.breaks, 0u);
  EXPECT_GT(r.contact_samples, 100u);  // contacts really happen
  EXPECT_LE(r.e_max, 1.03 * r.e0);
  EXPECT_LE(r.e_last, r.e0);
  EXPECT_GT(r.e_last, 0.0);
}

TEST(EnergyBounded, BondedTetrahedronWithoutContactsConservesEnergy) {
  // Slow enough that no bond closes its 0.03 gap: springs only (normal and
  // tangential, with rotations). Verlet conserves a shadow energy; the plain energy
  // fluctuates by ~(omega dt)^2 / 4 with omega_max ~ sqrt(4 k_n^bond / m) = 0.63:
  // 2e-4, and must not drift (a 1e-3 band catches a drift of 5e-9 per step).
  const OneThread one;
  const Record r = run_tetrahedron(conservative_config(), 0.002, 200000);
  EXPECT_TRUE(r.finite);
  EXPECT_EQ(r.contact_samples, 0u);
  EXPECT_TRUE(near(r.e_max, r.e0, 1e-3));
  EXPECT_TRUE(near(r.e_min, r.e0, 1e-3));
  EXPECT_TRUE(near(r.e_last, r.e0, 1e-3));
}

TEST(EnergyBounded, FrictionlessNormalForcesOnly) {
  // No tangential springs at all (k_t = 0 for bonds and glass): the normal forces
  // derive from a potential, continuous at touching. What remains is Verlet's
  // error, (omega dt)^2 / 4 = 1e-3 of the energy in a glass contact (omega = 1.41)
  // as a fluctuation, plus the random walk of the opening/closing errors: measured
  // +-0.3 % over 2 10^5 steps, so a 1 % band.
  const OneThread one;
  Config cfg = conservative_config();
  cfg.material.bond_tangential_stiffness = 0.0;
  cfg.material.glass_tangential_stiffness = 0.0;
  const Record r = run_tetrahedron(cfg, 0.03, 200000);
  EXPECT_TRUE(r.finite);
  EXPECT_GT(r.contact_samples, r.samples / 10);
  EXPECT_TRUE(near(r.e_max, r.e0, 1e-2));
  EXPECT_TRUE(near(r.e_min, r.e0, 1e-2));
}

TEST(EnergyBounded, FrictionlessContactsWithBondTangentialSprings) {
  // Frictionless glass (k_t^glass = 0) but the bonds' tangential springs on, in
  // and out of contact: conservative. Beside the random walk of the contact
  // openings and closings (+-0.3 % here without tangential springs), the
  // tangent-plane rotation of six fast-turning springs errs by O(dt^2) per step:
  // measured -2.1 % at the lowest, +0.16 % at the highest over 2 10^5 steps. The
  // bands (+1 %, -5 %) catch any source (with the spring silent in contact the
  // energy grew x 1.4 in 10^4 steps) and a loss 2.5 x the one measured.
  const OneThread one;
  Config cfg = conservative_config();
  cfg.material.glass_tangential_stiffness = 0.0;
  const Record r = run_tetrahedron(cfg, 0.03, 200000);
  RecordProperty("e_max_over_e0", std::to_string(r.e_max / r.e0));
  RecordProperty("e_min_over_e0", std::to_string(r.e_min / r.e0));
  EXPECT_TRUE(r.finite);
  EXPECT_GT(r.contact_samples, r.samples / 10);
  EXPECT_LE(r.e_max, 1.01 * r.e0) << "energy grew to " << r.e_max / r.e0 << " x the start";
  EXPECT_GE(r.e_min, 0.95 * r.e0) << "energy fell to " << r.e_min / r.e0 << " x the start";
}

TEST(EnergyBounded, BondedPairSlidingThroughAContactGainsNoEnergy) {
  // Two bonded beads (rest gap 0.01), zeta = 0, frictionless glass, meeting
  // obliquely: they close the gap in 4 steps, slide ~0.11 over each other during
  // the ~50 steps of contact, and part. Nothing dissipates and nothing may be
  // created: the energy after the contact must equal the energy before, to the
  // Verlet fluctuation (omega dt)^2 / 4 = 1e-3 (glass contact, omega = 1.41).
  const OneThread one;
  Config cfg = conservative_config();
  cfg.material.glass_tangential_stiffness = 0.0;
  const Vec3 c0{5.0, 5.0, 5.0};
  Sample s;
  s.cylinder = {10.0, 12.0};
  s.particles.add(0, c0, 1.0);
  s.particles.add(1, c0 + Vec3{1.01, 0.0, 0.0}, 1.0);
  s.bonds.push_back(make_bond(cfg, s.particles, 0, 1, 0.01));
  Simulation sim(s, cfg);
  auto& p = sim.particles();
  const std::size_t A = index_of(p, 0), B = index_of(p, 1);
  p.velocity[A] = {0.025, -0.025, 0.0};
  p.velocity[B] = {-0.025, 0.025, 0.0};
  auto energy = [&] {
    const Observables o = sim.observe();
    return o.kinetic_energy + o.elastic_energy;
  };
  const double e0 = energy();
  double e_close = 0.0, s_close = 0.0, e_open = 0.0, s_open = 0.0, slid = 0.0;
  Vec3 d_close{};
  int phase = 0;
  for (int n = 1; n < 1000 && phase < 2; ++n) {
    sim.step();
    const double gap = norm(p.position[A] - p.position[B]) - 1.0;
    if (phase == 0 && gap <= 0.0) {
      phase = 1;
      e_close = energy();
      s_close = norm(sim.bonds()[0].s_b);
      d_close = p.position[A] - p.position[B];
    } else if (phase == 1 && gap > 0.0) {
      phase = 2;
      e_open = energy();
      s_open = norm(sim.bonds()[0].s_b);
      slid = norm(cross(p.position[A] - p.position[B], d_close));  // sin of the turn, distance ~1
    }
  }
  ASSERT_EQ(phase, 2);
  EXPECT_TRUE(near(e_close, e0, 1e-3));  // before the contact all is well
  EXPECT_GT(slid, 0.05);
  EXPECT_GT(s_open,
            5.0 * s_close);  // so the bridge was sheared while in contact  // the line of centres
                             // turned 0.05 rad in contact: frictionless, no spin, so it slid
  EXPECT_TRUE(near(e_open, e0, 2e-3)) << "gained " << (e_open - e0) / e0 * 100.0 << " %";
}

}  // namespace
}  // namespace cgdem

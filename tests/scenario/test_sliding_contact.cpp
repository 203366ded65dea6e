// docs/model.md section 8: a sliding contact of an isolated, unbonded pair through the
// real Simulation: |F_t| never exceeds mu |F_n|; the spheres spin up so as to
// reduce the slip; linear momentum is conserved; angular momentum (r x p about a
// fixed origin plus I w) is conserved up to the one term the model itself leaves
// unbalanced.
//
// What is exactly conserved and what is not: the force on j is exactly -F
// (linear momentum: to rounding). The torques use lever arms D/2 that ignore the
// overlap, so r_i x F + r_j x (-F) + T_i + T_j = delta_n (n x F_t) != 0 while the
// beads overlap and slide (see test_law_pair.cpp). Velocity Verlet then changes
// L by exactly h (G_n + G_{n+1}) per step, G = sum (r x F + T): this test checks
// that identity to rounding (the integrator adds nothing), and that the defect
// is small: |dL| <= (2 max|delta_n| / D) x (angular impulse of the torques).

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "cgdem/io/config.hpp"
#include "cgdem/sim/simulation.hpp"
#include "rig.hpp"
#include "support.hpp"

namespace cgdem {
namespace {

using test::index_of;
using test::near;
using test::OneThread;

Vec3 unit(Vec3 v) {
  return v * (1.0 / norm(v));
}

struct Totals {
  Vec3 p, L, G;
};

Totals totals(const Particles& p) {
  Totals t{};
  for (std::size_t i = 0; i < p.size(); ++i) {
    t.p += p.mass[i] * p.velocity[i];
    t.L += cross(p.position[i], p.mass[i] * p.velocity[i]) + p.inertia[i] * p.omega[i];
    t.G += cross(p.position[i], p.force[i]) + p.torque[i];
  }
  return t;
}

struct SlideRun {
  int steps = 0, contact_steps = 0, capped_steps = 0;
  double max_ratio = 0.0;  // max |F_t| / (mu |F_n|) over contact steps
  double max_overlap = 0.0;
  double torque_impulse = 0.0;  // sum dt |T_0|
  double defect_bound = 0.0;    // sum dt |G|
  Vec3 dL_predicted{};          // sum h (G_n + G_{n+1})
  Vec3 vt0{};                   // initial slip (0 relative to 1, tangential)
  Vec3 vt_end{};
  Totals start{}, end{};
  Vec3 dw0{}, dw1{};
  Vec3 n0{};
};

// Bead 0 (D = 1.03) hits bead 1 (D = 1) obliquely and slides over it, far from
// the origin and with a moving centre of mass so that r x p matters.
SlideRun slide(double normal_speed, double slip_speed, double zeta, bool spins = true) {
  Config cfg = default_config();
  cfg.loading.clamp_depth = 0.0;
  cfg.material.damping = zeta;
  const Vec3 n = unit({0.3, -0.2, 1.0});  // from 1 to 0
  const Vec3 t = unit(cross(n, {1.0, 0.0, 0.0}));
  const Vec3 c1{3.0, -2.0, 5.0};
  Sample s;
  s.cylinder = {10.0, 20.0};
  s.particles.add(0, c1 + (0.5 * (1.03 + 1.0) + 0.01) * n, 1.03);
  s.particles.add(1, c1, 1.0);
  Simulation sim(s, cfg);  // apart: zero forces, consistent with any velocities
  auto& p = sim.particles();
  const std::size_t A = index_of(p, 0), B = index_of(p, 1);  // beads 0 and 1
  const Vec3 V{0.01, 0.02, -0.005};
  p.velocity[A] = V - 0.5 * normal_speed * n + 0.5 * slip_speed * t;
  p.velocity[B] = V + 0.5 * normal_speed * n - 0.5 * slip_speed * t;
  if (spins) {
    p.omega[A] = {0.004, 0.0, -0.002};
    p.omega[B] = {-0.001, 0.003, 0.0};
  }
  const double dt = sim.dt();
  const double h = 0.5 * dt;
  const double mu = cfg.material.friction;
  auto slip = [&] {
    const Vec3 nn = unit(p.position[A] - p.position[B]);
    const Vec3 v = p.velocity[A] - p.velocity[B] +
                   cross(nn, 0.5 * p.diameter[A] * p.omega[A] + 0.5 * p.diameter[B] * p.omega[B]);
    return v - dot(v, nn) * nn;
  };
  SlideRun r;
  r.n0 = n;
  r.vt0 = slip();
  r.start = totals(p);
  const Vec3 w0 = p.omega[A], w1 = p.omega[B];
  Vec3 G_prev = r.start.G;
  bool touched = false;
  for (int k = 0; k < 5000; ++k) {
    sim.step();
    ++r.steps;
    const Totals now = totals(p);
    r.dL_predicted += h * (G_prev + now.G);
    r.defect_bound += dt * norm(now.G);
    G_prev = now.G;
    // The pair's force: on 0 it is F, on 1 exactly -F.
    EXPECT_EQ(p.force[B], -p.force[A]);
    const Vec3 nn = unit(p.position[A] - p.position[B]);
    const double gap = norm(p.position[A] - p.position[B]) - 0.5 * (p.diameter[A] + p.diameter[B]);
    const double fn = dot(p.force[A], nn);
    const Vec3 ft = p.force[A] - fn * nn;
    if (gap <= 0.0) {
      touched = true;
      ++r.contact_steps;
      r.max_overlap = std::max(r.max_overlap, -gap);
      r.torque_impulse += dt * norm(p.torque[A]);
      // |F_t| <= mu |F_n|: the decomposition of F back into n and t rounds at
      // ~1e-16 |F|; 1e-12 relative is far below any physical violation.
      EXPECT_LE(norm(ft), mu * std::abs(fn) * (1.0 + 1e-12) + 1e-15 * norm(p.force[A]))
          << "step " << k;
      const double ratio = norm(ft) / (mu * std::abs(fn));
      r.max_ratio = std::max(r.max_ratio, ratio);
      if (ratio > 1.0 - 1e-9) ++r.capped_steps;
      // The torques: T = (D/2) (-n) x F_t on both beads. F_t is recovered here from
      // F - (F.n) n, which rounds at ~1e-16 |F|: that is the tolerance's scale.
      const double tol_t = 1e-14 * norm(p.force[A]);
      EXPECT_TRUE(near(norm(p.torque[A] - 0.5 * p.diameter[A] * cross(-nn, ft)), 0.0, 0.0, tol_t));
      EXPECT_TRUE(near(norm(p.torque[B] - 0.5 * p.diameter[B] * cross(-nn, ft)), 0.0, 0.0, tol_t));
    } else {
      EXPECT_EQ(p.force[A], Vec3{});  // no bond: no cohesion, nothing while apart
      if (touched) break;
    }
  }
  EXPECT_TRUE(touched);
  r.end = totals(p);
  r.vt_end = slip();
  r.dw0 = p.omega[A] - w0;
  r.dw1 = p.omega[B] - w1;
  EXPECT_TRUE(sim.take_breaks().empty());
  return r;
}

void expect_momenta(const SlideRun& r) {
  // Linear momentum: each kick adds m (h/m) F to one bead and -m (h/m) F to the
  // other; the rounding (~1e-16 |p| with |p| ~ 0.05) random-walks over ~100 kicks:
  // ~1e-17. 1e-15 absolute.
  EXPECT_TRUE(near(r.end.p.x, r.start.p.x, 0.0, 1e-15));
  EXPECT_TRUE(near(r.end.p.y, r.start.p.y, 0.0, 1e-15));
  EXPECT_TRUE(near(r.end.p.z, r.start.p.z, 0.0, 1e-15));
  // Angular momentum: dL is exactly the trapezoid sum of G; the terms r x p of
  // size |r| |p| ~ 6 x 0.05 cancel, rounding ~1e-16 x 0.3 per step over ~200
  // steps: ~1e-14 at worst. 1e-13 absolute.
  const Vec3 dL = r.end.L - r.start.L;
  EXPECT_TRUE(near(dL.x, r.dL_predicted.x, 0.0, 1e-13));
  EXPECT_TRUE(near(dL.y, r.dL_predicted.y, 0.0, 1e-13));
  EXPECT_TRUE(near(dL.z, r.dL_predicted.z, 0.0, 1e-13));
  // The defect itself: |dL| <= sum dt |G| = sum dt |delta_n| |c| <= (2 max overlap / D_0)
  // x sum dt |T_0| (G = -delta_n c while T_0 = (D_0/2) c). Rounding: 1e-13.
  EXPECT_LE(norm(dL), r.defect_bound + 1e-13);
  EXPECT_LE(r.defect_bound, 2.0 * r.max_overlap / 1.03 * r.torque_impulse * (1.0 + 1e-9) + 1e-13);
}

TEST(SlidingContact, CoulombCapSpinUpAndMomenta) {
  const OneThread one;
  const SlideRun r = slide(0.04, 0.2, 0.5);
  RecordProperty("contact_steps", r.contact_steps);
  RecordProperty("capped_steps", r.capped_steps);
  RecordProperty("dL_over_torque_impulse",
                 std::to_string(norm(r.end.L - r.start.L) / r.torque_impulse));
  RecordProperty("max_overlap", std::to_string(r.max_overlap));
  EXPECT_GT(r.contact_steps, 20);
  // It really slid: the cap acted for a good part of the contact.
  EXPECT_GT(r.capped_steps, r.contact_steps / 4);
  EXPECT_LE(r.max_ratio, 1.0 + 1e-12);
  // Spin-up: F_t opposes the slip v_t0, so both torque levers c = (-n) x F_t lie
  // along n x v_t0, and the spins they produce move the contact points against the
  // slip: n x ((D_0/2) dw_0) . v_t0 < 0 and the same for bead 1.
  const Vec3 axis = unit(cross(r.n0, r.vt0));
  EXPECT_GT(dot(r.dw0, axis), 0.9 * norm(r.dw0));  // within ~25 degrees (n turns a little)
  EXPECT_GT(dot(r.dw1, axis), 0.9 * norm(r.dw1));
  EXPECT_LT(dot(cross(r.n0, 0.5 * 1.03 * r.dw0), r.vt0), 0.0);
  EXPECT_LT(dot(cross(r.n0, 0.5 * 1.0 * r.dw1), r.vt0), 0.0);
  // The slip was reduced.
  EXPECT_LT(norm(r.vt_end), norm(r.vt0));
  expect_momenta(r);
  // For the record: this defect is small but not zero.
  const Vec3 dL = r.end.L - r.start.L;
  EXPECT_GT(norm(dL), 0.0);
  EXPECT_LT(norm(dL), 0.02 * r.torque_impulse);
}

TEST(SlidingContact, WithoutDampingToo) {
  const OneThread one;
  // zeta = 0: the cap then compares the spring alone with mu k_n |delta_n|.
  const SlideRun r = slide(0.04, 0.2, 0.0);
  EXPECT_GT(r.capped_steps, r.contact_steps / 4);
  EXPECT_LE(r.max_ratio, 1.0 + 1e-12);
  EXPECT_LT(norm(r.vt_end), norm(r.vt0));
  expect_momenta(r);
}

TEST(SlidingContact, HeadOnCollisionConservesAngularMomentumExactly) {
  const OneThread one;
  // No slip and no spin: F_t = 0, so G = 0 and L is conserved to rounding.
  const SlideRun r = slide(0.04, 0.0, 0.5, false);
  EXPECT_GT(r.contact_steps, 20);
  expect_momenta(r);
  const Vec3 dL = r.end.L - r.start.L;
  EXPECT_TRUE(near(norm(dL), 0.0, 0.0, 1e-13));  // rounding, as in expect_momenta
  EXPECT_TRUE(near(r.torque_impulse, 0.0, 0.0, 1e-15));
}

// material.spin_signs = "printed" (docs/model.md section 3): the publication's
// signs flip the spin term of the contact velocity and the torque together.
// For one isolated pair that is a mirror image in the spins: u' = -(D/2) w'
// and w' = -w give the same contact velocity, so the centres move exactly as
// with the physical signs, bit for bit, while every spin and torque is exactly
// negated (the beads turn so as to increase the slip). Only a bead with
// several contacts can tell the two apart.
TEST(SlidingContact, PrintedSpinSignsMirrorThePairsSpins) {
  const OneThread one;
  struct Track {
    std::vector<Vec3> x, w, t;
  };
  const auto passage = [](SpinSigns signs) {
    Config cfg = default_config();
    cfg.loading.clamp_depth = 0.0;
    cfg.material.spin_signs = signs;
    const Vec3 n = unit({0.3, -0.2, 1.0});
    const Vec3 t = unit(cross(n, {1.0, 0.0, 0.0}));
    Sample s;
    s.cylinder = {10.0, 20.0};
    s.particles.add(0, (0.5 * (1.03 + 1.0) + 0.01) * n, 1.03);
    s.particles.add(1, {0.0, 0.0, 0.0}, 1.0);
    Simulation sim(s, cfg);
    auto& p = sim.particles();
    const std::size_t A = index_of(p, 0);
    p.velocity[A] = -0.02 * n + 0.02 * t;
    Track tr;
    for (int k = 0; k < 3000; ++k) {
      sim.step();
      tr.x.push_back(p.position[A]);
      tr.w.push_back(p.omega[A]);
      tr.t.push_back(p.torque[A]);
    }
    return tr;
  };
  const Track physical = passage(SpinSigns::physical), printed = passage(SpinSigns::printed);
  double spun = 0.0;
  for (std::size_t k = 0; k < physical.x.size(); ++k) {
    ASSERT_EQ(printed.x[k], physical.x[k]) << "step " << k;
    ASSERT_EQ(printed.w[k], -physical.w[k]) << "step " << k;
    ASSERT_EQ(printed.t[k], -physical.t[k]) << "step " << k;
    spun = std::max(spun, norm(physical.w[k]));
  }
  EXPECT_GT(spun, 1e-4);  // the passage did make the beads turn (a sliding contact)
}

}  // namespace
}  // namespace cgdem

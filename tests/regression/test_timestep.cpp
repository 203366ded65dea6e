// The time-step check covers what the integrator does, dashpots included
// (docs/model.md section 6): a step it accepts gives the physics of the
// default step, and the steps that gave wrong results with exit 0 are refused.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "cgdem/core/error.hpp"
#include "cgdem/sim/simulation.hpp"
#include "small_run.hpp"

namespace cgdem {
namespace {

double t_c(const Config& c) {
  return std::numbers::pi * std::sqrt(0.5 / c.material.glass_normal_stiffness);
}

TEST(Timestep, BoundIsTheRootOfTheStabilityCondition) {
  const Config c = test::small_config();
  const TimestepBound b = timestep_bound(c, 1.0);
  // Default material (k_n = 1, k_t = 0.0564 + 0.00556, zeta = 0.5), n = 12:
  // translation Omega = 8 (1 + 2 k_t), spin Omega = 40 k_t; Gamma = 40 zeta.
  const double k_t = c.material.glass_tangential_stiffness + c.material.bond_tangential_stiffness;
  EXPECT_NEAR(b.omega2, 8.0 * (1.0 + 2.0 * k_t), 1e-12);
  EXPECT_NEAR(b.gamma, 20.0, 1e-12);
  EXPECT_NEAR(b.omega2 * b.dt_max * b.dt_max + 2.0 * b.gamma * b.dt_max, 4.0, 1e-12);
  // Undamped, the bound is the leapfrog's 2 / omega.
  Config undamped = c;
  undamped.material.damping = 0.0;
  EXPECT_NEAR(timestep_bound(undamped, 1.0).dt_max, 2.0 / std::sqrt(b.omega2), 1e-12);
  // A bead of a tenth of the mean mass (diameter 0.46) among mean beads:
  // 5.8 neighbours fit around it, and its own modes set the bound.
  const double d = std::cbrt(0.1);
  const double n = 2.0 * 0.78 / (1.0 - std::sqrt(1.0 - 1.0 / ((1.0 + d) * (1.0 + d))));
  EXPECT_NEAR(n, 5.78, 0.01);
  EXPECT_NEAR(timestep_bound(c, 0.1).gamma, 5.0 * n / 3.0 * 0.5 / 0.1, 1e-9);
  EXPECT_LT(timestep_bound(c, 0.1).dt_max, b.dt_max);
}

TEST(Timestep, StepsThatGaveWrongPhysicsAreRefused) {
  // dt_fraction 10, 12 and 13 ran to exit 0 with wrong results on a
  // 182-bead sample (10: 68 breaks against 45, kinetic energy 1e5 x); the
  // check refuses them and names both keys.
  for (double fraction : {10.0, 12.0, 13.0, 20.0}) {
    const Config c = test::small_config({"run.dt_fraction=" + std::to_string(fraction)});
    try {
      Simulation sim(prepare_sample(c), c);
      FAIL() << "dt_fraction " << fraction << " accepted";
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("run.dt_fraction"), std::string::npos) << what;
      EXPECT_NE(what.find("material.damping"), std::string::npos) << what;
    }
  }
  // Undamped, dt_fraction 10 is stable and accepted.
  const Config undamped = test::small_config({"run.dt_fraction=10", "material.damping=0"});
  EXPECT_NO_THROW(Simulation(prepare_sample(undamped), undamped));
  // The default step stays accepted for the widest polydispersity (there it
  // gives the peak stress of t_c / 150 to 1e-4).
  const Config poly = test::small_config({"material.polydispersity=0.2"});
  EXPECT_NO_THROW(Simulation(prepare_sample(poly), poly));
}

TEST(Timestep, TheLargestAcceptedStepGivesTheDefaultPhysics) {
  // 5 % inside the bound: the quasi-static response (peak stress, breaks,
  // kinetic energy) is the default step's to within the integration error.
  const Config ref = test::small_config();
  const Sample sample = prepare_sample(ref);
  double min_mass = 1.0;
  for (double m : sample.particles.mass) min_mass = std::min(min_mass, m);
  const double fraction = 1.05 * t_c(ref) / timestep_bound(ref, min_mass).dt_max;
  const Config fast = test::small_config({"run.dt_fraction=" + std::to_string(fraction)});
  Simulation a(sample, ref);
  Simulation b(sample, fast);
  ASSERT_GT(b.dt(), 2.0 * a.dt());
  double peak_a = 0.0, peak_b = 0.0, ke_a = 0.0, ke_b = 0.0;
  const double t_end = ref.loading.final_strain * ref.sample.height / ref.loading.velocity;
  const double t_row = 1e-3 * ref.sample.height / ref.loading.velocity;
  for (double t = t_row; t <= t_end; t += t_row) {
    a.advance(static_cast<std::uint64_t>(std::llround((t - a.time()) / a.dt())));
    b.advance(static_cast<std::uint64_t>(std::llround((t - b.time()) / b.dt())));
    const Observables oa = a.observe(), ob = b.observe();
    peak_a = std::max(peak_a, oa.stress);
    peak_b = std::max(peak_b, ob.stress);
    ke_a = std::max(ke_a, oa.kinetic_energy);
    ke_b = std::max(ke_b, ob.kinetic_energy);
  }
  EXPECT_NEAR(peak_b, peak_a, 0.02 * peak_a);
  EXPECT_LT(ke_b, 3.0 * ke_a);  // an unstable step multiplies it by 1e2 to 1e5
  EXPECT_NO_THROW(b.check_health());
}

}  // namespace
}  // namespace cgdem

// docs/model.md section 8: two bonded beads pulled apart (no overlap) and released
// oscillate with angular frequency sqrt(k_n^bond / m_eff), undamped (the bond's
// normal spring has no dashpot: dissipation acts only while overlapping).
// Run through the real Simulation (velocity Verlet, pair list, laws).

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "cgdem/io/config.hpp"
#include "cgdem/law/griffith.hpp"
#include "cgdem/sim/simulation.hpp"
#include "rig.hpp"
#include "support.hpp"

namespace cgdem {
namespace {

using test::near;
using test::OneThread;

struct Case {
  double d_i, d_j;
};

class TwoBondedBeads : public ::testing::TestWithParam<Case> {};

TEST_P(TwoBondedBeads, OscillateUndampedAtTheBondFrequency) {
  const OneThread one;
  const Case cs = GetParam();
  Config cfg = default_config();  // zeta = 0.5: the bond's normal spring must not feel it
  cfg.loading.clamp_depth = 0.0;  // no clamped layers: an isolated pair
  const double rest_gap = 0.05;
  const double stretch0 = 0.02;
  // Along an oblique direction, away from the axes.
  const Vec3 e{1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0};
  const Vec3 c0{5.0, 5.0, 5.0};
  Sample s;
  s.cylinder = {10.0, 12.0};
  s.particles.add(0, c0, cs.d_j);
  s.particles.add(1, c0 + (0.5 * (cs.d_i + cs.d_j) + rest_gap + stretch0) * e, cs.d_i);
  const double l =
      bond_length(rest_gap, cs.d_j, cs.d_i, cfg.material.bond_diameter, cfg.bond.cap_height);
  s.bonds.push_back(Bond{0, 1, rest_gap, l});
  // Below the Griffith threshold (0.069 D at delta_0 = 0.05 with E_p = 1.8 MPa) with room.
  const Griffith g{cfg.material.surface_energy, cfg.material.bond_diameter,
                   cfg.material.bond_normal_stiffness, cfg.bond.modulus_rule, cfg.bond.modulus};
  ASSERT_LT(stretch0 * stretch0, 0.5 * g.threshold(l));

  Simulation sim(s, cfg);
  const double m_i = std::pow(cs.d_i, 3), m_j = std::pow(cs.d_j, 3);
  const double m_eff = m_i * m_j / (m_i + m_j);
  const double omega = std::sqrt(cfg.material.bond_normal_stiffness / m_eff);
  const double period = 2.0 * std::numbers::pi / omega;
  const double dt = sim.dt();
  const int steps = static_cast<int>(8.0 * period / dt);

  auto stretch = [&] {
    const auto& p = sim.particles();
    return norm(p.position[1] - p.position[0]) - 0.5 * (cs.d_i + cs.d_j) - rest_gap;
  };
  const double e0 = [&] {
    const auto o = sim.observe();
    return o.kinetic_energy + o.elastic_energy;
  }();
  EXPECT_TRUE(near(e0, 0.5 * cfg.material.bond_normal_stiffness * stretch0 * stretch0, 1e-12));

  // Velocity Verlet conserves a shadow energy; the plain energy of a harmonic
  // oscillator then fluctuates by a fraction (omega dt)^2 / 4 (~1e-4 here) and
  // does not drift.
  const double energy_tol = 1.1 * (omega * dt) * (omega * dt) / 4.0;
  std::vector<double> crossings;
  std::vector<double> peaks;
  double x_prev = stretch();
  double peak = std::abs(x_prev);
  for (int n = 1; n <= steps; ++n) {
    sim.step();
    const double x = stretch();
    if ((x_prev > 0.0) != (x > 0.0)) {
      crossings.push_back(sim.time() - dt + dt * x_prev / (x_prev - x));  // linear interpolation
      peaks.push_back(peak);
      peak = 0.0;
    }
    peak = std::max(peak, std::abs(x));
    x_prev = x;
    const Observables o = sim.observe();
    ASSERT_EQ(o.contacts, 0u) << "the beads must never touch (step " << n << ")";
    ASSERT_EQ(o.intact_bonds, 1u);
    // Gap between 0.03 and 0.07: no overlap, under the threshold.
    ASSERT_GT(x + rest_gap, 0.0);
    ASSERT_TRUE(near(o.kinetic_energy + o.elastic_energy, e0, energy_tol)) << "step " << n;
  }
  EXPECT_TRUE(sim.take_breaks().empty());
  ASSERT_GE(crossings.size(), 14u);
  // Period from the first and last zero crossings: 2 (t_last - t_first) / (count - 1).
  const double measured =
      2.0 * (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  // Verlet's frequency error is (omega dt)^2 / 24 = 1.6e-5 (equal beads, omega dt = 0.0199);
  // linear interpolation of a sinusoid's zero crossing errs by O((omega dt)^3) ~ 1e-6
  // of a step; 1e-4 leaves a factor 6 and still catches a 2 % wrong m_eff or k.
  RecordProperty("period_rel_error", std::to_string(measured / period - 1.0));
  EXPECT_TRUE(near(measured, period, 1e-4));
  // The discrete frequency of the scheme, (2/dt) asin(omega dt / 2), pins it tighter:
  // only the interpolation error remains (1e-6 relative at most over 8 periods).
  const double discrete = 2.0 * std::numbers::pi / ((2.0 / dt) * std::asin(0.5 * omega * dt));
  EXPECT_TRUE(near(measured, discrete, 1e-6));
  // Constant amplitude: each half period's largest |stretch| is the initial one,
  // to within the sampling of the extremum: 1 - cos(omega dt / 2) = (omega dt)^2 / 8 = 5e-5.
  for (std::size_t k = 1; k < peaks.size(); ++k) {  // the first segment starts at the extremum
    EXPECT_TRUE(near(peaks[k], stretch0, 1.1 * (omega * dt) * (omega * dt) / 8.0))
        << "half period " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(EqualAndUnequal, TwoBondedBeads,
                         ::testing::Values(Case{1.0, 1.0}, Case{1.02, 0.97}));

}  // namespace
}  // namespace cgdem

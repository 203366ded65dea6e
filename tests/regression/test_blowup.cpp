// A blow-up stops the run with a clear error (SimulationError naming the
// particle, the step and the strain).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cgdem/core/error.hpp"
#include "cgdem/sim/simulation.hpp"
#include "small_run.hpp"

namespace cgdem {
namespace {

TEST(Blowup, NonFiniteStateIsCaught) {
  const Config c = test::small_config();
  Simulation sim(prepare_sample(c), c);
  EXPECT_NO_THROW(sim.check_health());
  sim.particles().position[3].x = std::numeric_limits<double>::quiet_NaN();
  try {
    sim.check_health();
    FAIL() << "no error";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
  }
}

TEST(Blowup, ParticlesFlyingApartAreCaught) {
  const Config c = test::small_config();
  Simulation sim(prepare_sample(c), c);
  // A free particle shot out at 10 D per unit time leaves the sample within 20 steps of ~0.044.
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    if (sim.particles().family[i] == Family::free) {
      sim.particles().velocity[i] = {10.0, 0.0, 0.0};
      break;
    }
  }
  bool caught = false;
  for (int k = 0; k < 2000 && !caught; ++k) {
    sim.step();
    try {
      sim.check_health();
    } catch (const SimulationError& e) {
      caught = std::string(e.what()).find("flying apart") != std::string::npos;
    }
  }
  EXPECT_TRUE(caught);
}

}  // namespace
}  // namespace cgdem

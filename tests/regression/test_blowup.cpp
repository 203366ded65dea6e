// A blow-up stops the run with a clear error (SimulationError naming the
// particle, the step and the strain).

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <limits>

#include "cgdem/core/error.hpp"
#include "cgdem/io/checkpoint.hpp"
#include "cgdem/io/sample_io.hpp"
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

TEST(Blowup, BeadFasterThanTheStepAllowsIsCaught) {
  const Config c = test::small_config();
  Simulation sim(prepare_sample(c), c);
  // 10 D per unit time is 0.44 D per step of 0.044: far beyond any stable step.
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    if (sim.particles().family[i] == Family::free) {
      sim.particles().velocity[i] = {10.0, 0.0, 0.0};
      break;
    }
  }
  sim.step();
  try {
    sim.check_health();
    FAIL() << "no error";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("unstable"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("run.dt_fraction"), std::string::npos) << e.what();
  }
}

/// Index of the free bead farthest from the axis (on the side surface).
std::size_t outermost_free_bead(const Particles& p) {
  std::size_t best = 0;
  double best_rho = -1.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double rho = std::hypot(p.position[i].x, p.position[i].y);
    if (p.family[i] == Family::free && rho > best_rho) {
      best_rho = rho;
      best = i;
    }
  }
  return best;
}

TEST(Blowup, AFreedBeadDriftingAwayIsNotAFailure) {
  // A bead that the failure frees leaves the unconfined sample at a small
  // velocity and drifts on (no gravity): physics, not a blow-up. Here a
  // surface bead loses its bonds and drifts outward at 0.05 D per unit time
  // (0.002 D per step) until it is 40 D out, farther than the cylinder's own
  // size; the run stays healthy and counts it as escaped.
  // One thread: the drift rebuilds the pair list every ~25 steps, and on a
  // loaded machine every rebuild's barriers would cost a time slice.
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const Config c = test::small_config();
  Simulation sim(prepare_sample(c), c);
  const std::size_t i = outermost_free_bead(sim.particles());
  for (Bond& b : sim.edit_bonds()) {
    if (b.i == i || b.j == i) b.intact = false;
  }
  const Vec3 r0 = sim.particles().position[i];
  const double rho = std::hypot(r0.x, r0.y);
  EXPECT_EQ(sim.escaped_particles(), 0u);
  sim.particles().velocity[i] = Vec3{r0.x / rho, r0.y / rho, 0.0} * 0.05;
  const std::uint64_t steps = static_cast<std::uint64_t>(40.0 / 0.05 / sim.dt());
  for (std::uint64_t k = 0; k < steps; k += 1000) {
    sim.advance(1000);
    ASSERT_NO_THROW(sim.check_health()) << "step " << sim.step_count();
  }
  const Vec3 r = sim.particles().position[i];
  EXPECT_GT(std::hypot(r.x, r.y) - rho, 39.0);
  EXPECT_EQ(sim.escaped_particles(), 1u);
  omp_set_num_threads(threads);
}

TEST(Blowup, ABeadFarAwayDoesNotBreakThePairList) {
  // The cell grid covers the sample with a margin: a bead at 1e10 D sits in a
  // boundary cell instead of asking for 1e10 cells.
  const Config c = test::small_config();
  Simulation sim(prepare_sample(c), c);
  const std::size_t i = outermost_free_bead(sim.particles());
  for (Bond& b : sim.edit_bonds()) {
    if (b.i == i || b.j == i) b.intact = false;
  }
  sim.particles().position[i].x = 1e10;
  EXPECT_NO_THROW(sim.advance(100));
  EXPECT_NO_THROW(sim.check_health());
  EXPECT_EQ(sim.escaped_particles(), 1u);
}

}  // namespace
}  // namespace cgdem

namespace cgdem {
namespace {

TEST(Blowup, KineticEnergyBeyondTheWorkOfTheLoadingIsCaught) {
  // A checkpoint whose beads move at 0.5 D per unit time (0.02 D a step,
  // within the step check), a kinetic energy the loading never supplied:
  // the energy audit at the next series row stops the resumed run, and what
  // was written is kept.
  const Config c = test::small_config();
  RunOptions o;
  o.dir = test::scratch("blowup_energy");
  o.stop_after_steps = 10;
  ASSERT_EQ(run_compression(c, prepare_sample(c), o).status, "interrupted");
  {
    Simulation sim(read_sample(o.dir / "sample", c.material, c.bond), c);
    Checkpoint cp =
        read_checkpoint(o.dir / "checkpoint.bin",
                        {sim.particles().size(), std::as_const(sim).bonds().size(), sim.dt()});
    for (std::size_t i = 0; i < sim.particles().size(); ++i) {
      if (sim.particles().family[i] == Family::free) cp.state.velocity[i] = {0.5, 0.0, 0.0};
    }
    write_checkpoint(o.dir / "checkpoint.bin", cp.state, cp.driver);
  }
  o.stop_after_steps = 0;
  try {
    (void)resume_compression(o);
    FAIL() << "no error";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("exceeds the work the loading has done"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NE(read_file(o.dir / "summary.json").find("\"failed\""), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(o.dir / "series.csv"));
}

}  // namespace
}  // namespace cgdem

// Packs a small bonded cylinder and takes a few steps through the installed
// library, as a program of a user would.
#include <cstdio>

#include "cgdem/io/config.hpp"
#include "cgdem/prepare/prepare_sample.hpp"
#include "cgdem/sim/simulation.hpp"

int main() {
  cgdem::Config c = cgdem::default_config();
  c.sample.radius = 3.0;
  c.sample.height = 6.0;
  c.sample.phi = 0.5;
  c.loading.clamp_depth = 1.0;
  const cgdem::Sample s = cgdem::prepare_sample(c);
  cgdem::Simulation sim(s, c);
  for (int k = 0; k < 100; ++k) sim.step();
  std::printf("%zu particles, %zu bonds, strain %.3g\n", sim.particles().size(), sim.bonds().size(),
              sim.strain());
  return sim.particles().size() > 0 && !sim.bonds().empty() ? 0 : 1;
}

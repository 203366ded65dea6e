// The end-to-end oracle: the engine (pair list with rebuilds, thread
// partition, ghosts and halo, SIMD kernel and finishing pass, steps at once)
// against the plain serial stepper of reference_stepper.hpp, over 600 steps
// of fast compression with breaks, on 1 and 2 threads, both particle orders,
// steps at once on and off, clamped layers and platens.

#include <gtest/gtest.h>
#include <omp.h>

#include <cctype>
#include <string>
#include <unordered_map>
#include <vector>

#include "cgdem/sim/simulation.hpp"
#include "reference_stepper.hpp"
#include "small_run.hpp"

namespace cgdem {
namespace {

struct Case {
  int threads;
  const char* order;
  int steps_at_once;
  const char* ends;
  const char* material = "";  ///< an extra --set, or ""
};

class Oracle : public ::testing::TestWithParam<Case> {};

TEST_P(Oracle, EngineFollowsTheReferenceStepper) {
  const Case k = GetParam();
  // Fast loading (strain 0.06 in 600 steps) so that bonds break and the pair
  // list is rebuilt within a few hundred steps.
  std::vector<std::string> sets = {"loading.velocity=0.02",
                                   std::string("run.particle_order=\"") + k.order + "\"",
                                   "run.steps_at_once=" + std::to_string(k.steps_at_once),
                                   std::string("loading.ends=\"") + k.ends + "\""};
  if (*k.material) sets.emplace_back(k.material);
  const Config c = test::small_config(sets);
  const Sample sample = prepare_sample(c);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(k.threads);
  Simulation sim(sample, c);
  test::ReferenceStepper ref(sample, c);
  std::size_t breaks = 0;
  for (int chunk = 0; chunk < 12; ++chunk) {
    sim.advance(50);
    for (int s = 0; s < 50; ++s) ref.step();
    breaks += sim.take_breaks().size();
    // Same state, particle by particle (the engine reorders them: by id).
    const Particles& p = sim.particles();
    std::unordered_map<std::uint32_t, std::size_t> at;
    for (std::size_t i = 0; i < p.size(); ++i) at[p.id[i]] = i;
    const Particles& q = ref.particles();
    double dx = 0.0, dv = 0.0;
    for (std::size_t i = 0; i < q.size(); ++i) {
      const std::size_t e = at.at(q.id[i]);
      dx = std::max(dx, norm(p.position[e] - q.position[i]));
      dv = std::max(dv, norm(p.velocity[e] - q.velocity[i]));
    }
    // Round-off only (a reordered sum differs by ulps, and the dynamics are
    // damped): 1e-9 D is 10^7 times the round-off of a step and far below
    // any physical difference (a bead moves 1e-3 D per step here).
    if (chunk == 11) {
      std::printf("max |dx| %.3g D, |dv| %.3g, %zu breaks, %llu list builds\n", dx, dv, breaks,
                  static_cast<unsigned long long>(sim.pair_list_builds()));
    }
    ASSERT_LT(dx, 1e-9) << "step " << sim.step_count();
    ASSERT_LT(dv, 1e-9) << "step " << sim.step_count();
    EXPECT_NEAR(sim.stress(), ref.stress(), 1e-9 * std::max(1.0, std::abs(ref.stress())));
  }
  std::size_t broken = 0;
  for (const Bond& b : ref.bonds()) broken += b.intact ? 0 : 1;
  EXPECT_EQ(breaks, broken);
  EXPECT_GT(broken, 0u) << "the case must break bonds";
  EXPECT_GT(sim.pair_list_builds(), 2u) << "the case must rebuild the pair list";
  omp_set_num_threads(threads);
}

INSTANTIATE_TEST_SUITE_P(
    Engine, Oracle,
    ::testing::Values(Case{1, "morton", 1, "clamped"}, Case{2, "morton", 1, "clamped"},
                      Case{1, "slabs", 1, "clamped"}, Case{2, "slabs", 1, "clamped"},
                      Case{1, "slabs", 4, "clamped"}, Case{1, "morton", 4, "clamped"},
                      Case{1, "morton", 1, "platens"}, Case{2, "slabs", 1, "platens"},
                      // The laws' edge cases: no friction, no tangential springs, no dashpots.
                      Case{2, "morton", 1, "clamped", "material.friction=0"},
                      Case{2, "morton", 1, "clamped", "material.glass_tangential_ratio=0"},
                      Case{1, "morton", 1, "clamped", "material.bond_tangential_stiffness=0"},
                      Case{2, "morton", 1, "clamped", "material.damping=0"}),
    [](const auto& param_info) {
      const Case& k = param_info.param;
      std::string name = std::to_string(k.threads) + "threads_" + k.order + "_at_once" +
                         std::to_string(k.steps_at_once) + "_" + k.ends;
      if (*k.material) name += "_";
      for (const char* c = k.material; *c && *c != '='; ++c) {
        name += std::isalnum(static_cast<unsigned char>(*c)) ? *c : '_';
      }
      return name;
    });

}  // namespace
}  // namespace cgdem

// The end-to-end oracle: the engine (pair list with rebuilds, thread
// partition, ghosts and halo, SIMD kernel and finishing pass, steps at once)
// against the plain serial stepper of reference_stepper.hpp, bit for bit,
// over 600 steps of fast compression with breaks, on 1 and 2 threads, both
// particle orders, steps at once on and off, clamped layers and platens, and
// laws with friction, tangential springs or damping off. Both start from the
// sample in the engine's particle order, so that the reference's (i, j) loop
// is the engine's pair order and every sum has the same terms in the same order.

#include <gtest/gtest.h>
#include <omp.h>

#include <cctype>
#include <cstring>
#include <string>
#include <vector>

#include "cgdem/sim/particle_order.hpp"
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
  Sample sample = prepare_sample(c);
  sort_spatially(sample.particles, sample.bonds, c.run.particle_order);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(k.threads);
  Simulation sim(sample, c);
  test::ReferenceStepper ref(sample, c);
  const auto same = [](const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  std::size_t breaks = 0;
  for (int chunk = 0; chunk < 12; ++chunk) {
    sim.advance(50);
    for (int s = 0; s < 50; ++s) ref.step();
    breaks += sim.take_breaks().size();
    const Particles& p = sim.particles();
    const Particles& q = ref.particles();
    ASSERT_EQ(p.id, q.id) << "the engine kept the sample's order";
    std::size_t differ = 0;
    for (std::size_t i = 0; i < q.size(); ++i) {
      const bool equal = same(p.position[i], q.position[i]) && same(p.velocity[i], q.velocity[i]) &&
                         same(p.omega[i], q.omega[i]) && same(p.force[i], q.force[i]) &&
                         same(p.torque[i], q.torque[i]);
      differ += equal ? 0 : 1;
    }
    ASSERT_EQ(differ, 0u) << "particles whose x, v, w, F or T differ in a bit, step "
                          << sim.step_count();
    const double a = sim.stress();
    const double b = ref.stress();
    ASSERT_EQ(std::memcmp(&a, &b, sizeof a), 0) << a << " vs " << b;
    const Bonds& eb = sim.bonds();
    const Bonds& rb = ref.bonds();
    ASSERT_EQ(eb.size(), rb.size());
    for (std::size_t m = 0; m < rb.size(); ++m) {
      ASSERT_EQ(eb[m].intact, rb[m].intact) << "bond " << m;
      ASSERT_TRUE(same(eb[m].s_b, rb[m].s_b)) << "bond " << m;
    }
  }
  std::printf("%zu breaks, %llu list builds, every bit equal\n", breaks,
              static_cast<unsigned long long>(sim.pair_list_builds()));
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

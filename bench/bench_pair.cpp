// Micro-benchmarks of the pair interaction (law/pair_interaction.hpp):
// ns per bond-step (bonded, apart) and per contact-step (touching, sliding).

#include <benchmark/benchmark.h>

#include <vector>

#include "cgdem/law/pair_interaction.hpp"

namespace {

using cgdem::BondState;
using cgdem::PairInteraction;
using cgdem::PairKinematics;
using cgdem::Vec3;

PairInteraction law() {
  PairInteraction p;
  p.contact = {1.0, 0.0564, 0.5, 0.5};
  p.bond = {0.1, 0.00556, 0.5};
  p.dt = 0.0444;
  return p;
}

void BM_BondStep(benchmark::State& state) {
  const PairInteraction pi = law();
  PairKinematics k{
      {1.03, 0.01, 0.0}, {0, 0, 0}, {1e-4, 2e-5, 0}, {0, 0, 0}, {0, 0, 1e-4}, {0, 0, 0}, 1.0, 1.0};
  BondState b{0.02, 1e-2, {0, 1e-4, 0}, true};
  Vec3 s_c{};
  for (auto _ : state) {
    benchmark::DoNotOptimize(k);
    const auto r = pi.evaluate(k, s_c, &b);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_BondStep);

void BM_ContactStep(benchmark::State& state) {
  const PairInteraction pi = law();
  PairKinematics k{
      {0.999, 0.01, 0.0}, {0, 0, 0}, {1e-4, 2e-3, 0}, {0, 0, 0}, {0, 0, 1e-4}, {0, 0, 0}, 1.0, 1.0};
  Vec3 s_c{0, 1e-4, 0};
  for (auto _ : state) {
    benchmark::DoNotOptimize(k);
    const auto r = pi.evaluate(k, s_c, nullptr);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_ContactStep);

}  // namespace

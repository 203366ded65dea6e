// Benchmarks of the engine's pair kernel (sim/pair_kernel.hpp), the SIMD
// block loop that Simulation::compute_forces runs, in ns per pair-step:
//  - BM_KernelBondStep/N: N pairs, every one bonded and apart (the bulk of a
//    sample); 35,000 pairs (a default sample) fit in the last-level cache,
//    350,000 do not, and show what memory bandwidth costs;
//  - BM_KernelContactStep: every pair touching, bonded, sliding at the cap;
//  - BM_KernelDefaultSample: the listed pairs of the default sample (phi =
//    0.58) as they are after 200 steps of compression, with its mix of bonds
//    and contacts and its memory layout.
// The kernel's cost does not depend on the values (every lane takes every
// path), so the state is held still (zero velocities) to keep it steady.
// The engine's whole step (kernel, force sums, integration, list) is
// `cgdem bench`.

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "cgdem/io/config.hpp"
#include "cgdem/prepare/prepare_sample.hpp"
#include "cgdem/sim/pair_kernel.hpp"
#include "cgdem/sim/simulation.hpp"

namespace {

using namespace cgdem;

PairInteraction law() {
  PairInteraction p;
  p.contact = {1.0, 0.0564236, 0.5, 0.5};
  p.bond = {0.1, 0.00555556, 0.5};
  p.dt = 0.0444;
  return p;
}

// n pairs laid out as a list would hold them: particle k paired with k + 1 .. k + 3.
struct Pairs : PairSubset {
  std::vector<Vec3> x, v, w;
  std::vector<double> d;

  Pairs(std::size_t n, double gap, bool sliding) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const std::size_t np = n / 3 + 4;
    for (std::size_t i = 0; i < np; ++i) {
      x.push_back({(1.0 + gap) * static_cast<double>(i), 0.01 * u(rng), 0.01 * u(rng)});
      v.push_back({1e-4 * u(rng), (sliding ? 0.5 : 1e-4) * u(rng), 1e-4 * u(rng)});
      w.push_back({1e-4 * u(rng), 1e-4 * u(rng), 1e-4 * u(rng)});
      d.push_back(1.0);
    }
    for (std::size_t k = 0; k < n; ++k) {
      first.push_back(static_cast<std::uint32_t>(k / 3));
      second.push_back(static_cast<std::uint32_t>(k / 3 + 1));  // the touching neighbour
      contact_distance.push_back(1.0);
      rest_gap.push_back(0.05);
      threshold.push_back(1.0);  // never breaks: the state stays comparable
      sb_x.push_back(0.0);
      sb_y.push_back(1e-4);
      sb_z.push_back(0.0);
      sc_x.push_back(0.0);
      sc_y.push_back(gap <= 0.0 ? 1e-3 : 0.0);
      sc_z.push_back(0.0);
    }
  }
  PairKernelData data() { return PairSubset::data(x.data(), v.data(), w.data()); }
};

void run_kernel(benchmark::State& state, const PairInteraction& law, const PairKernelData& data,
                std::size_t n) {
  PairBlock blk;
  for (auto _ : state) {
    for (std::size_t k0 = 0; k0 < n; k0 += PairBlock::kSize) {
      evaluate_block(law, data, k0, std::min(PairBlock::kSize, n - k0), 0xffffffffU, blk);
      benchmark::DoNotOptimize(blk.fx[0]);
    }
  }
  // Seconds per pair-step (printed with its SI prefix: "n" is ns).
  state.counters["per_pair"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate |
                                                     benchmark::Counter::kInvert);
}

void BM_KernelBondStep(benchmark::State& state) {
  Pairs p(static_cast<std::size_t>(state.range(0)), 0.03, false);
  run_kernel(state, law(), p.data(), p.first.size());
}
BENCHMARK(BM_KernelBondStep)->Arg(35000)->Arg(350000)->Unit(benchmark::kMicrosecond);

void BM_KernelContactStep(benchmark::State& state) {
  Pairs p(35000, -0.01, true);
  run_kernel(state, law(), p.data(), p.first.size());
}
BENCHMARK(BM_KernelContactStep)->Unit(benchmark::kMicrosecond);

void BM_KernelDefaultSample(benchmark::State& state) {
  static const Config config = default_config();
  static Simulation sim = [] {
    Simulation s(prepare_sample(config), config);
    for (int k = 0; k < 200; ++k) s.step();
    return s;
  }();
  // A copy of the list and of the particles at rest.
  PairList list = sim.pairs();
  std::vector<Vec3> x = sim.particles().position;
  std::vector<Vec3> still(x.size());
  const PairKernelData data = kernel_data(list, x.data(), still.data(), still.data());
  PairInteraction p = law();
  run_kernel(state, p, data, list.size());
  std::size_t touching = 0;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const Vec3 r = x[list.first[k]] - x[list.second[k]];
    const double sum =
        0.5 * (sim.particles().diameter[list.first[k]] + sim.particles().diameter[list.second[k]]);
    touching += norm2(r) <= sum * sum ? 1 : 0;
  }
  state.counters["pairs"] = static_cast<double>(list.size());
  state.counters["touching"] = static_cast<double>(touching);
}
BENCHMARK(BM_KernelDefaultSample)->Unit(benchmark::kMicrosecond);

}  // namespace

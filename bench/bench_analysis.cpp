// Benchmarks of the analysis: the damage correlation of n breaks (all pairs,
// O(n^2) time, O(n + bins) memory). The goal: 100,000 breaks in under a minute.

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "cgdem/analysis/correlation.hpp"

namespace {

// n points uniform in the default cylinder (R 10.5, H 29.4).
std::vector<cgdem::Vec3> random_breaks(std::size_t n, const cgdem::Cylinder& c) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<cgdem::Vec3> p;
  p.reserve(n);
  while (p.size() < n) {
    const double x = (2 * u(rng) - 1) * c.radius, y = (2 * u(rng) - 1) * c.radius;
    if (x * x + y * y <= c.radius * c.radius) p.push_back({x, y, u(rng) * c.height});
  }
  return p;
}

void BM_DamageCorrelation(benchmark::State& state) {
  const cgdem::Cylinder cyl{10.5027, 29.4177};
  const auto points = random_breaks(static_cast<std::size_t>(state.range(0)), cyl);
  for (auto _ : state) {
    const auto map = cgdem::analysis::damage_correlation(points, cyl);
    benchmark::DoNotOptimize(map.count.data());
  }
  const double pairs =
      0.5 * static_cast<double>(points.size()) * static_cast<double>(points.size() - 1);
  state.counters["pairs_per_s"] =
      benchmark::Counter(pairs, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_DamageCorrelation)
    ->Arg(10000)
    ->Arg(100000)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

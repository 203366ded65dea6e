/// `cgdem bench`: throughput of the compression test on the default sample.

#include <fmt/core.h>
#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <string>
#include <vector>

#include "cgdem/io/config.hpp"
#include "cgdem/io/sample_io.hpp"
#include "cgdem/prepare/prepare_sample.hpp"
#include "cgdem/sim/simulation.hpp"
#include "commands.hpp"

namespace cgdem::cli {

namespace {

struct BenchOptions {
  ConfigOptions config;
  int threads = 0;
  int steps = 2000;
  int warmup = 200;
  int repeat = 3;
  std::string sample;
  bool phases = false;
};

/// The timed repeats, each printed; returns the median particle-steps per second.
double timed_repeats(Simulation& sim, const BenchOptions& opts) {
  std::vector<double> rates;
  for (int r = 0; r < std::max(1, opts.repeat); ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    sim.advance(static_cast<std::uint64_t>(opts.steps));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    rates.push_back(static_cast<double>(sim.particles().size()) * opts.steps / s);
    // CPU seconds over all threads: on a loaded machine, wall / cpu shows the contention.
    fmt::print("repeat {}: {:.3f} s wall, {:.3f} s cpu, {:.4g} particle-steps/s\n", r + 1, s, cpu,
               rates.back());
  }
  std::sort(rates.begin(), rates.end());
  return rates[rates.size() / 2];
}

/// Microseconds per step: each thread's ghosts, own pairs, finishing pass,
/// and wait at the barrier that ends the step; `other` is the rest (the
/// serial work between steps, starting and joining).
void print_phases(const Simulation& sim) {
  const double per_step = 1e6 / static_cast<double>(sim.timed_steps());
  const double step_us = sim.timed_seconds() * per_step;
  fmt::print("phases_us_per_step: thread ghosts pairs finish wait other (step {:.1f})\n", step_us);
  const auto& ph = sim.phase_times();
  for (std::size_t t = 0; t < ph.size(); ++t) {
    const auto& p = ph[t];
    const double sum = p.ghosts + p.pairs + p.finish + p.wait;
    fmt::print("  {} {:.1f} {:.1f} {:.1f} {:.1f} {:.1f}\n", t, p.ghosts * per_step,
               p.pairs * per_step, p.finish * per_step, p.wait * per_step,
               step_us - sum * per_step);
  }
}

/// What the run holds and how it went, one `key: value` a line (scripts read them).
void print_result(const Simulation& sim, const BenchOptions& opts, double median) {
  const auto o = sim.observe();
  fmt::print(
      "particles: {}\nthreads: {}\npairs_in_list: {}\nintact_bonds: {}\ncontacts: {}\n"
      "list_builds: {}\nstrain: {:.5f}\nns_per_particle_step: {:.2f}\n",
      sim.particles().size(), omp_get_max_threads(), sim.pairs().size(), o.intact_bonds, o.contacts,
      sim.pairs().builds, o.strain, 1e9 / median);
  // How the force loop is shared out (balanced by the threads' measured speeds).
  std::string shares;
  for (double x : sim.thread_shares()) shares += fmt::format(" {:.3f}", x);
  fmt::print("thread_shares:{}\n", shares.empty() ? " 1.000" : shares);
  if (opts.phases && sim.timed_steps() > 0) print_phases(sim);
  // Peak resident memory of the whole process (sample preparation included).
  rusage use{};
  getrusage(RUSAGE_SELF, &use);
  const double rss_bytes = static_cast<double>(use.ru_maxrss) * 1024.0;
  fmt::print("peak_rss_mib: {:.1f}\nbytes_per_particle: {:.0f}\n", rss_bytes / (1 << 20),
             rss_bytes / static_cast<double>(sim.particles().size()));
  fmt::print("particle_steps_per_second: {:.6g}\n", median);
}

}  // namespace

void add_bench_command(CLI::App& app, int& status) {
  auto opts = std::make_shared<BenchOptions>();
  auto* cmd = app.add_subcommand(
      "bench", "Particle-steps per second of the compression test (default sample, phi = 0.58)");
  add_config_options(cmd, opts->config);
  cmd->add_option("--threads", opts->threads, "Threads (0: all cores)")->check(thread_count());
  cmd->add_option("--steps", opts->steps, "Timed steps per repeat")->check(in_range(1, 1e9, true));
  cmd->add_option("--warmup", opts->warmup, "Untimed steps first")->check(in_range(0, 1e9, true));
  cmd->add_option("--repeat", opts->repeat, "Timed repeats (the median is reported)")
      ->check(in_range(1, 1000, true));
  cmd->add_option("--sample", opts->sample, "Use this sample directory instead of packing one");
  cmd->add_flag("--phases", opts->phases,
                "Also time each thread's phases of a step (reads the clock; changes no result)");
  cmd->callback([opts, &status] {
    const Config config = load_config(opts->config.file, opts->config.sets);
    if (opts->threads > 0) omp_set_num_threads(opts->threads);
    const Sample sample = opts->sample.empty()
                              ? prepare_sample(config)
                              : read_sample(opts->sample, config.material, config.bond);
    Simulation sim(sample, config);
    sim.advance(static_cast<std::uint64_t>(std::max(0, opts->warmup)));
    if (opts->phases) sim.time_phases(true);
    const double median = timed_repeats(sim, *opts);
    print_result(sim, *opts, median);
    status = kOk;
  });
}

}  // namespace cgdem::cli

/// `cgdem run`: compress a sample to failure (docs/model.md section 6).

#include <fmt/core.h>

#include <csignal>
#include <filesystem>

#include "cgdem/core/error.hpp"
#include "cgdem/io/config.hpp"
#include "cgdem/io/sample_io.hpp"
#include "cgdem/prepare/prepare_sample.hpp"
#include "cgdem/sim/run.hpp"
#include "commands.hpp"

namespace cgdem::cli {

namespace {

volatile std::sig_atomic_t g_interrupt = 0;

extern "C" void on_signal(int) {
  g_interrupt = 1;
}

void print_progress(const RunProgress& p) {
  const int eta = static_cast<int>(p.eta_seconds);
  fmt::print(
      stderr,
      "\rstrain {:.4f}/{:.3f}  stress {:.4g} ({:.3f} MPa)  breaks {}  {:.3g} particle-steps/s  "
      "ETA {}:{:02d}   ",
      p.strain, p.final_strain, p.stress, p.stress_mpa, p.breaks, p.particle_steps_per_second,
      eta / 60, eta % 60);
}

void print_summary(const RunSummary& s, const std::filesystem::path& dir) {
  fmt::print(stderr, "\n");
  fmt::print(
      "run {}: {} particles, {} steps to strain {:.4f}; peak stress {:.5g} (scaled) at "
      "strain {:.4f}; {} bonds broken of {}; {:.1f} s, {:.3g} particle-steps/s on {} "
      "threads -> {}\n",
      s.status, s.n_particles, s.steps, s.final_strain, s.peak_stress, s.peak_strain,
      s.broken_bonds, s.n_bonds, s.wall_seconds, s.particle_steps_per_second, s.threads,
      dir.string());
  if (s.status == "interrupted") fmt::print("{}\n", s.message);
}

}  // namespace

void add_run_command(CLI::App& app, int& status) {
  struct Options {
    ConfigOptions config;
    std::string out;
    std::string sample;
    std::string resume;
    bool overwrite = false;
  };
  auto opts = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("run", "Compress a bonded sample to failure (docs/model.md section 6)");
  add_config_options(cmd, opts->config);
  auto* out = cmd->add_option("--out", opts->out, "Run directory");
  cmd->add_option("--sample", opts->sample, "Use the sample of `cgdem pack --out DIR`");
  auto* resume =
      cmd->add_option("--resume", opts->resume, "Continue the run in DIR from its checkpoint");
  cmd->add_flag(
      "--overwrite", opts->overwrite,
      "Start again in an --out directory that already holds a run (its files are replaced)");
  resume->excludes(out);
  cmd->callback([opts, &status] {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    RunOptions ro;
    ro.progress = print_progress;
    ro.interrupt = &g_interrupt;
    RunSummary s;
    if (!opts->resume.empty()) {
      ro.dir = opts->resume;
      s = resume_compression(ro);
    } else {
      if (opts->out.empty()) throw CLI::RequiredError("--out (or --resume)");
      ro.dir = opts->out;
      const Config config = load_config(opts->config.file, opts->config.sets);
      // Never replace a run by accident: it may be hours of computing.
      for (const char* f : {"summary.json", "checkpoint.bin", "series.csv"}) {
        if (!opts->overwrite && std::filesystem::exists(ro.dir / f)) {
          throw InputError(fmt::format(
              "--out {}: the directory already holds a run ({} exists); continue it with "
              "`cgdem run --resume {}`, or pass --overwrite to start again",
              opts->out, f, opts->out));
        }
      }
      Sample sample;
      if (!opts->sample.empty()) {
        sample = read_sample(opts->sample, config.material, config.bond);
      } else {
        sample = prepare_sample(config, [](const PackingProgress& p) {
          fmt::print(stderr, "\rpacking: phi {:.4f}  max overlap {:.2e}  {:.1f} s   ", p.phi,
                     p.max_overlap, p.elapsed_s);
        });
        fmt::print(stderr, "\n");
      }
      s = run_compression(config, sample, ro);
    }
    print_summary(s, ro.dir);
    status = s.status == "interrupted" ? 130 : kOk;
  });
}

}  // namespace cgdem::cli

/// `cgdem run`: compress a sample to failure (docs/model.md section 6).

#include <fmt/core.h>

#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cgdem/core/error.hpp"
#include "cgdem/io/atomic_file.hpp"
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

std::string progress_text(const RunProgress& p) {
  const int eta = static_cast<int>(p.eta_seconds);
  return fmt::format(
      "strain {:.4f}/{:.3f}  stress {:.4g} ({:.3f} MPa)  breaks {}  {:.3g} particle-steps/s  "
      "ETA {}:{:02d}",
      p.strain, p.final_strain, p.stress, p.stress_mpa, p.breaks, p.particle_steps_per_second,
      eta / 60, eta % 60);
}

void print_summary(const RunSummary& s, const std::filesystem::path& dir) {
  fmt::print(
      "run {}: {} particles, {} steps to strain {:.4f}; peak stress {:.5g} (scaled) at "
      "strain {:.4f}; {} bonds broken of {}; {:.1f} s, {:.3g} particle-steps/s on {} "
      "threads -> {}\n",
      s.status, s.n_particles, s.steps, s.final_strain, s.peak_stress, s.peak_strain,
      s.broken_bonds, s.n_bonds, s.wall_seconds, s.particle_steps_per_second, s.threads,
      dir.string());
  if (s.status == "interrupted") fmt::print("{}\n", s.message);
}

/// Whether DIR holds a run that reached its end (completed or stopped).
bool completed(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::exists(dir / "summary.json", ec)) return false;
  const auto j = nlohmann::json::parse(read_file(dir / "summary.json"), nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("status") || !j["status"].is_string()) {
    return false;
  }
  const std::string st = j["status"].get<std::string>();
  return st == "completed" || st == "stopped";
}

}  // namespace

void add_run_command(CLI::App& app, int& status) {
  struct Options {
    ConfigOptions config;
    std::string out;
    std::string sample;
    std::string resume;
    bool overwrite = false;
    bool quiet = false;
    int threads = -1;
  };
  auto opts = std::make_shared<Options>();
  auto* cmd =
      app.add_subcommand("run", "Compress a bonded sample to failure (docs/model.md section 6)");
  add_config_options(cmd, opts->config);
  auto* out = cmd->add_option("--out", opts->out, "Run directory");
  cmd->add_option("--sample", opts->sample, "Use the sample of `cgdem pack --out DIR`");
  auto* resume =
      cmd->add_option("--resume", opts->resume, "Continue the run in DIR from its checkpoint");
  cmd->add_flag(
      "--overwrite", opts->overwrite,
      "Start again in an --out directory that already holds a run (its files are replaced)");
  resume->excludes(out);
  cmd->add_flag("--quiet", opts->quiet, "No progress lines");
  cmd->add_option("--threads", opts->threads,
                  "OpenMP threads instead of run.threads, also on --resume (results do not "
                  "depend on it)")
      ->check(thread_count());
  cmd->callback([opts, &status] {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    RunOptions ro;
    auto line = std::make_shared<ProgressLine>(opts->quiet);
    ro.progress = [line](const RunProgress& p) { line->show(progress_text(p)); };
    ro.interrupt = &g_interrupt;
    ro.threads = opts->threads;
    RunSummary s;
    if (!opts->resume.empty()) {
      ro.dir = opts->resume;
      if (!opts->config.file.empty() || !opts->config.sets.empty() || !opts->sample.empty() ||
          opts->overwrite) {
        throw InputError(fmt::format(
            "--resume {}: a resumed run keeps its own config.toml and sample; CONFIG, --set, "
            "--sample and --overwrite are not allowed with it",
            opts->resume));
      }
      if (completed(ro.dir)) {
        fmt::print("run {} is already complete; nothing to resume\n", ro.dir.string());
        status = kOk;
        return;
      }
      s = resume_compression(ro);
    } else {
      if (opts->out.empty()) throw CLI::RequiredError("--out (or --resume)");
      ro.dir = opts->out;
      ro.replace = opts->overwrite;  // never replace a run by accident: it may be hours of work
      std::vector<std::string> sets = opts->config.sets;
      if (opts->threads >= 0) sets.push_back(fmt::format("run.threads={}", opts->threads));
      const Config config = load_config(opts->config.file, sets);
      Sample sample;
      if (!opts->sample.empty()) {
        sample = read_sample(opts->sample, config.material, config.bond);
      } else {
        sample = prepare_sample(config, [&](const PackingProgress& p) {
          line->show(fmt::format("packing: phi {:.4f}  max overlap {:.2e}  {:.1f} s", p.phi,
                                 p.max_overlap, p.elapsed_s));
        });
        line->finish();
      }
      s = run_compression(config, sample, ro);
    }
    line->finish();
    print_summary(s, ro.dir);
    status = s.status == "interrupted" ? kInterrupted : kOk;
  });
}

}  // namespace cgdem::cli

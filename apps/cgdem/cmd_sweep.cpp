/// `cgdem sweep STUDY --out DIR`: every case of a study (pack, run, analyze),
/// on this machine or over the processes of mpirun; `cgdem sweep --status DIR`.

#include <fmt/core.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <ctime>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include "cgdem/core/error.hpp"
#include "cgdem/io/dir_lock.hpp"
#include "cgdem/study/mpi_sweep.hpp"
#include "cgdem/study/report.hpp"
#include "cgdem/study/study.hpp"
#include "cgdem/study/sweep.hpp"
#include "commands.hpp"

namespace cgdem::cli {

namespace {

namespace fs = std::filesystem;

volatile std::sig_atomic_t g_sweep_interrupt = 0;

extern "C" void on_sweep_signal(int) {
  g_sweep_interrupt = 1;
}

std::mutex g_log_mutex;

void log_line(const std::string& who, const std::string& line) {
  const std::lock_guard<std::mutex> lock(g_log_mutex);
  const std::time_t t = std::time(nullptr);
  char stamp[16] = {};
  std::strftime(stamp, sizeof stamp, "%H:%M:%S", std::localtime(&t));
  fmt::print("[{}{}] {}\n", stamp, who, line);
  std::fflush(stdout);
}

std::string clock_text(double s) {
  if (s < 0) return "-";
  const auto t = static_cast<long>(s + 0.5);
  return t >= 3600 ? fmt::format("{}:{:02d}:{:02d}", t / 3600, (t / 60) % 60, t % 60)
                   : fmt::format("{}:{:02d}", t / 60, t % 60);
}

int print_status(const fs::path& dir) {
  const auto list = study::sweep_status(dir);
  std::size_t done = 0, running = 0, waiting = 0, interrupted = 0, failed = 0;
  for (const auto& s : list) {
    done += s.state == "done";
    running += s.state == "running";
    waiting += s.state == "waiting" || s.state == "interrupted";
    interrupted += s.state == "interrupted";
    failed += s.state == "failed";
  }
  fmt::print(
      "sweep {}: {} cases: {} done, {} running, {} waiting ({} of them interrupted), {} failed\n",
      dir.string(), list.size(), done, running, waiting, interrupted, failed);
  std::size_t width = 4;
  for (const auto& s : list) width = std::max(width, s.name.size());
  for (const auto& s : list) {
    std::string detail;
    if (s.state == "running") {
      detail = s.phase == "run" ? fmt::format("run  strain {:.4f}/{:.4f}  ETA {}", s.strain,
                                              s.final_strain, clock_text(s.eta_seconds))
                                : s.phase;
      detail += "  (" + s.worker + ")";
    } else if (s.state == "interrupted") {
      detail = fmt::format("checkpoint; strain {:.4f}", s.strain);
    } else if (s.state == "failed") {
      detail = s.message;
    }
    fmt::print("  {:<{}}  {:<11}  {}\n", s.name, width, s.state, detail);
  }
  return kOk;
}

/// Holds the directory lock of DIR (the one `run` and `pack` take) for the
/// life of the process, so that two sweeps never work on one directory at once;
/// the shards of one sweep (`--case`, `--shard`) share it, and each case has a
/// lock of its own.
void lock_directory(const fs::path& out, bool shard = false) {
  static std::optional<DirectoryLock> held;
  try {
    held.emplace(out, shard ? "sweep --case/--shard" : "sweep",
                 shard ? DirectoryLock::Mode::shared : DirectoryLock::Mode::exclusive);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{} (see cgdem sweep --status {})", e.what(), out.string()));
  }
}

/// The command line of `cgdem sweep`.
struct SweepCli {
  ConfigOptions config;
  std::string out;
  std::string status_dir;
  int jobs = 0;
  int threads = 0;
  bool no_report = false;
  bool no_figures = false;
  bool build_info = false;
  bool list = false;
  long long case_index = -1;  ///< --case I
  std::string shard;          ///< --shard K/N
  std::string python = "/usr/bin/python3";
};

/// The cases a shard runs: `--case I`, or the indices i with i % N == K of
/// `--shard K/N`; empty for a sweep over all cases. Throws InputError naming
/// the option for a case that does not exist or a malformed share.
std::optional<std::vector<std::size_t>> selected_cases(const SweepCli& o, const study::Study& st) {
  const std::size_t n = st.cases.size();
  if (o.case_index >= 0) {
    if (static_cast<std::size_t>(o.case_index) >= n) {
      throw InputError(fmt::format(
          "--case {}: the study {} has {} cases, numbered 0 to {} (cgdem sweep {} --list)",
          o.case_index, st.origin, n, n - 1, st.origin));
    }
    return std::vector<std::size_t>{static_cast<std::size_t>(o.case_index)};
  }
  if (o.shard.empty()) return std::nullopt;
  const auto slash = o.shard.find('/');
  long long k = -1, parts = 0;
  try {
    std::size_t used_k = 0, used_n = 0;
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    k = std::stoll(o.shard.substr(0, slash), &used_k);
    parts = std::stoll(o.shard.substr(slash + 1), &used_n);
    if (used_k != slash || used_n != o.shard.size() - slash - 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw InputError(
        fmt::format("--shard {}: must be K/N, two whole numbers with 0 <= K < N", o.shard));
  }
  if (parts < 1 || k < 0 || k >= parts) {
    throw InputError(fmt::format("--shard {}: must be K/N with N >= 1 and 0 <= K < N", o.shard));
  }
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < n; ++i) {
    if (static_cast<long long>(i % static_cast<std::size_t>(parts)) == k) mine.push_back(i);
  }
  return mine;
}

void add_options(CLI::App* cmd, SweepCli& o) {
  cmd->add_option("study", o.config.file,
                  "Study file: a configuration plus [sweep] \"section.key\" = [values]");
  cmd->add_option("--set", o.config.sets,
                  "Override a key of every case: --set section.key=value (repeatable)");
  cmd->add_option("--out", o.out, "Sweep directory");
  cmd->add_option("--status", o.status_dir,
                  "Show the state of the sweep in DIR (done, running, waiting) and exit");
  cmd->add_option("--jobs", o.jobs,
                  "Cases at a time on this machine without MPI (default: the cores / --threads)")
      ->check(thread_count());
  cmd->add_option("--threads", o.threads,
                  "OpenMP threads per case (default: the cores / cases at a time)")
      ->check(thread_count());
  cmd->add_flag("--no-report", o.no_report, "Do not write DIR/report at the end");
  cmd->add_flag("--no-figures", o.no_figures, "Report without figures");
  cmd->add_option("--python", o.python, "Python interpreter for the report's figures")
      ->capture_default_str();
  cmd->add_flag("--build-info", o.build_info, "Print whether this cgdem can use MPI, and exit");
  cmd->add_flag("--list", o.list, "Print the cases (number and name, one a line) and exit");
  auto* one = cmd->add_option("--case", o.case_index,
                              "Run case I only (its number in --list), beside other processes "
                              "running other cases into the same DIR (a job array)")
                  ->check(in_range(0, 1e15, true));
  cmd->add_option("--shard", o.shard,
                  "Run the cases whose number modulo N is K, beside the other shards")
      ->excludes(one);
}

/// The pending cases on this machine, `jobs` at a time.
study::SweepCounts run_local(const SweepCli& o, const study::Study& st, const fs::path& out,
                             study::CaseRunOptions& ro,
                             const std::optional<std::vector<std::size_t>>& selected) {
  ro.log = [](const std::string& line) { log_line("", line); };
  if (static_cast<long long>(o.jobs) * o.threads > max_threads()) {
    throw InputError(fmt::format(
        "--jobs {} x --threads {}: {} threads at once is more than the {} this machine allows",
        o.jobs, o.threads, static_cast<long long>(o.jobs) * o.threads, max_threads()));
  }
  lock_directory(out, selected.has_value());
  std::vector<std::size_t> pending = study::prepare_sweep(st, out, selected.has_value());
  if (selected) {
    std::erase_if(pending, [&](std::size_t i) {
      return std::find(selected->begin(), selected->end(), i) == selected->end();
    });
  }
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // Cases in parallel, one thread each by default: the cases are independent,
  // so this uses the cores better than threads inside one case.
  int jobs = o.jobs > 0 ? o.jobs : std::max(1, cores / std::max(1, o.threads));
  jobs = std::max(1, std::min<int>(jobs, static_cast<int>(pending.size())));
  ro.threads = o.threads > 0 ? o.threads : std::max(1, cores / jobs);
  ro.worker = fmt::format("pid {}", static_cast<long>(::getpid()));
  ro.log(fmt::format("{} cases{}, {} to do, {} at a time with {} threads each -> {}",
                     st.cases.size(),
                     selected ? fmt::format(" ({} of them here)", selected->size()) : "",
                     pending.size(), jobs, ro.threads, out.string()));
  std::atomic<std::size_t> next{0};
  return study::run_cases(
      st, out,
      [&]() -> std::optional<std::size_t> {
        const std::size_t k = next.fetch_add(1);
        if (k >= pending.size()) return std::nullopt;
        return pending[k];
      },
      jobs, ro);
}

/// A shard's summary line (no report: the other shards may still be running;
/// `cgdem report DIR` gathers them); returns the exit status.
int finish_shard(const fs::path& out, const std::vector<std::size_t>& selected,
                 const study::Study& st, const study::SweepCounts& counts, double wall) {
  const auto list = study::sweep_status(out);
  std::size_t finished = 0, failed = 0;
  for (std::size_t i : selected) {
    const auto it = std::find_if(list.begin(), list.end(),
                                 [&](const auto& s) { return s.name == st.cases[i].name; });
    if (it == list.end()) continue;
    finished += it->state == "done" || it->state == "failed";
    failed += it->state == "failed";
  }
  fmt::print(
      "sweep: {} of the {} cases here finished ({} failed); this session {} complete, {} failed, "
      "{} interrupted, {} left to another process; {:.1f} s\n",
      finished, selected.size(), failed, counts.complete, counts.failed, counts.interrupted,
      counts.busy, wall);
  if (g_sweep_interrupt || finished < selected.size()) {
    fmt::print(
        "sweep interrupted: continue with the same command (finished cases are kept, the others "
        "resume from their checkpoints)\n");
    return kInterrupted;
  }
  fmt::print("the report of every finished case: cgdem report {}\n", out.string());
  return failed > 0 ? kFailure : kOk;
}

/// The summary line, and the report once every case has finished; returns the exit status.
int finish_sweep(const SweepCli& o, const fs::path& out, const study::SweepCounts& counts,
                 double wall) {
  const auto list = study::sweep_status(out);
  const auto finished = std::count_if(list.begin(), list.end(), [](const auto& s) {
    return s.state == "done" || s.state == "failed";
  });
  const auto failed =
      std::count_if(list.begin(), list.end(), [](const auto& s) { return s.state == "failed"; });
  fmt::print(
      "sweep: {} of {} cases finished ({} failed); this session {} complete, {} failed, {} "
      "interrupted; "
      "{:.1f} s\n",
      finished, list.size(), failed, counts.complete, counts.failed, counts.interrupted, wall);
  if (g_sweep_interrupt || finished < static_cast<long>(list.size())) {
    fmt::print(
        "sweep interrupted: continue with the same command (finished cases are kept, the others "
        "resume from their checkpoints)\n");
    return 130;
  }
  std::string fig;
  if (!o.no_report) {
    const study::Report rep = study::build_report(out);
    study::ReportOptions opt;
    opt.figures = !o.no_figures;
    opt.python = o.python;
    fig = study::write_report(out, rep, opt);
    fmt::print("report: xi = {:.4g} +- {:.2g}, alpha = {:.4g} +- {:.2g}; figures {} -> {}\n",
               rep.modulus_fit.exponent, rep.modulus_fit.exponent_err, rep.peak_fit.exponent,
               rep.peak_fit.exponent_err, fig, (out / "report" / "report.md").string());
  }
  return failed > 0 ? kFailure : fig.starts_with("failed") ? kFigureError : kOk;
}

}  // namespace

void add_sweep_command(CLI::App& app, int& status) {
  auto o = std::make_shared<SweepCli>();
  auto* cmd = app.add_subcommand(
      "sweep",
      "Run every case of a study (pack, run, analyze) into DIR/cases/<name>, skipping finished "
      "cases and resuming interrupted ones; under mpirun, spread over the ranks");
  add_options(cmd, *o);
  cmd->callback([o, &status] {
#ifdef CGDEM_HAVE_MPI
    constexpr bool kMpi = true;
#else
    constexpr bool kMpi = false;
#endif
    if (o->build_info) {
      fmt::print("mpi: {}\n", kMpi ? "yes" : "no");
      status = kOk;
      return;
    }
    if (!o->status_dir.empty()) {
      status = print_status(o->status_dir);
      return;
    }
    if (o->config.file.empty()) throw CLI::RequiredError("study (or --status DIR)");
    const study::Study st = study::load_study(o->config.file, o->config.sets);
    if (o->list) {
      for (std::size_t i = 0; i < st.cases.size(); ++i) fmt::print("{} {}\n", i, st.cases[i].name);
      status = kOk;
      return;
    }
    if (o->out.empty()) throw CLI::RequiredError("--out");
    const auto selected = selected_cases(*o, st);
    std::signal(SIGINT, on_sweep_signal);
    std::signal(SIGTERM, on_sweep_signal);
    const fs::path out = o->out;
    study::CaseRunOptions ro;
    ro.interrupt = &g_sweep_interrupt;
    ro.cgdem_exe = fs::read_symlink("/proc/self/exe");
    const auto t0 = std::chrono::steady_clock::now();

    study::SweepCounts counts;
    const int mpi_size = study::mpi_size_from_environment();
    if (mpi_size > 1 && selected) {
      throw InputError(
          "--case and --shard run beside other processes of a job array, not under mpirun, which "
          "hands out the cases itself");
    }
    if (mpi_size > 1) {
#ifdef CGDEM_HAVE_MPI
      const char* r = std::getenv("OMPI_COMM_WORLD_RANK");
      const std::string who = std::string(" rank ") + (r ? r : "?");
      ro.log = [who](const std::string& line) { log_line(who, line); };
      if (std::string(r ? r : "0") == "0") lock_directory(out);
      const study::MpiSweepResult m = study::run_sweep_mpi(st, out, ro, o->threads);
      if (!m.root) {
        status = g_sweep_interrupt ? 130 : kOk;
        return;
      }
      counts = m.counts;
#else
      throw InputError(
          fmt::format("started by mpirun with {} processes, but this cgdem was built without MPI "
                      "(cgdem sweep --build-info); run it without mpirun",
                      mpi_size));
#endif
    } else {
      counts = run_local(*o, st, out, ro, selected);
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    status = selected ? finish_shard(out, *selected, st, counts, wall)
                      : finish_sweep(*o, out, counts, wall);
  });
}

}  // namespace cgdem::cli

#pragma once
/// \file sweep.hpp
/// Running the cases of a study into a sweep directory:
///
///   DIR/study.toml            the study file as given (the last `cgdem sweep`)
///   DIR/cgdem.lock            held by a sweep over all cases alone, or shared by its shards
///   DIR/study.lock            held while study.toml and cases.json are checked and written
///   DIR/cases.json            the cases: name, swept values, overrides
///   DIR/cases/<name>/         a run directory of `cgdem run` (series.csv, ...)
///     analysis/               what `cgdem analyze` wrote
///     progress.json           while the case is being worked on: phase, strain, ETA, worker
///     case.json               written last: the case is finished ("complete" or "failed")
///     case.lock               held by the process working on the case
///   DIR/report/               `cgdem report DIR` (report.hpp)
///
/// A case is finished exactly when its case.json exists; it is written (whole,
/// by rename) only after the run's summary.json and the analysis' summary.json,
/// so a sweep killed at any moment never leaves a finished case that is not,
/// and a finished case is never touched again. An unfinished case continues
/// from what it has: its analysis if the run is done, its checkpoint if it has
/// one (the run's outputs are then identical to an uninterrupted run's), else
/// from the start. Cases are independent and each is deterministic (the engine
/// is bit-identical for any thread count), so the results do not depend on how
/// the cases were distributed over threads, processes or machines.

#include <csignal>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cgdem/study/study.hpp"

namespace cgdem::study {

/// The directory of case `name` in the sweep directory `out`.
[[nodiscard]] std::filesystem::path case_dir(const std::filesystem::path& out,
                                             const std::string& name);

/// How a case is run.
struct CaseRunOptions {
  int threads = 1;                  ///< OpenMP threads of the run and the analysis
  std::filesystem::path cgdem_exe;  ///< the executable whose `analyze` subcommand is run
  const volatile std::sig_atomic_t* interrupt = nullptr;  ///< set by a signal: checkpoint and stop
  std::string worker;  ///< who works on it ("host pid 123 rank 1"), for progress.json
  std::function<void(const std::string&)> log;  ///< one line per event (may be empty)
};

/// What became of a case.
enum class CaseOutcome {
  complete,     ///< run and analysis done (case.json "complete")
  failed,       ///< the simulation or its preparation failed (case.json "failed", with the reason)
  interrupted,  ///< stopped by a signal; continues from its checkpoint next time
  busy,         ///< another process is working on it; left alone
};

/// The case index of the sweep directory `out` (cases.json) as text. Throws
/// InputError if it is missing (not a sweep directory) or not a case index.
[[nodiscard]] std::string read_cases_index(const std::filesystem::path& out);

/// Makes `out`, writes out/study.toml and out/cases.json, and checks that the
/// cases already there were made with the same configuration and the same
/// [study] table (ConfigError naming the case or the entry otherwise). With
/// `same_cases`, as for the shards of one sweep (whose case numbers must mean
/// the same cases), a cases.json listing other cases is refused too. Checks
/// and writes under out/study.lock, so that processes started together do not
/// race; files that already hold what would be written are left untouched.
/// Returns the indices (into study.cases) of the cases not yet finished, in
/// study order.
[[nodiscard]] std::vector<std::size_t> prepare_sweep(const Study& study,
                                                     const std::filesystem::path& out,
                                                     bool same_cases = false);

/// Runs case `c` (pack, run or resume, analyze) into case_dir(out, c.name), or
/// does nothing if it is finished. Errors of the simulation become "failed".
CaseOutcome run_case(const Study& study, const StudyCase& c, const std::filesystem::path& out,
                     const CaseRunOptions& options);

/// Hands out case indices, one at a time; nullopt when there are no more.
using CaseSource = std::function<std::optional<std::size_t>()>;

/// Counts of what a sweep did.
struct SweepCounts {
  std::size_t complete = 0;
  std::size_t failed = 0;
  std::size_t interrupted = 0;
  std::size_t busy = 0;  ///< left to another process working on them
};

/// Runs the cases that `next` hands out on `jobs` threads of this process,
/// each case with options.threads OpenMP threads. Stops taking cases once
/// options.interrupt is set.
SweepCounts run_cases(const Study& study, const std::filesystem::path& out, const CaseSource& next,
                      int jobs, const CaseRunOptions& options);

/// The state of one case, for `cgdem sweep --status`.
struct CaseStatus {
  std::string name;
  std::string state;    ///< "done", "failed", "running", "interrupted", "waiting"
  std::string phase;    ///< of a running case: "pack", "run", "analyze"
  double strain = 0.0;  ///< the strain reached (running or interrupted)
  double final_strain = 0.0;
  double eta_seconds = -1.0;  ///< of a running case in its run phase, else -1
  std::string worker;
  std::string message;  ///< of a failed case
};

/// Reads the state of every case of the sweep directory `out` (InputError if
/// it is not one).
[[nodiscard]] std::vector<CaseStatus> sweep_status(const std::filesystem::path& out);

}  // namespace cgdem::study

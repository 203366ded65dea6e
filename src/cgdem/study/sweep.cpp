#include "cgdem/study/sweep.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <omp.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "cgdem/core/error.hpp"
#include "cgdem/io/atomic_file.hpp"
#include "cgdem/io/config.hpp"
#include "cgdem/io/dir_lock.hpp"
#include "cgdem/io/json_text.hpp"
#include "cgdem/prepare/prepare_sample.hpp"
#include "cgdem/sim/run.hpp"

namespace cgdem::study {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

/// Seconds since the epoch (for the age of progress.json).
double now_unix() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

/// The JSON of `path`, or nullopt if it is missing or not (yet) valid.
std::optional<json> read_json(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::nullopt;
  try {
    return json::parse(read_file(path));
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void write_json(const fs::path& path, const json& j) {
  write_file_atomic(path, json_text(j));
}

void say(const CaseRunOptions& o, const std::string& line) {
  if (o.log) o.log(line);
}

/// Writes progress.json of a case being worked on.
void write_progress(const fs::path& dir, const CaseRunOptions& o, const std::string& phase,
                    double strain, double final_strain, double eta, double rate) {
  json j;
  j["phase"] = phase;
  j["strain"] = strain;
  j["final_strain"] = final_strain;
  j["eta_seconds"] = eta;
  j["particle_steps_per_second"] = rate;
  j["worker"] = o.worker;
  j["host"] = [] {
    char h[256] = {};
    return ::gethostname(h, sizeof h - 1) == 0 ? std::string(h) : std::string();
  }();
  j["pid"] = static_cast<long>(::getpid());
  j["updated_unix"] = now_unix();
  write_json(dir / "progress.json", j);
}

/// Runs `cgdem analyze` on `dir` in a child process (its output in
/// dir/analyze.log). The child dies with the thread that waits for it, so a
/// sweep killed with SIGKILL leaves no analysis writing behind it.
int run_analyze(const fs::path& dir, const Study& study, const CaseRunOptions& o) {
  std::vector<std::string> args = {o.cgdem_exe.string(), "analyze", dir.string(), "--threads",
                                   std::to_string(o.threads)};
  if (!study.options.case_figures) args.emplace_back("--no-figures");
  args.insert(args.end(), study.options.analyze_args.begin(), study.options.analyze_args.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string log = (dir / "analyze.log").string();
  const pid_t parent = ::getpid();
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) throw InputError(fmt::format("cannot start {}: fork failed", args[0]));
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

CaseOutcome finish_case(const fs::path& dir, const Study& study, const StudyCase& c,
                        const std::string& status, const std::string& run_status,
                        const std::string& message) {
  json j;
  j["name"] = c.name;
  j["values"] = json::parse(case_values_json(study, c));
  j["status"] = status;
  j["run_status"] = run_status;
  j["message"] = message;
  write_json(dir / "case.json", j);
  std::error_code ec;
  fs::remove(dir / "progress.json", ec);
  return status == "complete" ? CaseOutcome::complete : CaseOutcome::failed;
}

/// The strain of the last complete row of series.csv (0 if none).
double last_series_strain(const fs::path& series) {
  std::ifstream in(series, std::ios::binary);
  if (!in) return 0.0;
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::streamoff>(in.tellg());
  const std::streamoff start = size > 8192 ? size - 8192 : 0;
  in.seekg(start);
  std::string tail((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto end = tail.rfind('\n');
  if (end == std::string::npos) return 0.0;
  const auto begin = tail.rfind('\n', end == 0 ? 0 : end - 1);
  const std::string line = tail.substr(begin == std::string::npos ? 0 : begin + 1,
                                       end - (begin == std::string::npos ? 0 : begin + 1));
  if (line.empty() || line[0] == '#' || line[0] == 's') return 0.0;
  // step,time,strain,...
  const auto c1 = line.find(',');
  const auto c2 = c1 == std::string::npos ? c1 : line.find(',', c1 + 1);
  if (c2 == std::string::npos) return 0.0;
  try {
    return std::stod(line.substr(c2 + 1));
  } catch (const std::exception&) {
    return 0.0;
  }
}

}  // namespace

fs::path case_dir(const fs::path& out, const std::string& name) {
  return out / "cases" / name;
}

std::string read_cases_index(const fs::path& out) {
  const fs::path path = out / "cases.json";
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw InputError(fmt::format("{} is not a sweep directory (no cases.json)", out.string()));
  }
  const std::string text = read_file(path);
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("cases") || !j["cases"].is_array()) {
    throw InputError(fmt::format(
        "{}: not a case index (corrupted?); run the sweep's command again to rewrite it",
        path.string()));
  }
  return text;
}

namespace {

json options_json(const StudyOptions& o) {
  return {{"case_figures", o.case_figures}, {"analyze_args", o.analyze_args}};
}

/// The [study] table the cases in `out` were made with, if it is known:
/// cases.json records it; an older sweep has only its study.toml.
std::optional<json> recorded_options(const fs::path& out) {
  std::error_code ec;
  if (fs::exists(out / "cases.json", ec)) {
    const json j = json::parse(read_file(out / "cases.json"), nullptr, false);
    if (!j.is_discarded() && j.is_object() && j.contains("options")) return j["options"];
  }
  if (!fs::exists(out / "study.toml", ec)) return std::nullopt;
  try {
    return options_json(
        parse_study(read_file(out / "study.toml"), (out / "study.toml").string()).options);
  } catch (const std::exception&) {
    return std::nullopt;  // not readable as a study: the case configurations decide
  }
}

}  // namespace

std::vector<std::size_t> prepare_sweep(const Study& study, const fs::path& out, bool same_cases) {
  // Shards started at the same moment on a fresh directory would otherwise
  // each find nothing to check and write study.toml and cases.json together.
  const DirectoryLock lock(out, "sweep", DirectoryLock::Mode::exclusive_wait, "study.lock");
  // Every case is checked before anything is written: a refused study must
  // not replace the study.toml of the one the directory holds.
  json cases = json::array();
  std::vector<std::size_t> pending;
  // Cases analysed with other [study] options (fit windows, figures) must not
  // be mixed with new ones into one report either.
  std::error_code exists_ec;
  if (const auto old = recorded_options(out); old && *old != options_json(study.options) &&
                                              fs::exists(out / "cases", exists_ec) &&
                                              !fs::is_empty(out / "cases", exists_ec)) {
    std::string what;
    const json now = options_json(study.options);
    for (const auto& [key, value] : now.items()) {
      if (!old->contains(key) || (*old)[key] != value) {
        what += fmt::format("{}{} = {} (the sweep's cases: {})", what.empty() ? "" : ", ", key,
                            value.dump(), old->contains(key) ? (*old)[key].dump() : "none");
      }
    }
    throw ConfigError(fmt::format(
        "{}: the [study] table differs from the one the cases in {} were made with: {}; cases "
        "analysed one way and the other would be mixed in the report. Give another --out, or "
        "restore the [study] table",
        study.origin, out.string(), what));
  }
  for (std::size_t i = 0; i < study.cases.size(); ++i) {
    const StudyCase& c = study.cases[i];
    const Config config = case_config(study, c);
    cases.push_back({{"name", c.name},
                     {"values", json::parse(case_values_json(study, c))},
                     {"overrides", c.overrides}});
    const fs::path dir = case_dir(out, c.name);
    std::error_code ec;
    if (fs::exists(dir / "config.toml", ec)) {
      // A case made from another configuration must not be mixed into this study.
      if (read_file(dir / "config.toml") != resolved_toml(config)) {
        throw ConfigError(fmt::format(
            "{}: case {} in {} was made with a different configuration; give another --out, or "
            "remove {} to recompute it",
            study.origin, c.name, out.string(), dir.string()));
      }
    }
    if (!fs::exists(dir / "case.json", ec)) pending.push_back(i);
  }
  json j;
  j["study"] = study.origin;
  j["axes"] = json::array();
  for (const auto& a : study.axes) j["axes"].push_back(a.key);
  j["cases"] = cases;
  j["options"] = options_json(study.options);
  std::error_code ec;
  std::optional<json> old;
  if (fs::exists(out / "cases.json", ec)) {
    old = json::parse(read_file(out / "cases.json"), nullptr, false);
    if (old->is_discarded() || !old->is_object()) old.reset();
  }
  if (same_cases && old &&
      (old->value("cases", json()) != j["cases"] || old->value("axes", json()) != j["axes"])) {
    throw ConfigError(fmt::format(
        "{}: its cases differ from those of the sweep in {} (cases.json, from {}); the case "
        "numbers of --case and --shard would mean other cases. Give another --out, or the study "
        "the directory was made with",
        study.origin, out.string(), old->value("study", std::string("?"))));
  }
  fs::create_directories(out / "cases");
  if (!fs::exists(out / "study.toml", ec) || read_file(out / "study.toml") != study.text) {
    write_file_atomic(out / "study.toml", study.text);
  }
  // The same cases from the same study under another path need no rewrite.
  auto without_origin = [](json x) {
    x.erase("study");
    return x;
  };
  if (!old || without_origin(*old) != without_origin(j)) write_json(out / "cases.json", j);
  return pending;
}

namespace {

/// Case c's run in dir: resumed from its checkpoint, or packed and started,
/// with the progress file kept up to date. Throws what the run throws.
RunSummary run_or_resume(const fs::path& dir, const StudyCase& c, const Config& config,
                         const CaseRunOptions& o) {
  std::error_code ec;
  RunOptions ro;
  ro.dir = dir;
  ro.interrupt = o.interrupt;
  auto last = std::chrono::steady_clock::now() - std::chrono::hours(1);
  ro.progress = [&](const RunProgress& p) {
    const auto t = std::chrono::steady_clock::now();
    if (t - last < std::chrono::seconds(5)) return;
    last = t;
    write_progress(dir, o, "run", p.strain, p.final_strain, p.eta_seconds,
                   p.particle_steps_per_second);
  };
  if (fs::exists(dir / "checkpoint.bin", ec)) {
    say(o, fmt::format("{}: resuming from its checkpoint", c.name));
    write_progress(dir, o, "run", last_series_strain(dir / "series.csv"),
                   config.loading.final_strain, -1.0, 0.0);
    return resume_compression(ro);
  }
  say(o, fmt::format("{}: packing", c.name));
  write_progress(dir, o, "pack", 0.0, config.loading.final_strain, -1.0, 0.0);
  const Sample sample = prepare_sample(config);
  say(o, fmt::format("{}: running ({} particles)", c.name, sample.particles.size()));
  write_progress(dir, o, "run", 0.0, config.loading.final_strain, -1.0, 0.0);
  return run_compression(config, sample, ro);
}

/// Case c's analysis, after its run ended with `run_status`, and its record.
CaseOutcome analyse_case(const fs::path& dir, const Study& study, const StudyCase& c,
                         const Config& config, const std::string& run_status,
                         const CaseRunOptions& o) {
  std::error_code ec;
  write_progress(dir, o, "analyze", config.loading.final_strain, config.loading.final_strain, -1.0,
                 0.0);
  const int rc = run_analyze(dir, study, o);
  const bool analysed = rc == 0 && fs::exists(dir / "analysis" / "summary.json", ec);
  if (!analysed && o.interrupt && *o.interrupt) return CaseOutcome::interrupted;
  if (!analysed) {
    const std::string why = fmt::format("cgdem analyze exited with status {} (see {})", rc,
                                        (dir / "analyze.log").string());
    say(o, fmt::format("{}: analysis failed: {}", c.name, why));
    return finish_case(dir, study, c, "failed", run_status, why);
  }
  say(o, fmt::format("{}: complete", c.name));
  return finish_case(dir, study, c, "complete", run_status, "");
}

}  // namespace

CaseOutcome run_case(const Study& study, const StudyCase& c, const fs::path& out,
                     const CaseRunOptions& o) {
  const fs::path dir = case_dir(out, c.name);
  std::error_code ec;
  if (const auto done = read_json(dir / "case.json")) {
    return done->value("status", "") == "complete" ? CaseOutcome::complete : CaseOutcome::failed;
  }
  const Config config = case_config(study, c);
  // The shards of a sweep may overlap (a case given twice, a plain --case
  // beside a --shard): one process works on a case, the others leave it.
  std::optional<DirectoryLock> claim;
  try {
    claim.emplace(dir, "sweep case " + c.name, DirectoryLock::Mode::exclusive, "case.lock");
  } catch (const InputError& e) {
    say(o, fmt::format("{}: left to another process: {}", c.name, e.what()));
    return CaseOutcome::busy;
  }
  if (const auto done = read_json(dir / "case.json")) {  // finished while we waited
    return done->value("status", "") == "complete" ? CaseOutcome::complete : CaseOutcome::failed;
  }
  omp_set_num_threads(o.threads);  // this thread's runs (run.threads > 0 in the study wins)

  // A run the sweep did not start (no progress.json of its own) is not adopted:
  // it may come from another sample, even with the same configuration.
  if (!fs::exists(dir / "progress.json", ec) &&
      (fs::exists(dir / "summary.json", ec) || fs::exists(dir / "checkpoint.bin", ec))) {
    throw InputError(fmt::format(
        "{} holds a run that this sweep did not start; remove it to compute case {} here",
        dir.string(), c.name));
  }
  std::string run_status;
  if (const auto s = read_json(dir / "summary.json")) run_status = s->value("status", "");
  if (run_status == "failed") {
    const auto s = read_json(dir / "summary.json");
    return finish_case(dir, study, c, "failed", run_status, s->value("message", ""));
  }
  if (run_status != "completed" && run_status != "stopped") {
    RunSummary rs;
    try {
      rs = run_or_resume(dir, c, config, o);
    } catch (const SimulationError& e) {
      say(o, fmt::format("{}: failed: {}", c.name, e.what()));
      return finish_case(dir, study, c, "failed", "failed", e.what());
    } catch (const InputError& e) {
      say(o, fmt::format("{}: failed: {}", c.name, e.what()));
      return finish_case(dir, study, c, "failed", "failed", e.what());
    }
    run_status = rs.status;
    if (run_status == "interrupted") {
      say(o, fmt::format("{}: interrupted at strain {:.4g} (checkpoint written)", c.name,
                         rs.final_strain));
      return CaseOutcome::interrupted;
    }
    say(o, fmt::format("{}: run {} at strain {:.4g}, {:.1f} s", c.name, run_status, rs.final_strain,
                       rs.wall_seconds));
  }
  if (o.interrupt && *o.interrupt) return CaseOutcome::interrupted;
  return analyse_case(dir, study, c, config, run_status, o);
}

SweepCounts run_cases(const Study& study, const fs::path& out, const CaseSource& next, int jobs,
                      const CaseRunOptions& options) {
  SweepCounts counts;
  std::mutex m;
  std::exception_ptr error;
  auto work = [&] {
    for (;;) {
      if (options.interrupt && *options.interrupt) return;
      std::optional<std::size_t> i;
      {
        const std::lock_guard<std::mutex> lock(m);
        if (error) return;
        i = next();
      }
      if (!i) return;
      try {
        const CaseOutcome r = run_case(study, study.cases[*i], out, options);
        const std::lock_guard<std::mutex> lock(m);
        (r == CaseOutcome::complete      ? counts.complete
         : r == CaseOutcome::failed      ? counts.failed
         : r == CaseOutcome::interrupted ? counts.interrupted
                                         : counts.busy)++;
      } catch (...) {
        const std::lock_guard<std::mutex> lock(m);
        if (!error) error = std::current_exception();
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < jobs; ++k) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return counts;
}

std::vector<CaseStatus> sweep_status(const fs::path& out) {
  const auto index = std::optional<json>(json::parse(read_cases_index(out)));
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  std::vector<CaseStatus> list;
  for (const auto& c : index->at("cases")) {
    CaseStatus s;
    s.name = c.at("name").get<std::string>();
    const fs::path dir = case_dir(out, s.name);
    std::error_code ec;
    if (const auto done = read_json(dir / "case.json")) {
      s.state = done->value("status", "") == "complete" ? "done" : "failed";
      s.message = done->value("message", "");
      list.push_back(s);
      continue;
    }
    if (const auto p = read_json(dir / "progress.json")) {
      // Alive: its process still exists (same host), or it wrote lately (another host).
      bool alive = false;
      const auto pid = p->value("pid", 0L);
      if (p->value("host", "") == host) {
        alive = pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
      } else {
        alive = now_unix() - p->value("updated_unix", 0.0) < 600.0;
      }
      if (alive) {
        s.state = "running";
        s.phase = p->value("phase", "");
        s.strain = std::max(p->value("strain", 0.0), last_series_strain(dir / "series.csv"));
        s.final_strain = p->value("final_strain", 0.0);
        const double eta = p->value("eta_seconds", -1.0);
        const double age = now_unix() - p->value("updated_unix", now_unix());
        s.eta_seconds = eta < 0.0 ? -1.0 : std::max(0.0, eta - age);
        s.worker = p->value("worker", "");
        list.push_back(s);
        continue;
      }
    }
    if (fs::exists(dir / "checkpoint.bin", ec)) {
      s.state = "interrupted";
      s.strain = last_series_strain(dir / "series.csv");
    } else {
      s.state = "waiting";
    }
    list.push_back(s);
  }
  return list;
}

}  // namespace cgdem::study

// Studies end to end (`cgdem sweep`, `cgdem report`): a tiny study of four
// small, short cases gives the same report on one machine and under
// `mpirun -np 2`, and after being killed with SIGKILL and restarted; finished
// cases are never recomputed. The comparisons are byte for byte: the engine
// is bit-identical for any thread count and across a resume, and the report
// holds no paths or timings, so there is no tolerance to choose.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cgdem/io/atomic_file.hpp"

namespace cgdem {
namespace {

namespace fs = std::filesystem;

/// Four cases of about 150 to 190 beads to a strain of 0.02 (about a second
/// each on one thread), with checkpoints every 0.002 so that a kill lands
/// between two of them.
constexpr const char* kStudy = R"(
[sample]
radius = 3.0
height = 6.0

[loading]
final_strain = 0.02
clamp_depth = 1.0

[output]
series_interval = 2e-4
snapshots = [0.0, 0.01, 0.02]
checkpoint_interval = 0.002
vtk = false

[sweep]
"sample.phi" = [0.45, 0.58]
"sample.seed" = [1, 2]
)";

const std::vector<std::string> kCases = {"phi0.45_seed1", "phi0.45_seed2", "phi0.58_seed1",
                                         "phi0.58_seed2"};

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("cgdem_sweep_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

fs::path write_study(const fs::path& dir, const std::string& text = kStudy) {
  const fs::path p = dir / "study.toml";
  std::ofstream(p) << text;
  return p;
}

struct Result {
  int status = -1;
  std::string out;
};

/// Runs a shell command line, stdout and stderr together into the result.
Result sh(const std::string& cmd, const fs::path& log) {
  const std::string full = cmd + " >" + log.string() + " 2>&1";
  const int raw = std::system(full.c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, read_file(log)};
}

std::string cgdem() {
  return CGDEM_BINARY;
}

/// The files a comparison of two sweeps looks at.
void expect_same_results(const fs::path& a, const fs::path& b) {
  EXPECT_EQ(read_file(a / "report" / "summary.json"), read_file(b / "report" / "summary.json"));
  EXPECT_EQ(read_file(a / "report" / "report.md"), read_file(b / "report" / "report.md"));
  EXPECT_EQ(read_file(a / "report" / "cases.csv"), read_file(b / "report" / "cases.csv"));
  for (const auto& c : kCases) {
    for (const char* f :
         {"series.csv", "breaks.csv", "case.json", "sample/particles.csv", "sample/bonds.csv"}) {
      EXPECT_EQ(read_file(a / "cases" / c / f), read_file(b / "cases" / c / f)) << c << "/" << f;
    }
  }
}

/// Every regular file under dir with its size and modification time.
std::map<std::string, std::pair<std::uintmax_t, fs::file_time_type>> file_stamps(
    const fs::path& dir) {
  std::map<std::string, std::pair<std::uintmax_t, fs::file_time_type>> m;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file())
      m[fs::relative(e.path(), dir).string()] = {e.file_size(), e.last_write_time()};
  }
  return m;
}

TEST(Sweep, ReportHasTheContractAndTheCases) {
  const fs::path dir = scratch("contract");
  const fs::path study = write_study(dir);
  const Result r =
      sh(cgdem() + " sweep " + study.string() + " --out " + (dir / "s").string(), dir / "log");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(read_file(dir / "s" / "report" / "summary.json"));
  for (const char* key : {"cases", "xi", "xi_err", "alpha", "alpha_err", "modes"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  ASSERT_EQ(j["cases"].size(), 4u);
  for (const auto& c : j["cases"]) EXPECT_EQ(c["status"], "complete") << c["name"];
  EXPECT_EQ(j["modes"].size(), 2u);
  EXPECT_TRUE(j["modes"].contains("0.45"));
  EXPECT_TRUE(j["modes"].contains("0.58"));
  // A denser packing has more bonds and is stiffer: the exponent is positive and
  // finite, with an uncertainty (4 points, 2 degrees of freedom).
  ASSERT_TRUE(j["xi"].is_number());
  EXPECT_GT(j["xi"].get<double>(), 0.0);
  EXPECT_TRUE(j["xi_err"].is_number());
  EXPECT_TRUE(j["alpha_err"].is_number());
  ASSERT_EQ(j["by_phi"].size(), 2u);
  EXPECT_LT(j["by_phi"][0]["z"]["mean"].get<double>(), j["by_phi"][1]["z"]["mean"].get<double>());
  EXPECT_TRUE(fs::exists(dir / "s" / "report" / "report.md"));
  if (fs::exists("/usr/bin/python3")) {
    EXPECT_TRUE(fs::exists(dir / "s" / "report" / "report.html")) << r.out;
    EXPECT_TRUE(fs::exists(dir / "s" / "report" / "figures" / "power_laws.png")) << r.out;
  }
  const Result st = sh(cgdem() + " sweep --status " + (dir / "s").string(), dir / "status");
  EXPECT_EQ(st.status, 0);
  EXPECT_NE(st.out.find("4 cases: 4 done, 0 running, 0 waiting"), std::string::npos) << st.out;
  fs::remove_all(dir);
}

TEST(Sweep, OneSeedPerPhiHasTheWholeReport) {
  // With one seed per phi there is no standard deviation to draw: the report
  // and its figures are still made (matplotlib cannot draw all-NaN error bars,
  // and the report used to end in a StopIteration traceback, exit 1).
  const fs::path dir = scratch("one_seed");
  std::string text = kStudy;
  text.replace(text.find("[1, 2]"), 6, "[1]");
  const fs::path study = write_study(dir, text);
  const Result r =
      sh(cgdem() + " sweep " + study.string() + " --out " + (dir / "s").string(), dir / "log");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(read_file(dir / "s" / "report" / "summary.json"));
  EXPECT_EQ(j["cases"].size(), 2u);
  if (fs::exists("/usr/bin/python3")) {
    EXPECT_EQ(r.out.find("Traceback"), std::string::npos) << r.out;
    EXPECT_TRUE(fs::exists(dir / "s" / "report" / "report.html")) << r.out;
    for (const char* f : {"power_laws.png", "n_z_phi.png", "dilatancy.png", "stress_strain.png"}) {
      EXPECT_TRUE(fs::exists(dir / "s" / "report" / "figures" / f)) << f << "\n" << r.out;
    }
  }
  fs::remove_all(dir);
}

TEST(Sweep, MpiGivesTheSameReportAsOneMachine) {
  const Result info =
      sh(cgdem() + " sweep --build-info", fs::temp_directory_path() / "cgdem_sweep_info");
  ASSERT_EQ(info.status, 0);
  if (info.out.find("mpi: yes") == std::string::npos) GTEST_SKIP() << "cgdem was built without MPI";
  const fs::path dir = scratch("mpi");
  const fs::path study = write_study(dir);
  // One case at a time with 2 threads here, one thread per rank there: neither
  // the distribution nor the thread count may change a byte.
  const Result one = sh(cgdem() + " sweep " + study.string() +
                            " --no-figures --jobs 1 --threads 2 --out " + (dir / "one").string(),
                        dir / "log1");
  ASSERT_EQ(one.status, 0) << one.out;
  // OpenMPI refuses to run as root without these; --oversubscribe lets 2 ranks
  // start on a machine with fewer slots.
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  // Under the sanitizer build: OpenMPI's own allocations outlive MPI_Finalize
  // (LeakSanitizer would fail the ranks for them); cgdem's leaks are checked by
  // every other test.
  ::setenv("ASAN_OPTIONS", "detect_leaks=0", 1);
  const Result mpi = sh("mpirun -np 2 --oversubscribe " + cgdem() + " sweep " + study.string() +
                            " --no-figures --threads 1 --out " + (dir / "mpi").string(),
                        dir / "log2");
  ASSERT_EQ(mpi.status, 0) << mpi.out;
  EXPECT_NE(mpi.out.find("over 2 ranks"), std::string::npos) << mpi.out;
  EXPECT_NE(mpi.out.find("rank 1] "), std::string::npos) << "rank 1 ran no case:\n" << mpi.out;
  expect_same_results(dir / "one", dir / "mpi");
  fs::remove_all(dir);
}

TEST(Sweep, KilledSweepResumesToTheSameReport) {
  const fs::path dir = scratch("kill");
  const fs::path study = write_study(dir);
  const std::string args = " sweep " + study.string() + " --no-figures --jobs 1 --threads 1 --out ";
  const Result ref = sh(cgdem() + args + (dir / "ref").string(), dir / "log_ref");
  ASSERT_EQ(ref.status, 0) << ref.out;

  // Start the sweep, and kill it with SIGKILL once a case is finished and the
  // next one has a checkpoint but is not finished.
  const fs::path out = dir / "killed";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int fd = ::open((dir / "log_killed").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    const std::string exe = cgdem();
    const std::string st = study.string(), o = out.string();
    ::execl(exe.c_str(), exe.c_str(), "sweep", st.c_str(), "--no-figures", "--jobs", "1",
            "--threads", "1", "--out", o.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  bool killed = false;
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    int done = 0, partial = 0;
    for (const auto& c : kCases) {
      const fs::path cd = out / "cases" / c;
      if (fs::exists(cd / "case.json")) {
        ++done;
      } else if (fs::exists(cd / "checkpoint.bin") && !fs::exists(cd / "summary.json")) {
        ++partial;
      }
    }
    if (done >= 1 && partial >= 1) {
      ::kill(pid, SIGKILL);
      killed = true;
      break;
    }
    int st = 0;
    if (::waitpid(pid, &st, WNOHANG) == pid) break;  // finished before we could kill it
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_TRUE(killed) << "the sweep finished before it could be killed:\n"
                      << read_file(dir / "log_killed");
  ASSERT_TRUE(WIFSIGNALED(st));

  const Result status = sh(cgdem() + " sweep --status " + out.string(), dir / "log_status");
  EXPECT_EQ(status.status, 0);
  EXPECT_NE(status.out.find("interrupted"), std::string::npos) << status.out;
  EXPECT_EQ(status.out.find(" 0 done"), std::string::npos) << status.out;

  const auto finished_before = file_stamps(out / "cases" / kCases[0]);
  const Result again = sh(cgdem() + args + out.string(), dir / "log_again");
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_NE(again.out.find("resuming from its checkpoint"), std::string::npos) << again.out;
  EXPECT_EQ(again.out.find(kCases[0] + ": packing"), std::string::npos) << again.out;
  EXPECT_EQ(file_stamps(out / "cases" / kCases[0]), finished_before);
  expect_same_results(dir / "ref", out);
  fs::remove_all(dir);
}

TEST(Sweep, FinishedCasesAreNeverRecomputed) {
  const fs::path dir = scratch("again");
  const fs::path study = write_study(dir);
  const std::string cmd =
      cgdem() + " sweep " + study.string() + " --no-figures --out " + (dir / "s").string();
  ASSERT_EQ(sh(cmd, dir / "log1").status, 0);
  const auto before = file_stamps(dir / "s" / "cases");
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // a rewrite would show in the mtimes
  const Result r = sh(cmd, dir / "log2");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("4 cases, 0 to do"), std::string::npos) << r.out;
  EXPECT_EQ(file_stamps(dir / "s" / "cases"), before);

  // A changed base configuration is refused rather than mixed in.
  std::string changed = kStudy;
  changed.replace(changed.find("final_strain = 0.02"), 19, "final_strain = 0.03");
  const fs::path other = dir / "other.toml";
  std::ofstream(other) << changed;
  const Result bad =
      sh(cgdem() + " sweep " + other.string() + " --no-figures --out " + (dir / "s").string(),
         dir / "log3");
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_NE(bad.out.find("different configuration"), std::string::npos) << bad.out;
  EXPECT_EQ(file_stamps(dir / "s" / "cases"), before);
  // The refused study did not replace the one the directory holds.
  EXPECT_EQ(read_file(dir / "s" / "study.toml"), kStudy);

  // So is a changed [study] table: analyze_args added mixed fit windows
  // between the cases and changed the exponent, silently.
  const fs::path fits = dir / "fits.toml";
  std::ofstream(fits) << std::string(kStudy) +
                             "\n[study]\nanalyze_args = [\"--fit-range\", \"0.001,0.005\"]\n";
  const Result mixed =
      sh(cgdem() + " sweep " + fits.string() + " --no-figures --out " + (dir / "s").string(),
         dir / "log4");
  EXPECT_EQ(mixed.status, 2) << mixed.out;
  EXPECT_NE(mixed.out.find("[study] table differs"), std::string::npos) << mixed.out;
  EXPECT_NE(mixed.out.find("analyze_args"), std::string::npos) << mixed.out;
  EXPECT_EQ(file_stamps(dir / "s" / "cases"), before);
  EXPECT_EQ(read_file(dir / "s" / "study.toml"), kStudy);

  // A corrupt case index is reported as such, not as a missing one.
  write_file_atomic(dir / "s" / "cases.json", "{\"cases\": [");
  for (const std::string& args : {" sweep --status ", " report --no-figures "}) {
    const Result r = sh(cgdem() + args + (dir / "s").string(), dir / "log5");
    EXPECT_EQ(r.status, 2) << args << r.out;
    EXPECT_NE(r.out.find("not a case index"), std::string::npos) << args << r.out;
  }
  fs::remove_all(dir);
}

TEST(SweepJobArray, ListPrintsTheCasesInOrder) {
  const fs::path dir = scratch("list");
  const fs::path study = write_study(dir);
  const Result r = sh(cgdem() + " sweep " + study.string() + " --list", dir / "log");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out, "0 phi0.45_seed1\n1 phi0.45_seed2\n2 phi0.58_seed1\n3 phi0.58_seed2\n");
  fs::remove_all(dir);
}

TEST(SweepJobArray, TwoShardsAtOnceGiveThePlainSweepsCases) {
  const fs::path dir = scratch("shards");
  const fs::path study = write_study(dir);
  const std::string base = cgdem() + " sweep " + study.string() + " --no-figures --threads 1";
  const Result one = sh(base + " --out " + (dir / "one").string(), dir / "log_one");
  ASSERT_EQ(one.status, 0) << one.out;
  // Both shards start at the same moment on a fresh directory, as the tasks of
  // a job array do: neither may be refused or race on study.toml and cases.json.
  const fs::path out = dir / "array";
  std::string both;
  for (int k = 0; k < 2; ++k) {
    const std::string tag = std::to_string(k);
    both += "(" + base + " --shard " + tag + "/2 --out " + out.string() + " >" +
            (dir / ("log" + tag)).string() + " 2>&1; echo $? >" + (dir / ("rc" + tag)).string() +
            ") & ";
  }
  ASSERT_EQ(sh(both + "wait", dir / "log_both").status, 0);
  for (int k = 0; k < 2; ++k) {
    const std::string tag = std::to_string(k);
    EXPECT_EQ(read_file(dir / ("rc" + tag)), "0\n") << read_file(dir / ("log" + tag));
  }
  // Shard 0 ran cases 0 and 2, shard 1 cases 1 and 3.
  EXPECT_NE(read_file(dir / "log0").find(kCases[2] + ": complete"), std::string::npos);
  EXPECT_NE(read_file(dir / "log1").find(kCases[3] + ": complete"), std::string::npos);
  EXPECT_EQ(read_file(dir / "log0").find(kCases[1] + ": packing"), std::string::npos);
  EXPECT_EQ(read_file(out / "study.toml"), kStudy);
  EXPECT_FALSE(fs::exists(out / "report"));  // a shard leaves the report to cgdem report
  const Result rep = sh(cgdem() + " report --no-figures " + out.string(), dir / "log_report");
  ASSERT_EQ(rep.status, 0) << rep.out;
  EXPECT_NE(rep.out.find("4 cases, 4 complete"), std::string::npos) << rep.out;
  expect_same_results(dir / "one", out);

  // A case run again is found finished; a shard of another study is refused
  // and changes nothing in the directory.
  const auto before = file_stamps(out / "cases");
  const Result again = sh(base + " --case 3 --out " + out.string(), dir / "log_again");
  EXPECT_EQ(again.status, 0) << again.out;
  std::string other = kStudy;
  other.replace(other.find("[1, 2]"), 6, "[1, 2, 3]");
  const fs::path other_study = dir / "other.toml";
  std::ofstream(other_study) << other;
  const Result bad =
      sh(cgdem() + " sweep " + other_study.string() + " --shard 0/2 --out " + out.string(),
         dir / "log_bad");
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_NE(bad.out.find("cases differ"), std::string::npos) << bad.out;
  EXPECT_EQ(file_stamps(out / "cases"), before);
  EXPECT_EQ(read_file(out / "study.toml"), kStudy);
  fs::remove_all(dir);
}

TEST(SweepJobArray, CaseOutOfRangeOrBadShardExitsTwoWritingNothing) {
  const fs::path dir = scratch("range");
  const fs::path study = write_study(dir);
  for (const std::string& opt : {"--case 4", "--case -1", "--case x", "--shard 2/2", "--shard 1",
                                 "--shard 0/0", "--case 0 --shard 0/2"}) {
    const Result r =
        sh(cgdem() + " sweep " + study.string() + " " + opt + " --out " + (dir / "s").string(),
           dir / "log");
    EXPECT_EQ(r.status, 2) << opt << "\n" << r.out;
    EXPECT_NE(r.out.find(opt.substr(0, opt.find(' '))), std::string::npos) << opt << r.out;
    EXPECT_FALSE(fs::exists(dir / "s")) << opt;
  }
  const Result r =
      sh(cgdem() + " sweep " + study.string() + " --case 4 --out " + (dir / "s").string(),
         dir / "log");
  EXPECT_NE(r.out.find("4 cases, numbered 0 to 3"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

TEST(Sweep, ZeroAndMinusZeroAreOneValue) {
  // They made two identical cases, "clamp_depth0" and "clamp_depth-0".
  const fs::path dir = scratch("zeros");
  const fs::path study = write_study(dir, "[sweep]\n\"loading.clamp_depth\" = [1.0, 0.0, -0.0]\n");
  const Result r = sh(cgdem() + " sweep " + study.string() + " --list", dir / "log");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("the value 0 is given twice"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

TEST(Sweep, BadSweepKeyExitsTwoNamingIt) {
  const fs::path dir = scratch("bad");
  const fs::path study =
      write_study(dir, "[sample]\nphi = 0.5\n\n[sweep]\n\"sample.sed\" = [1, 2]\n");
  const Result r =
      sh(cgdem() + " sweep " + study.string() + " --out " + (dir / "s").string(), dir / "log");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("sample.sed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("study.toml:5"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "s"));  // nothing written
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cgdem

// Faults a hostile but fair user meets: two writers in one directory, an
// --overwrite that fails, cut and corrupted inputs and checkpoints, signals.
// Each case used to end in a silent wrong result, a crash or lost work.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "cgdem/io/atomic_file.hpp"
#include "cgdem/io/dir_lock.hpp"
#include "cli.hpp"
#include "small_run.hpp"

namespace cgdem {
namespace {

namespace fs = std::filesystem;
using test::cgdem_cli;

const std::string kSmall =
    "--set sample.radius=2.5 --set sample.height=6 --set loading.clamp_depth=1 "
    "--set loading.velocity=1e-3 --set run.threads=1 ";

/// A finished small run in a fresh directory.
fs::path finished_run(const std::string& name, const std::string& extra = "") {
  const fs::path dir = test::scratch(name);
  const auto r =
      cgdem_cli("run " + kSmall +
                "--set loading.final_strain=0.004 --set output.checkpoint_interval=0.001 "
                "--set output.snapshots=[0.0,0.002] " +
                extra + "--out " + dir.string());
  EXPECT_EQ(r.status, 0) << r.err;
  return dir;
}

/// Every file of a directory tree with its bytes.
std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().filename() != DirectoryLock::kFileName) {
      out[fs::relative(e.path(), dir).string()] = read_file(e.path());
    }
  }
  return out;
}

TEST(Faults, ASecondWriterIsRefusedNamingTheHolder) {
  const fs::path dir = finished_run("fault_lock");
  const auto before = tree(dir);
  {
    const DirectoryLock held(dir, "run");  // this test process is the holder
    const auto r = cgdem_cli("run " + kSmall + "--overwrite --out " + dir.string());
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("in use by cgdem run (process " + std::to_string(::getpid())),
              std::string::npos)
        << r.err;
    EXPECT_EQ(cgdem_cli("run --resume " + dir.string()).status, 0);  // complete: reads only
    const auto p = cgdem_cli("pack " + kSmall + "--out " + dir.string());
    EXPECT_EQ(p.status, 2);
    EXPECT_EQ(tree(dir), before);
  }
  // The holder is gone (its lock file stays): the lock is taken over.
  const auto r = cgdem_cli("run " + kSmall + "--set loading.final_strain=0.001 --overwrite --out " +
                           dir.string());
  EXPECT_EQ(r.status, 0) << r.err;
}

TEST(Faults, OverwriteWithABadConfigurationKeepsTheOldRun) {
  const fs::path dir = finished_run("fault_overwrite");
  const auto before = tree(dir);
  // An unstable time step is found only when the simulation is built: after
  // the sample, before anything of the old run is touched.
  const auto r =
      cgdem_cli("run " + kSmall + "--set run.dt_fraction=5 --overwrite --out " + dir.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("run.dt_fraction"), std::string::npos) << r.err;
  EXPECT_EQ(tree(dir), before);
  EXPECT_FALSE(fs::exists(dir / ".replaced"));
}

TEST(Faults, OverwriteReplacesTheRunOnceTheNewOneHasACheckpoint) {
  const fs::path dir = finished_run("fault_replace");
  // The new run completes (its first checkpoint at strain 0.001): the old
  // one is gone, the aside copy deleted.
  const auto r = cgdem_cli(
      "run " + kSmall + "--set loading.final_strain=0.01 --set sample.seed=2 --overwrite --out " +
      dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir / ".replaced"));
  EXPECT_NE(read_file(dir / "config.toml").find("seed = 2"), std::string::npos);
  EXPECT_NE(read_file(dir / "summary.json").find("\"final_strain\": 0.01"), std::string::npos);
}

TEST(Faults, PackRefusesASampleOrARunInItsOutput) {
  const fs::path dir = finished_run("fault_pack");
  const auto r = cgdem_cli("pack " + kSmall + "--out " + dir.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("holds a run"), std::string::npos) << r.err;
  const fs::path s = test::scratch("fault_pack_sample");
  ASSERT_EQ(cgdem_cli("pack " + kSmall + "--out " + s.string()).status, 0);
  const auto again = cgdem_cli("pack " + kSmall + "--set sample.seed=3 --out " + s.string());
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(again.err.find("--overwrite"), std::string::npos) << again.err;
  EXPECT_EQ(
      cgdem_cli("pack " + kSmall + "--set sample.seed=3 --overwrite --out " + s.string()).status,
      0);
  for (const char* z : {"-1", "nan", "1e400"}) {
    EXPECT_EQ(cgdem_cli("pack " + kSmall + "--target-z " + z + " --out " +
                        test::scratch("fault_pack_z").string())
                  .status,
              2)
        << z;
  }
}

/// Every .json file under dir parses as strict JSON (UTF-8 included).
void expect_valid_json_files(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    ++n;
    EXPECT_FALSE(nlohmann::json::parse(read_file(e.path()), nullptr, false).is_discarded())
        << e.path();
  }
  EXPECT_GT(n, 0u) << dir;
}

TEST(Faults, ATabOrALatin1ByteInAPathKeepsTheJsonValid) {
  // A tab in sample.from: pack failed with a JSON error (exit 1) and left the
  // CSVs without sample.json. Paths are bytes: they must not break JSON.
  const fs::path base = test::scratch("fault_path_bytes");
  ASSERT_EQ(cgdem_cli("pack " + kSmall + "--out " + (base / "made").string()).status, 0);
  std::string csv = "x,y,z,diameter\n";
  {
    std::ifstream in(base / "made" / "particles.csv");
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) csv += line.substr(line.find(',') + 1) + "\n";
  }
  const fs::path tabbed = base / "in\ttab.csv";
  std::ofstream(tabbed) << csv;
  const fs::path out = base / "from_tab";
  const auto r = cgdem_cli("pack --set run.threads=1 --set sample.from='\"" + tabbed.string() +
                           "\"' --out '" + out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(read_file(out / "sample.json"));
  EXPECT_EQ(j["config"]["sample"]["from"], tabbed.string());  // the path itself, not mangled
  expect_valid_json_files(out);

  // A run and its analysis in a directory whose name is Latin-1 (0xE9): the
  // analysis failed with "incomplete UTF-8 string" (exit 1).
  const fs::path latin = base / "run\xe9";
  ASSERT_EQ(cgdem_cli("run " + kSmall + "--set loading.final_strain=0.003 --quiet --out '" +
                      latin.string() + "'")
                .status,
            0);
  const auto a = cgdem_cli("analyze --no-figures '" + latin.string() + "'");
  EXPECT_EQ(a.status, 0) << a.err;
  expect_valid_json_files(latin);

  // TOML holds UTF-8 only: a Latin-1 sample.from is bad input naming the key.
  const fs::path bad = base / "bad";
  const auto b = cgdem_cli("pack --set sample.from='\"" + (base / "lat\xe9.csv").string() +
                           "\"' --out '" + bad.string() + "'");
  EXPECT_EQ(b.status, 2) << b.err;
  EXPECT_NE(b.err.find("sample.from"), std::string::npos) << b.err;
  EXPECT_FALSE(fs::exists(bad / "particles.csv"));
  fs::remove_all(base);
}

TEST(Faults, PackWritesASampleAllOrNothing) {
  // sample.json cannot be replaced (a directory stands in its place): the
  // pack fails, and neither the new CSVs nor a staging directory are left.
  const fs::path s = test::scratch("fault_pack_whole");
  fs::create_directories(s / "sample.json" / "in_the_way");
  const auto r = cgdem_cli("pack " + kSmall + "--overwrite --quiet --out " + s.string());
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find(s.string()), std::string::npos) << r.err;
  for (const auto& e : fs::directory_iterator(s)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "sample.json" || name == DirectoryLock::kFileName) << name;
  }
  fs::remove_all(s);
}

TEST(Faults, ResumeTakesNoNewConfiguration) {
  const fs::path dir = finished_run("fault_resume_set");
  const auto r = cgdem_cli("run --resume " + dir.string() + " --set loading.final_strain=0.01");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--set"), std::string::npos) << r.err;
  // A run that stopped before its first checkpoint is started again without --overwrite.
  fs::remove(dir / "checkpoint.bin");
  fs::remove(dir / "summary.json");
  const auto resumed = cgdem_cli("run --resume " + dir.string());
  EXPECT_EQ(resumed.status, 2);
  EXPECT_NE(resumed.err.find("before its first checkpoint"), std::string::npos) << resumed.err;
  EXPECT_EQ(
      cgdem_cli("run " + kSmall + "--set loading.final_strain=0.001 --out " + dir.string()).status,
      0);
}

TEST(Faults, CutAndCorruptedSamplesAreRefused) {
  const fs::path src = test::scratch("fault_sample");
  ASSERT_EQ(cgdem_cli("pack " + kSmall + "--out " + src.string()).status, 0);
  const std::string bonds = read_file(src / "bonds.csv");
  struct Case {
    const char* name;
    std::string content;
    const char* message;
  };
  const std::size_t last = bonds.rfind('\n', bonds.size() - 2);
  const std::size_t second = bonds.find('\n', bonds.find("rest_gap") + 10);
  const std::vector<Case> cases = {
      // Cut mid-line, within the exponent of the last rest gap.
      {"cut", bonds.substr(0, bonds.size() - 5), "truncated"},
      // A whole line lost: the count against sample.json.
      {"dropped", bonds.substr(0, last + 1), "sample.json says"},
      {"gap", bonds.substr(0, second + 1) + "0,1,-4.99\n" + bonds.substr(second + 1), "rest gap"},
      {"twice", bonds + bonds.substr(second + 1, bonds.find('\n', second + 1) - second),
       "bonded twice"},
  };
  for (const Case& c : cases) {
    const fs::path dir = test::scratch(std::string("fault_sample_") + c.name);
    fs::copy(src, dir, fs::copy_options::recursive);
    fs::remove(dir / DirectoryLock::kFileName);
    write_file_atomic(dir / "bonds.csv", c.content);
    const auto r = cgdem_cli("run " + kSmall + "--sample " + dir.string() + " --out " +
                             (dir / "run").string());
    EXPECT_EQ(r.status, 2) << c.name;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.name << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "run" / "series.csv")) << c.name;
  }
}

TEST(Faults, AnalyzeOfADirectoryThatIsNotARunWritesNothing) {
  const fs::path dir = test::scratch("fault_analyze");
  fs::create_directories(dir);
  const auto r = cgdem_cli("analyze " + dir.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("holds no run"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(Faults, SigtermIsAnsweredWithinASecond) {
  // A run of 8000 beads (a few seconds per thousand steps on one thread):
  // the signal is seen after the chunk of about 0.1 s in progress.
  const fs::path dir = test::scratch("fault_signal");
  const std::string cmd = std::string(CGDEM_BINARY) +
                          " run --set sample.radius=12 --set sample.height=30 --set run.threads=1 "
                          "--out " +
                          dir.string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", ("exec " + cmd + " >/dev/null 2>&1").c_str(), nullptr);
    ::_exit(127);
  }
  // Wait until it runs (series.csv holds its first row), then signal it.
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(dir / "series.csv") ||
         read_file(dir / "series.csv").find("\n0,") == std::string::npos) {
    ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(120));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto t_signal = std::chrono::steady_clock::now();
  ::kill(pid, SIGTERM);
  int raw = 0;
  ::waitpid(pid, &raw, 0);
  const double latency =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_signal).count();
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 130);
  // About 0.1 s of stepping, a checkpoint and the summary; 2 s leaves room
  // for a loaded machine.
  EXPECT_LT(latency, 2.0) << latency << " s";
  std::printf("signal latency %.3f s\n", latency);
  EXPECT_TRUE(fs::exists(dir / "checkpoint.bin"));
}

}  // namespace
}  // namespace cgdem

namespace cgdem {
namespace {

TEST(Faults, MessagesNameTheKeyOrTheFileAtFault) {
  const std::string out = " --out " + test::scratch("fault_messages").string();
  struct Case {
    std::string args;
    const char* message;
  };
  const std::vector<Case> cases = {
      // A directory as the configuration ran the defaults for minutes, exit 0.
      {"run " + fs::temp_directory_path().string() + out, "a directory, not a configuration"},
      // A huge cylinder packed without end.
      {"pack --set sample.radius=1000" + out, "sample.radius: a cylinder of radius 1000"},
      {"pack --set sample.phi=1e400" + out, "beyond the range of a double"},
      {"pack --set sample.protocol=grw" + out,
       "one of \"inflate-expand\", \"compress-expand\", \"grow\""},
      {"run " + std::string(CGDEM_SOURCE_DIR) + "/examples/study_phi.toml" + out,
       "cgdem sweep FILE"},
  };
  for (const Case& c : cases) {
    const auto r = cgdem_cli(c.args);
    EXPECT_EQ(r.status, 2) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << ": " << r.err;
  }
}

TEST(Faults, ACutSnapshotIsLeftOutOfTheAnalysisWithANote) {
  const fs::path dir = finished_run("fault_npy");
  const fs::path snap = dir / "snapshots" / "snap_0001.npy";
  const std::string bytes = read_file(snap);
  write_file_atomic(snap, bytes.substr(0, bytes.size() / 2));
  const auto r = cgdem_cli("analyze --no-figures " + dir.string());
  EXPECT_EQ(r.status, 0) << r.err;  // was std::bad_alloc
  EXPECT_NE(r.out.find("snap_0001.npy left out"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("truncated"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace cgdem

namespace cgdem {
namespace {

TEST(Faults, ASweepDoesNotAdoptARunItDidNotStart) {
  const fs::path dir = test::scratch("fault_sweep_adopt");
  const std::string study = std::string(CGDEM_SOURCE_DIR) + "/examples/study_small.toml";
  ASSERT_EQ(cgdem_cli("sweep " + study + " --no-report --out " + dir.string()).status, 0);
  // As if the case had been run by hand with the same configuration (and
  // perhaps another sample): no marks of the sweep.
  const fs::path c = dir / "cases" / "phi0.45_seed1";
  fs::remove(c / "case.json");
  fs::remove(c / "progress.json");
  const auto r = cgdem_cli("sweep " + study + " --no-report --out " + dir.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("did not start"), std::string::npos) << r.err;
}

TEST(Faults, AnOutputThatCannotBeWrittenHasItsOwnExitStatus) {
  const auto r = cgdem_cli("run " + kSmall + "--out /proc/cgdem_cannot_write");
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("output error"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace cgdem

// The command line as a user meets it: exit statuses, messages that name the
// key at fault, and outputs that exist and say what they hold.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "cgdem/io/atomic_file.hpp"
#include "cli.hpp"
#include "small_run.hpp"

namespace cgdem {
namespace {

using Result = test::CliResult;
using test::cgdem_cli;

TEST(Cli, DefaultsPrintEveryKey) {
  const Result r = cgdem_cli("config --defaults");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* key :
       {"phi = 0.58", "seed = 1", "radius = \"2.11 mm\"", "height = \"5.91 mm\"",
        "bond_cutoff = 0.1", "velocity = \"46.4 mm/s\"", "final_strain = 0.30", "threads = 0"}) {
    EXPECT_NE(r.out.find(key), std::string::npos) << key;
  }
}

TEST(Cli, BadConfigExitsTwoNamingTheKey) {
  const auto dir = test::scratch("cli_bad");
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "bad.toml") << "[sample]\nphi = 0.5\nradius = \"3 kg\"\n";
  const Result r =
      cgdem_cli("pack " + (dir / "bad.toml").string() + " --out " + (dir / "s").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("sample.radius"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad.toml:3"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "s"));  // nothing written
  const Result s = cgdem_cli("run --set loading.velocity=abc --out " + (dir / "r").string());
  EXPECT_EQ(s.status, 2);
  EXPECT_NE(s.err.find("loading.velocity"), std::string::npos) << s.err;
}

TEST(Cli, UnstableTimestepIsRefused) {
  const auto dir = test::scratch("cli_dt");
  const Result r = cgdem_cli(
      "run --set sample.radius=2 --set sample.height=5 --set loading.clamp_depth=1 "
      "--set run.timestep=1.0 --out " +
      dir.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("run.timestep"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("unstable"), std::string::npos) << r.err;
}

TEST(Cli, PackWritesTheContractAndTargetZIsHit) {
  const auto dir = test::scratch("cli_pack");
  const Result r = cgdem_cli(
      "pack --set sample.radius=4 --set sample.height=8 --target-z 5.5 --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(read_file(dir / "sample.json"));
  for (const char* key : {"n_particles", "packing_fraction", "target_packing_fraction", "seed",
                          "n_bonds", "mean_bonds_per_particle", "std_bonds_per_particle",
                          "bond_cutoff", "radius", "height", "config"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  // --target-z chooses the cutoff from the sorted gaps: within 1/N of the target.
  EXPECT_NEAR(j["mean_bonds_per_particle"].get<double>(), 5.5, 0.05);
  EXPECT_NE(r.out.find("bond cutoff"), std::string::npos);
}

// A packing made in a mould of radius 3 D: three layers of a bead on the axis,
// a ring of 6 at 1.3 D and a ring of 12 at 2.5 D (against the wall).
std::string mould_packing() {
  std::string csv = "x,y,z,diameter\n";
  for (int layer = 0; layer < 3; ++layer) {
    const double z = 0.5 + layer;
    csv += "0,0," + std::to_string(z) + ",1\n";
    for (const auto& [n, r] : {std::pair{6, 1.3}, std::pair{12, 2.5}}) {
      for (int k = 0; k < n; ++k) {
        const double a = 2.0 * 3.14159265358979 * k / n + 0.1;
        csv += std::to_string(r * std::cos(a)) + "," + std::to_string(r * std::sin(a)) + "," +
               std::to_string(z) + ",1\n";
      }
    }
  }
  return csv;
}

TEST(Cli, PackOfAMouldPackingNamesBothRadii) {
  const auto dir = test::scratch("cli_mould");
  std::filesystem::create_directories(dir);
  const auto csv = dir / "mould.csv";
  write_file_atomic(csv, mould_packing());
  // The centre rule takes the circle through the centres, R = 2.5 D, and
  // says where the farthest bead surface is: the mould's wall, 3 D.
  Result r = cgdem_cli("pack --from " + csv.string() + " --out " + (dir / "centre").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("R = 2.5000 D (the circle through the centres)"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("farthest bead surface is at 3.0000 D"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sample.select = \"entire\""), std::string::npos) << r.out;
  // The entire rule takes the wall's radius, and has nothing to add.
  r = cgdem_cli("pack --from " + csv.string() + " --set sample.select='\"entire\"' --out " +
                (dir / "entire").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("R = 3.0000 D (the farthest bead surface)"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(read_file(dir / "entire" / "sample.json"));
  EXPECT_NEAR(j["radius"].get<double>(), 3.0, 1e-6);
}

TEST(Cli, RunWritesTheContract) {
  const auto dir = test::scratch("cli_run");
  const Result r = cgdem_cli(
      "run --set sample.radius=2.5 --set sample.height=6 --set loading.clamp_depth=1 "
      "--set loading.final_strain=0.002 --set loading.velocity=1e-3 --out " +
      dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(read_file(dir / "summary.json"));
  for (const char* key : {"n_particles", "packing_fraction", "mean_bonds_per_particle", "steps",
                          "final_strain", "peak_stress", "peak_stress_mpa", "peak_strain",
                          "broken_bonds", "wall_seconds", "particle_steps_per_second", "threads"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  // Every table starts with its header line; its metadata is in NAME.meta.json.
  const std::string series = read_file(dir / "series.csv");
  EXPECT_EQ(series.rfind("step,time,strain,stress,stress_mpa,intact_bonds,broken_bonds,mean_z,"
                         "contacts,kinetic_energy",
                         0),
            0u);
  for (const char* f : {"series", "breaks", "sample/particles", "sample/bonds"}) {
    EXPECT_NE(read_file(dir / (std::string(f) + ".csv")).front(), '#') << f;
    const auto meta = nlohmann::json::parse(read_file(dir / (std::string(f) + ".meta.json")));
    EXPECT_EQ(meta["program"], "cgdem") << f;
    EXPECT_FALSE(meta["description"].empty()) << f;
  }
  const auto meta = nlohmann::json::parse(read_file(dir / "series.meta.json"));
  EXPECT_EQ(meta["seed"], 1);
  EXPECT_EQ(meta["config"]["sample"]["radius"], 2.5);
  EXPECT_GT(meta["units"]["stress_mpa"].get<double>(), 0.0);
  EXPECT_TRUE(std::filesystem::exists(dir / "snapshots" / "snap_0000.npy"));
  EXPECT_TRUE(std::filesystem::exists(dir / "snapshots" / "snap_0000.vtu"));
  EXPECT_TRUE(std::filesystem::exists(dir / "breaks.csv"));
  // Resuming a completed run says so and rewrites nothing (its summary kept
  // its rate; it was rewritten with a rate of 0).
  const std::string summary = read_file(dir / "summary.json");
  const Result resumed = cgdem_cli("run --resume " + dir.string());
  EXPECT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("already complete"), std::string::npos) << resumed.out;
  EXPECT_EQ(read_file(dir / "summary.json"), summary);
  // A new run into a directory that holds one is refused, and the run is untouched.
  const std::string before = read_file(dir / "series.csv");
  const Result again = cgdem_cli("run --set sample.radius=2.5 --out " + dir.string());
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(again.err.find("already holds a run"), std::string::npos) << again.err;
  EXPECT_EQ(read_file(dir / "series.csv"), before);
  EXPECT_TRUE(std::filesystem::exists(dir / "summary.json"));
}

}  // namespace
}  // namespace cgdem

// Reading run directories, whole or partial, and the summary.json contract of
// `cgdem analyze` (issue 4).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cgdem/analysis/analysis_writer.hpp"
#include "cgdem/analysis/analyze_run.hpp"
#include "cgdem/analysis/profiles.hpp"
#include "cgdem/analysis/run_reader.hpp"
#include "cgdem/io/atomic_file.hpp"
#include "support.hpp"

namespace cgdem::analysis {
namespace {

namespace fs = std::filesystem;
using test::near;

fs::path fresh_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() /
      (name + "_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(AnalysisRunReader, CsvSkipsCommentsAndAPartialLastLine) {
  const CsvTable t = parse_csv("# a comment\n# another\nstep,strain\n0,0\n1,1e-4\n2,2e-");
  ASSERT_EQ(t.columns.size(), 2u);
  EXPECT_EQ(t.column("strain"), 1);
  EXPECT_EQ(t.column("nope"), -1);
  EXPECT_EQ(t.rows.size(), 2u);
  EXPECT_TRUE(t.partial_last_line);
  EXPECT_EQ(t.dropped_rows, 1u);
  const CsvTable bad = parse_csv("a,b\n1,2\n1,x\n3\n4,5\n");
  EXPECT_EQ(bad.rows.size(), 2u);
  EXPECT_EQ(bad.dropped_rows, 2u);
}

TEST(AnalysisRunReader, PartialRunIsAnalysedAsFarAsItGot) {
  // A run still going: no summary.json, no snapshots, a series being written, no breaks yet.
  const fs::path d = fresh_dir("cgdem_test_partial_run");
  std::string series =
      "# cgdem series\nstep,time,strain,stress,stress_mpa,intact_bonds,broken_bonds,mean_z,"
      "contacts,kinetic_energy,elastic_energy,time_s\n";
  for (int k = 0; k <= 40; ++k) {
    const double e = 1e-4 * k;
    series += std::to_string(k) + ",0," + std::to_string(e) + "," + std::to_string(0.3 * e) + "," +
              std::to_string(0.3 * e * 286.71) + ",100,0,6,0,0,0,0\n";
  }
  series += "41,0,0.0041,0.00";  // being written
  write_file_atomic(d / "series.csv", series);
  write_file_atomic(d / "breaks.csv",
                    "# cgdem breaks\nstep,time,strain,id_i,id_j,x,y,z,rest_gap,normal_energy,"
                    "tangential_energy\n");
  const RunData run = read_run(d);
  EXPECT_FALSE(run.complete);
  EXPECT_EQ(run.series.size(), 41u);
  EXPECT_TRUE(run.breaks.empty());
  EXPECT_FALSE(run.notes.empty());
  const AnalysisReport a = analyze_run(run);
  EXPECT_TRUE(a.fit.ok);
  EXPECT_TRUE(
      near(a.fit.modulus, 0.3, 1e-9));  // an exact line (3e-5 k has 5 decimals): rounding only
  EXPECT_EQ(a.failure.mode, FailureMode::undetermined);
  auto skipped = [&](const std::string& what) {
    for (const auto& s : a.skipped) {
      if (s.what.find(what) != std::string::npos) return true;
    }
    return false;
  };
  EXPECT_TRUE(skipped("entropy"));
  EXPECT_TRUE(skipped("correlation"));
  EXPECT_TRUE(skipped("local packing"));
  EXPECT_TRUE(skipped("dilatancy") || skipped("local packing"));

  // The contract names are all in summary.json, null where not computed.
  const auto files = write_analysis_csv(d / "analysis", run, a, {});
  write_analysis_summary(d / "analysis", run, a, {}, files, FigureStatus{"skipped", "test", {}});
  const auto j = nlohmann::json::parse(read_file(d / "analysis" / "summary.json"));
  for (const char* key :
       {"youngs_modulus", "youngs_modulus_mpa", "fit_strain_range", "peak_stress_mpa",
        "peak_strain", "post_peak_drop", "failure_mode", "failure_mode_evidence", "dilatancy",
        "entropy_min", "n_breaks", "not_computed"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["failure_mode"], "undetermined");
  EXPECT_TRUE(j["entropy_min"].is_null());
  EXPECT_EQ(j["n_breaks"], 0);
  EXPECT_TRUE(near(j["youngs_modulus_mpa"].get<double>(), 0.3 * 286.71, 1e-4));
  fs::remove_all(d);
}

TEST(AnalysisProfiles, AffineCompressionLeavesNoResidual) {
  // Beads displaced exactly by the uniform compression u_z = eps (H - z0):
  // the residual is zero in every layer; the Z map follows the break log.
  const double H = 10.0, eps = 0.05;
  Snapshot s0, s1;
  for (std::uint32_t i = 0; i < 100; ++i) {
    const Vec3 r0{0.0, 0.0, 0.1 * i + 0.05};
    for (Snapshot* s : {&s0, &s1}) {
      s->id.push_back(i);
      s->position0.push_back(r0);
      s->diameter.push_back(1.0);
      s->family.push_back(0);
    }
    s0.position.push_back(r0);
    s1.position.push_back({r0.x, r0.y, r0.z + eps * (H - r0.z)});
    s0.bonds.push_back(4);
    s1.bonds.push_back(i < 10 ? 3 : 4);
  }
  s1.strain = eps;
  s1.step = 10;
  const Profile p = vertical_profile(s1, &s0, CompressionFrame{H, 0.0}, 5);
  for (const ProfileBin& b : p.bins) {
    EXPECT_EQ(b.n, 20u);
    EXPECT_TRUE(near(b.mean_uz_residual, 0.0, 0.0, 1e-12));
  }
  EXPECT_TRUE(near(p.bins[0].mean_dz, -0.5, 1e-12));  // 10 of the 20 lost one bond
  // Breaks: beads 0..9 with 100..109 (in layer 0 and 4 of 5), at strain 0.01.
  std::vector<BreakRecord> br;
  for (std::uint32_t i = 0; i < 10; ++i) {
    BreakRecord b;
    b.step = 2;
    b.strain = 0.01;
    b.id_i = i;
    b.id_j = 90 + i;
    br.push_back(b);
  }
  const std::vector<double> levels{0.0, 0.02};
  const CoordinationMap m = coordination_map(s1, br, levels, H, 5);
  // s1 has seen the breaks (step 10 >= 2): the map adds them back for Z(0) (layer 0: beads 0..9
  // back to 4) and takes them off again from strain 0.01 on.
  EXPECT_TRUE(near(m.mean_z[0 * 5 + 0], 4.0, 1e-12));
  EXPECT_TRUE(near(m.mean_z[1 * 5 + 0], 3.5, 1e-12));
  EXPECT_EQ(m.unknown_ids, 0u);
}

TEST(AnalysisProfiles, CompressionFrameWithRigidClamps) {
  // The clamps move rigidly (bottom by eps H, top not at all), the free part
  // shortens uniformly, and reference_z inverts the map exactly (rounding).
  const CompressionFrame f{10.0, 2.0};
  const double eps = 0.05;
  EXPECT_DOUBLE_EQ(f.uniform_uz(1.0, eps), 0.5);
  EXPECT_DOUBLE_EQ(f.uniform_uz(9.0, eps), 0.0);
  EXPECT_TRUE(near(f.uniform_uz(5.0, eps), 0.5 * 3.0 / 6.0, 1e-14));
  EXPECT_TRUE(near(f.free_height(eps), 5.5, 1e-14));
  for (double z0 : {0.5, 2.0, 3.3, 5.0, 7.9, 8.0, 9.5}) {
    EXPECT_TRUE(near(f.reference_z(z0 + f.uniform_uz(z0, eps), eps), z0, 1e-13)) << z0;
  }
  // Without clamps: the affine field of the whole cylinder.
  const CompressionFrame g{10.0, 0.0};
  EXPECT_TRUE(near(g.uniform_uz(3.0, eps), eps * 7.0, 1e-14));
  EXPECT_TRUE(near(g.reference_z(3.0 + eps * 7.0, eps), 3.0, 1e-14));
}

}  // namespace
}  // namespace cgdem::analysis

// The failure-mode rule (docs/model.md section 7, item 7): synthetic signatures of
// each mode, first as evidence, then end to end from synthetic runs (stress
// curve, breaks and snapshots) through analyze_run.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <vector>

#include "cgdem/analysis/analyze_run.hpp"
#include "cgdem/analysis/failure_mode.hpp"
#include "cgdem/core/rng.hpp"
#include "cgdem/io/snapshot_io.hpp"
#include "support.hpp"

namespace cgdem::analysis {
namespace {

FailureEvidence shear_evidence() {
  FailureEvidence e;
  e.n_breaks = 2000;
  e.has_stress = true;
  e.past_peak = true;
  e.peak_stress = 1.0;
  e.peak_strain = 0.01;
  e.strain_end = 0.1;
  e.post_peak_drop = 0.6;
  e.early_drop = 0.5;
  e.modulus = 100;
  e.end_slope = 0;
  e.stress_drops = 1;
  e.has_correlation = true;
  e.theta_peak_deg = 47.5;
  e.correlation_strength = 0.4;
  e.has_dilatancy = true;
  e.phi_change = -0.01;
  e.has_entropy = true;
  e.entropy_min = 0.8;
  e.has_anticrack = true;
  return e;
}

TEST(AnalysisFailureMode, ClassifiesEachSignature) {
  const FailureEvidence shear = shear_evidence();
  EXPECT_EQ(classify_failure(shear).mode, FailureMode::shear_band);
  EXPECT_EQ(classify_failure(shear).score_shear_band, 2);

  // A brittle peak needs dilatancy or diagonal damage; either one will do.
  FailureEvidence only_dilatant = shear;
  only_dilatant.theta_peak_deg = 87.5;
  EXPECT_EQ(classify_failure(only_dilatant).mode, FailureMode::shear_band);
  FailureEvidence neither = only_dilatant;
  neither.phi_change = 0.0;
  EXPECT_EQ(classify_failure(neither).mode, FailureMode::undetermined);

  // A yield plateau: the stress falls little within one peak strain, the end is flat.
  FailureEvidence ductile = shear;
  ductile.post_peak_drop = 0.35;  // a slow decline over the run is still yielding
  ductile.early_drop = 0.08;
  ductile.end_slope = -2;
  ductile.correlation_strength = 0.05;
  ductile.phi_change = 0.01;
  EXPECT_EQ(classify_failure(ductile).mode, FailureMode::ductile);

  // The same curve still hardening at the end: no mode.
  FailureEvidence hardening = ductile;
  hardening.end_slope = 40;  // 0.4 E
  const FailureModeResult h = classify_failure(hardening);
  EXPECT_EQ(h.mode, FailureMode::undetermined);
  EXPECT_NE(h.reason.find("hardening"), std::string::npos) << h.reason;

  // An anti-crack: the thin layer and the jump, not dilatant; it wins over the
  // hardening curve of a porous sample.
  FailureEvidence anticrack = hardening;
  anticrack.thin_layer = true;
  anticrack.displacement_jump = true;
  anticrack.recovered_drops = 5;
  EXPECT_EQ(classify_failure(anticrack).mode, FailureMode::compaction_band);
  EXPECT_EQ(classify_failure(anticrack).score_compaction_band, 3);

  // Intermittent drops and compaction alone, without the layer or without the
  // jump, are not an anti-crack.
  FailureEvidence no_jump = anticrack;
  no_jump.displacement_jump = false;
  EXPECT_EQ(classify_failure(no_jump).mode, FailureMode::undetermined);
  FailureEvidence no_layer = anticrack;
  no_layer.thin_layer = false;
  EXPECT_EQ(classify_failure(no_layer).mode, FailureMode::undetermined);
  // A dilating sample's layer is not an anti-crack.
  FailureEvidence dilating = anticrack;
  dilating.phi_change = -0.01;
  EXPECT_NE(classify_failure(dilating).mode, FailureMode::compaction_band);

  // Missing evidence does not count; too few breaks: undetermined.
  FailureEvidence no_snapshots = shear;
  no_snapshots.has_dilatancy = false;
  EXPECT_EQ(classify_failure(no_snapshots).mode, FailureMode::shear_band);  // diagonal damage
  FailureEvidence few = shear;
  few.n_breaks = 10;
  EXPECT_EQ(classify_failure(few).mode, FailureMode::undetermined);

  // Every sign is listed with its evidence, required or supporting.
  const FailureModeResult r = classify_failure(anticrack);
  std::size_t required = 0;
  for (const Criterion& c : r.criteria) required += c.required;
  EXPECT_EQ(required, 5u);  // 3 compaction, 1 shear, 1 ductile
}

TEST(AnalysisFailureMode, DropsComeWithTheirBursts) {
  // Two drops; breaks at a mean rate of 100 per unit strain, and 50 more in
  // the first drop's interval [0.10, 0.11]: a burst there, none at the second.
  StressDrops d;
  d.drops = 2;
  d.strain = {0.10, 0.15};
  d.strain_bottom = {0.11, 0.16};
  d.magnitude = {0.1, 0.1};
  std::vector<double> breaks;
  for (int k = 0; k < 20; ++k) breaks.push_back(0.01 * k + 0.005);  // 100 per unit strain
  for (int k = 0; k < 50; ++k) breaks.push_back(0.1 + 0.0002 * k);
  const std::vector<double> lo = {0.0, 0.1, 0.15}, hi = {0.1, 0.15, 0.2},
                            entropy = {0.95, 0.6, 0.97};
  const auto ev = drop_events(d, breaks, 0.2, 3e-4, lo, hi, entropy);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_TRUE(ev[0].spike);
  EXPECT_TRUE(ev[0].entropy_dip);  // 0.6 < the median 0.95
  EXPECT_FALSE(ev[1].spike);
  EXPECT_FALSE(ev[1].entropy_dip);
  EXPECT_EQ(ev[0].breaks, 51u);  // 50 + the one at 0.105
}

TEST(AnalysisFailureMode, FindsRecoveredStressDrops) {
  // A sawtooth: rises by 1, falls by 0.3, four times; h = 0.1.
  std::vector<double> x, y;
  double s = 0;
  for (int tooth = 0; tooth < 4; ++tooth) {
    for (int k = 0; k < 10; ++k) {
      s += 0.1;
      x.push_back(static_cast<double>(x.size()));
      y.push_back(s);
    }
    s -= 0.3;
    x.push_back(static_cast<double>(x.size()));
    y.push_back(s);
  }
  const StressDrops d = find_stress_drops(x, y, 0.1);
  EXPECT_EQ(d.drops, 4u);
  EXPECT_EQ(d.recovered, 3u);  // the last drop is not followed by a rise
  for (double m : d.magnitude) EXPECT_TRUE(test::near(m, 0.3, 1e-9));
}

// ---------------------------------------------------------------------------
// End to end: synthetic runs.

enum class Kind { shear, ductile, compaction };

/// A run of `kind`: its stress curve, 1500 breaks (on a 45 degree band, spread
/// uniformly, or on a horizontal band) and four snapshots of a lattice that
/// dilates, keeps its volume, or compacts.
RunData synthetic_run(Kind kind, const std::filesystem::path& dir) {
  RunData run;
  run.dir = dir;
  run.cylinder = Cylinder{10.5, 29.4};
  run.mpa_per_stress = 286.71;
  run.status = "completed";
  run.complete = true;
  const double peak = 0.01, e_mod = 1.0;
  for (int k = 0; k <= 1000; ++k) {
    const double eps = 1e-4 * k;
    double s = 0;
    switch (kind) {
      case Kind::shear:
        s = eps < 0.01 ? e_mod * eps : std::max(0.2 * peak, peak - 0.5 * (eps - 0.01));
        break;
      case Kind::ductile:
        s = eps < 0.01 ? e_mod * eps : peak * (1 + 0.01 * (eps - 0.01));
        break;
      case Kind::compaction: {
        // Rise to the peak, then a sawtooth: drops of 30 % of the peak every 0.01.
        if (eps < 0.01)
          s = e_mod * eps;
        else
          s = peak * (0.7 + 0.3 * std::fmod((eps - 0.01) / 0.01, 1.0));
        break;
      }
    }
    SeriesRow r;
    r.step = static_cast<std::uint64_t>(k);
    r.strain = eps;
    r.stress = s;
    r.stress_mpa = s * run.mpa_per_stress;
    run.series.push_back(r);
  }
  // The lattice of the snapshots below: 7 x 7 x 29 beads, z_0 = 0.5 ... 28.5.
  const auto site = [](double x, double y, double z) {
    const auto clampi = [](double v, int lo, int hi) {
      return std::clamp(static_cast<int>(std::lround(v)), lo, hi);
    };
    const int ix = clampi(x / 1.5 + 3, 0, 6), iy = clampi(y / 1.5 + 3, 0, 6),
              iz = clampi(z - 0.5, 0, 28);
    return static_cast<std::uint32_t>((iz * 7 + iy) * 7 + ix);
  };
  Rng rng(9);
  for (int b = 0; b < 1500; ++b) {
    const double eps = 0.01 + 0.09 * b / 1500.0;
    Vec3 p;
    do {
      p = {rng.uniform(-10.5, 10.5), rng.uniform(-10.5, 10.5), 0};
    } while (p.x * p.x + p.y * p.y > 10.5 * 10.5);
    switch (kind) {
      case Kind::shear:
        p.z = 14.7 + p.x + rng.uniform(-0.5, 0.5);
        break;
      case Kind::ductile:
        p.z = rng.uniform(2.5 + eps * 29.4, 29.4 - 2.5);
        break;  // the free part
      case Kind::compaction:
        p.z = 14.7 + rng.uniform(-0.5, 0.5);
        break;
    }
    BreakRecord r;
    r.step = static_cast<std::uint64_t>(b);
    r.strain = eps;
    r.position = p;
    r.id_i = r.id_j = site(p.x, p.y, p.z);
    run.breaks.push_back(r);
  }
  std::filesystem::create_directories(dir);
  const double strains[] = {0.0, 0.03, 0.06, 0.1};
  for (int k = 0; k < 4; ++k) {
    const double eps = strains[k];
    // Lateral and vertical stretch of the lattice.
    double lat = 1, ver = 1;
    switch (kind) {
      case Kind::shear:
        lat = 1 + eps;
        ver = 1 - eps;
        break;  // volume grows
      case Kind::ductile:
        lat = 1 / std::sqrt(1 - eps);
        ver = 1 - eps;
        break;  // volume kept
      case Kind::compaction:
        lat = 1;
        ver = 1 - 0.5 * eps;
        break;  // volume shrinks
    }
    Snapshot s;
    s.strain = eps;
    s.step = static_cast<std::uint64_t>(k);
    std::uint32_t id = 0;
    for (int z = 0; z < 29; ++z) {
      for (int y = 0; y < 7; ++y) {
        for (int x = 0; x < 7; ++x) {
          const Vec3 r0{1.5 * (x - 3.0), 1.5 * (y - 3.0), z + 0.5};
          s.id.push_back(id++);
          s.position0.push_back(r0);
          // The compaction: half of the shortening uniform, half in the band at z_0 = 14.7.
          const double uz = kind == Kind::compaction
                                ? 0.5 * eps * (29.4 - r0.z) + (r0.z < 14.7 ? 0.5 * eps * 29.4 : 0.0)
                                : 29.4 - (29.4 - r0.z) * ver - r0.z;
          s.position.push_back({r0.x * lat, r0.y * lat, r0.z + uz});
          s.diameter.push_back(1.0);
          s.bonds.push_back(6);
          s.family.push_back(z < 2 ? 1 : (z > 26 ? 2 : 0));
        }
      }
    }
    SnapshotEntry e;
    e.index = k;
    e.step = s.step;
    e.strain = eps;
    e.file = dir / ("snap_" + std::to_string(k) + ".npy");
    write_snapshot_npy(e.file, s);
    run.snapshots.push_back(e);
  }
  return run;
}

class SyntheticRun : public ::testing::TestWithParam<Kind> {};

TEST_P(SyntheticRun, IsClassifiedAsItsMode) {
  const Kind kind = GetParam();
  const auto dir = std::filesystem::temp_directory_path() /
                   ("cgdem_test_failure_" + std::to_string(static_cast<int>(kind)) + "_" +
                    std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  const RunData run = synthetic_run(kind, dir);
  const AnalysisReport a = analyze_run(run);
  std::filesystem::remove_all(dir);
  const FailureMode want = kind == Kind::shear     ? FailureMode::shear_band
                           : kind == Kind::ductile ? FailureMode::ductile
                                                   : FailureMode::compaction_band;
  EXPECT_EQ(a.failure.mode, want) << a.failure.reason;
  EXPECT_TRUE(test::near(a.fit.modulus, 1.0, 1e-9));  // the exact line before the peak
  EXPECT_TRUE(a.dilatancy.ok);
  switch (kind) {
    case Kind::shear:
      EXPECT_EQ(a.dilatancy.sign, "dilatant");
      break;
    case Kind::ductile:
      EXPECT_EQ(a.dilatancy.sign, "none");
      break;
    case Kind::compaction:
      EXPECT_EQ(a.dilatancy.sign, "compactant");
      break;
  }
}

INSTANTIATE_TEST_SUITE_P(AnalysisFailureMode, SyntheticRun,
                         ::testing::Values(Kind::shear, Kind::ductile, Kind::compaction));

}  // namespace
}  // namespace cgdem::analysis

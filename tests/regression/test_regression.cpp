// Regression: the small sample compressed past its peak, against a stored
// reference (tests/regression/data/small_reference.json) that records its
// own tolerances.
//
// Regenerate (after a deliberate change of the physics, and say why in the
// commit):  CGDEM_REGENERATE=1 build/tests/cgdem_regression_tests --gtest_filter='Regression.*'
//
// Tolerances: the run is deterministic, so the same build gives the same
// bits. A different compiler or flags (FMA contraction, -march=native) change
// the last bits of sums, and the dynamics amplify such differences once bonds
// break. Before the first break the response is a smooth elastic one, so the
// stress there must agree to 1e-6 (relative). The peak stress must agree to
// 2 % and the number of broken bonds to 10 %: the scatter of those between
// seeds of this sample is several times larger, so a real change of the
// physics (a sign, a factor, a threshold) still fails the test.

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "small_run.hpp"
#include "support.hpp"

namespace cgdem {
namespace {

struct Curve {
  std::vector<double> strain, stress;
  std::vector<long> broken;
};

Curve read_series(const std::filesystem::path& path) {
  Curve c;
  std::istringstream in(test::data_lines(path));
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    c.strain.push_back(std::stod(f[2]));
    c.stress.push_back(std::stod(f[3]));
    c.broken.push_back(std::stol(f[6]));
  }
  return c;
}

// Runs the small sample with `extra` settings in the scratch directory
// `name` (one per test: ctest runs tests in parallel) and, unless
// regenerating, compares it with the stored reference.
void check_against_reference(const std::string& name, const std::vector<std::string>& extra,
                             bool may_regenerate) {
  const auto ref_path =
      std::filesystem::path(CGDEM_SOURCE_DIR) / "tests/regression/data/small_reference.json";
  const Config config = test::small_config(extra);
  RunOptions opt;
  opt.dir = test::scratch(name);
  const RunSummary s = run_compression(config, prepare_sample(config), opt);
  ASSERT_EQ(s.status, "completed");
  const Curve c = read_series(opt.dir / "series.csv");
  std::vector<double> elastic;  // stress at each row before the first break
  for (std::size_t k = 0; k < c.strain.size() && c.broken[k] == 0; ++k)
    elastic.push_back(c.stress[k]);

  if (may_regenerate && std::getenv("CGDEM_REGENERATE")) {
    nlohmann::ordered_json j;
    j["about"] = "small sample of tests/regression/small_run.hpp; see test_regression.cpp";
    j["tolerance"] = {
        {"elastic_stress_rel", 1e-6}, {"peak_stress_rel", 0.02}, {"broken_bonds_rel", 0.10}};
    j["n_particles"] = s.n_particles;
    j["n_bonds"] = s.n_bonds;
    j["peak_stress"] = s.peak_stress;
    j["peak_strain"] = s.peak_strain;
    j["broken_bonds"] = s.broken_bonds;
    j["elastic_stress"] = elastic;
    std::ofstream(ref_path) << j.dump(2) << "\n";
    GTEST_SKIP() << "reference regenerated: " << ref_path;
  }
  std::ifstream in(ref_path);
  ASSERT_TRUE(in) << "missing reference " << ref_path;
  const auto ref = nlohmann::json::parse(in);
  const auto& tol = ref["tolerance"];
  EXPECT_EQ(s.n_particles, ref["n_particles"].get<std::size_t>());
  EXPECT_EQ(s.n_bonds, ref["n_bonds"].get<std::size_t>());
  const auto ref_elastic = ref["elastic_stress"].get<std::vector<double>>();
  ASSERT_GE(ref_elastic.size(), 3u);
  const std::size_t n = std::min(elastic.size(), ref_elastic.size());
  ASSERT_GE(n + 1, ref_elastic.size());  // the first break may shift by one row at most
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_TRUE(
        test::near(elastic[k], ref_elastic[k], tol["elastic_stress_rel"].get<double>(), 1e-12))
        << "row " << k;
  }
  EXPECT_TRUE(test::near(s.peak_stress, ref["peak_stress"].get<double>(),
                         tol["peak_stress_rel"].get<double>()));
  EXPECT_TRUE(test::near(static_cast<double>(s.broken_bonds), ref["broken_bonds"].get<double>(),
                         tol["broken_bonds_rel"].get<double>()));
  // Past the peak: the test must actually cover failure.
  EXPECT_LT(c.stress.back(), s.peak_stress);
}

TEST(Regression, SmallSamplePastPeak) {
  check_against_reference("regression", {}, true);
}

// The slab order sums the same forces in another order: a difference of
// round-off, like that of another compiler, so it must meet the same
// tolerances against the reference (which is of the Morton order).
TEST(Regression, SlabOrderMatchesTheReference) {
  check_against_reference("regression_slabs", {"run.particle_order=\"slabs\""}, false);
}

}  // namespace
}  // namespace cgdem

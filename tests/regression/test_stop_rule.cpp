// loading.stop_fraction stops a run after its peak, never on the first rows:
// a "grow" sample starts with residual overlaps of up to 1e-4 D, whose small
// stress at strain 0 used to be taken as the peak (the run stopped at strain
// 1e-4 for seeds 1, 3, 4, 5 and 6 of this small sample).

#include <gtest/gtest.h>

#include "small_run.hpp"

namespace cgdem {
namespace {

TEST(StopRule, StopsAfterTheRealPeakNotOnTheStartUp) {
  for (const char* seed : {"1", "4"}) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const Config config =
        test::small_config({"sample.protocol=\"grow\"", std::string("sample.seed=") + seed,
                            "loading.stop_fraction=0.85", "loading.final_strain=0.2"});
    RunOptions opt;
    opt.dir = test::scratch(std::string("stop_rule_") + seed);
    const RunSummary s = run_compression(config, prepare_sample(config), opt);
    EXPECT_EQ(s.status, "stopped");
    // The small sample peaks at a strain of 0.03 to 0.045 with bonds breaking.
    EXPECT_GT(s.peak_strain, 0.02);
    EXPECT_GT(s.broken_bonds, 10u);
    EXPECT_GE(s.final_strain, s.peak_strain + 0.002);
    EXPECT_LT(s.final_strain, 0.2);
  }
}

}  // namespace
}  // namespace cgdem

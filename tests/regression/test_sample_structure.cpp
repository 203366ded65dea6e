// The structure of a small sample, pinned for each packing protocol and
// seeding (the stratified cases are the samples of earlier versions): Z, the
// fraction of the bonds in contact and the median rest gap (docs/model.md,
// "Sample preparation"; docs/validation.md for the default cylinder).
//
// Tolerances: a small sample (R = 5, H = 10: 600-900 beads) has a Z that
// scatters by about 0.05 between seeds, and another compiler's round-off
// (FMA contraction) leads the projections to another packing of the same
// statistics, so Z is pinned to +-0.1. That still tells the seedings apart at
// phi = 0.40 (4.15 against 3.95) and grow from the expanding protocols at 0.58
// (6.87 and 6.99 against 6.74), and the contact fraction and the median
// gap, pinned to +-0.03 and +-5e-4 D, tell them apart at any phi (none in
// contact and a median gap of ~0.01 D, against 31-63 % in contact).

#include <gtest/gtest.h>

#include "cgdem/io/config.hpp"
#include "cgdem/io/sample_io.hpp"
#include "cgdem/prepare/prepare_sample.hpp"

namespace cgdem {
namespace {

struct Pinned {
  const char* protocol;
  const char* seeding;
  const char* phi;
  double z;
  double in_contact;
  double median_gap;
};

TEST(SampleStructure, SmallSampleOfEachProtocolIsPinned) {
  const Pinned cases[] = {
      {"inflate-expand", "uniform", "0.40", 4.145, 0.0, 0.0129},
      {"inflate-expand", "uniform", "0.58", 6.869, 0.0, 0.0100},
      {"inflate-expand", "stratified", "0.40", 3.945, 0.0, 0.0132},
      {"compress-expand", "uniform", "0.40", 4.175, 0.0, 0.0103},
      {"compress-expand", "stratified", "0.40", 4.081, 0.0, 0.0104},
      {"compress-expand", "stratified", "0.58", 6.986, 0.0, 0.0100},
      {"grow", "stratified", "0.40", 4.010, 0.306, 0.0039},
      {"grow", "stratified", "0.58", 6.744, 0.633, 0.0000},
  };
  for (const Pinned& c : cases) {
    SCOPED_TRACE(::testing::Message() << c.protocol << ", " << c.seeding << ", phi " << c.phi);
    const Config config = parse_config(
        "", "test",
        {"sample.radius=5", "sample.height=10", "sample.seed=11",
         std::string("sample.phi=") + c.phi, std::string("sample.protocol=\"") + c.protocol + "\"",
         std::string("sample.seeding=\"") + c.seeding + "\""});
    const SampleStats st = sample_stats(prepare_sample(config));
    EXPECT_NEAR(st.mean_bonds_per_particle, c.z, 0.1);
    EXPECT_NEAR(st.bonds_in_contact_fraction, c.in_contact, 0.03);
    EXPECT_NEAR(st.median_rest_gap, c.median_gap, 5e-4);
  }
}

}  // namespace
}  // namespace cgdem

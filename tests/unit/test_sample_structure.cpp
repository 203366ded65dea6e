// The structure numbers of a sample (sample.json): bonds in contact, contacts
// per particle, the rest-gap histogram and its median, against a brute-force
// count over all pairs of beads (docs/model.md, "Sample preparation").

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "cgdem/io/config.hpp"
#include "cgdem/io/sample_io.hpp"
#include "cgdem/prepare/prepare_sample.hpp"

namespace cgdem {
namespace {

/// Every pair gap below `cutoff`, by brute force over all pairs of beads.
std::vector<double> all_gaps_below(const Particles& p, double cutoff) {
  std::vector<double> gaps;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double gap =
          norm(p.position[i] - p.position[j]) - 0.5 * (p.diameter[i] + p.diameter[j]);
      if (gap < cutoff) gaps.push_back(gap);
    }
  }
  return gaps;
}

void expect_structure_is_the_brute_force_count(const Sample& s) {
  const SampleStats st = sample_stats(s);
  std::vector<double> gaps = all_gaps_below(s.particles, s.bond_cutoff);
  ASSERT_EQ(gaps.size(), st.n_bonds);
  const auto n = static_cast<double>(s.particles.size());

  std::size_t in_contact = 0;
  for (double g : gaps) in_contact += g < 1e-3 ? 1 : 0;
  EXPECT_EQ(st.bonds_in_contact, in_contact);
  EXPECT_DOUBLE_EQ(st.bonds_in_contact_fraction,
                   static_cast<double>(in_contact) / static_cast<double>(gaps.size()));
  EXPECT_DOUBLE_EQ(st.contacts_per_particle, 2.0 * static_cast<double>(in_contact) / n);

  // The histogram: one linear search per gap over the documented edges.
  const std::vector<double> edges(std::begin(SampleStats::kGapEdges),
                                  std::end(SampleStats::kGapEdges));
  std::vector<std::size_t> counts(edges.size() - 1, 0);
  for (double g : gaps) {
    std::size_t k = 0;
    while (k + 1 < counts.size() && g >= edges[k + 1]) ++k;
    ++counts[k];
  }
  EXPECT_EQ(st.rest_gap_counts, counts);
  std::size_t total = 0;
  for (std::size_t c : st.rest_gap_counts) total += c;
  EXPECT_EQ(total, st.n_bonds);

  std::sort(gaps.begin(), gaps.end());
  const std::size_t m = gaps.size() / 2;
  const double median = gaps.size() % 2 ? gaps[m] : 0.5 * (gaps[m - 1] + gaps[m]);
  // The bonds store the gap as computed by the cell list: the same formula.
  EXPECT_NEAR(st.median_rest_gap, median, 1e-12);
  EXPECT_NEAR(st.min_rest_gap, gaps.front(), 1e-12);
}

TEST(SampleStructure, NumbersAreTheBruteForceCount) {
  for (const char* protocol : {"inflate-expand", "compress-expand", "grow"}) {
    for (const char* phi : {"0.40", "0.58"}) {
      SCOPED_TRACE(::testing::Message() << protocol << ", phi " << phi);
      const Config c =
          parse_config("", "test",
                       {"sample.radius=4", "sample.height=8", std::string("sample.phi=") + phi,
                        std::string("sample.protocol=\"") + protocol + "\""});
      expect_structure_is_the_brute_force_count(prepare_sample(c));
    }
  }
}

TEST(SampleStructure, AHandMadeSampleCountsItsContacts) {
  // Three beads on a line: gaps 0 (touching) and 0.05; a fourth far away.
  Sample s;
  s.particles.add(0, {0.0, 0.0, 0.0}, 1.0);
  s.particles.add(1, {1.0, 0.0, 0.0}, 1.0);
  s.particles.add(2, {2.05, 0.0, 0.0}, 1.0);
  s.particles.add(3, {9.0, 0.0, 0.0}, 1.0);
  s.bonds.push_back(Bond{0, 1, 0.0});
  s.bonds.push_back(Bond{1, 2, 0.05});
  const SampleStats st = sample_stats(s);
  EXPECT_EQ(st.bonds_in_contact, 1u);
  EXPECT_DOUBLE_EQ(st.bonds_in_contact_fraction, 0.5);
  EXPECT_DOUBLE_EQ(st.contacts_per_particle, 0.5);  // 2 x 1 contact / 4 beads
  EXPECT_DOUBLE_EQ(st.median_rest_gap, 0.025);
  EXPECT_DOUBLE_EQ(st.min_rest_gap, 0.0);
  // gap 0 in [0, 1e-4), 0.05 in [0.05, 0.06).
  const std::vector<double> edges(std::begin(SampleStats::kGapEdges),
                                  std::end(SampleStats::kGapEdges));
  for (std::size_t k = 0; k < st.rest_gap_counts.size(); ++k) {
    const bool holds = edges[k] == 0.0 || edges[k] == 0.05;
    EXPECT_EQ(st.rest_gap_counts[k], holds ? 1u : 0u) << "bin from " << edges[k];
  }
}

}  // namespace
}  // namespace cgdem

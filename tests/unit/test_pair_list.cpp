// The pair list with a skin (neighbor/pair_list.hpp): the cell list finds the
// same pairs as an O(N^2) search, bonded pairs are in the list whatever their
// gap, the bond index and the CSR index are consistent, the list does
// not depend on the number of threads, and the contact history s_c survives a
// rebuild.

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "cgdem/neighbor/pair_list.hpp"
#include "cgdem/state/bonds.hpp"
#include "cgdem/state/particles.hpp"
#include "support.hpp"

namespace cgdem {
namespace {

using PairSet = std::vector<std::pair<std::uint32_t, std::uint32_t>>;

struct Cloud {
  Particles p;
  Bonds bonds;
};

// A few hundred beads at random in a box (overlaps allowed: the list does not
// care), 1 % polydisperse, bonded to some near pairs and to some far ones
// (stretched well beyond the skin), a few bonds broken.
Cloud make_cloud(std::uint64_t seed, std::size_t n = 400, double side = 9.0) {
  Cloud c;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, side);
  std::normal_distribution<double> diam(1.0, 0.01);
  for (std::size_t i = 0; i < n; ++i) {
    c.p.add(static_cast<std::uint32_t>(i), {u(rng), u(rng), 0.7 * u(rng)}, diam(rng));
  }
  std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(n - 1));
  std::set<std::pair<std::uint32_t, std::uint32_t>> chosen;
  int far = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t j = i + 1; j < n; ++j) {
      const double gap =
          norm(c.p.position[i] - c.p.position[j]) - 0.5 * (c.p.diameter[i] + c.p.diameter[j]);
      if (gap < 0.1 && (i + j) % 2 == 0) chosen.insert({i, j});
    }
  }
  while (far < 40) {  // bonds far beyond the skin: gaps of up to several diameters
    std::uint32_t i = pick(rng), j = pick(rng);
    if (i == j) continue;
    if (i > j) std::swap(i, j);
    const double gap =
        norm(c.p.position[i] - c.p.position[j]) - 0.5 * (c.p.diameter[i] + c.p.diameter[j]);
    if (gap > 0.5 && chosen.insert({i, j}).second) ++far;
  }
  for (auto [i, j] : chosen) c.bonds.push_back(Bond{i, j, 0.05, 0.12, {}, true});
  for (std::size_t b = 0; b < c.bonds.size(); b += 7) c.bonds[b].intact = false;
  return c;
}

PairSet list_pairs(const PairList& l) {
  PairSet out;
  for (std::size_t k = 0; k < l.size(); ++k) out.emplace_back(l.first[k], l.second[k]);
  return out;
}

// An independent statement of what the list must hold (the header's contract).
PairSet expected_pairs(const Particles& p, const Bonds& bonds, const PairListOptions& o) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> s;
  auto same_layer = [&](std::uint32_t i, std::uint32_t j) {
    return o.skip_clamped_pairs && p.family[i] != Family::free && p.family[i] == p.family[j];
  };
  for (std::uint32_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      const double gap =
          norm(p.position[i] - p.position[j]) - 0.5 * (p.diameter[i] + p.diameter[j]);
      if (gap < o.skin && !same_layer(i, j)) s.insert({i, j});
    }
  }
  for (const auto& b : bonds) {
    if (b.intact && !same_layer(b.i, b.j)) s.insert({b.i, b.j});
  }
  return {s.begin(), s.end()};
}

void expect_consistent(const PairList& l, const Particles& p, const Bonds& bonds) {
  const std::size_t n = p.size();
  ASSERT_EQ(l.offset.size(), n + 1);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = l.offset[i]; k < l.offset[i + 1]; ++k) {
      EXPECT_EQ(l.first[k], i);
      if (k > l.offset[i]) {
        EXPECT_LT(l.second[k - 1], l.second[k]);  // sorted by j
      }
    }
  }
  // The bond index names the bond of that very pair, and every bonded pair has it.
  std::set<std::pair<std::uint32_t, std::uint32_t>> bonded;
  for (const auto& b : bonds) {
    if (b.intact) bonded.insert({b.i, b.j});
  }
  for (std::size_t k = 0; k < l.size(); ++k) {
    const std::int32_t b = l.bond[k];
    if (b >= 0) {
      EXPECT_EQ(bonds[b].i, l.first[k]);
      EXPECT_EQ(bonds[b].j, l.second[k]);
      EXPECT_TRUE(bonds[b].intact);
    } else {
      EXPECT_EQ(bonded.count({l.first[k], l.second[k]}), 0u) << l.first[k] << "," << l.second[k];
    }
  }
}

TEST(PairList, CellListEqualsBruteForceWithFarBonds) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Cloud c = make_cloud(seed);
    for (double skin : {0.1, 0.35}) {
      const PairListOptions opt{skin, true};
      PairList l;
      build_pair_list(l, c.p, c.bonds, bond_offsets(c.bonds, c.p.size()), opt);
      const PairSet got = list_pairs(l);
      EXPECT_EQ(got, brute_force_pairs(c.p, c.bonds, opt)) << "seed " << seed << " skin " << skin;
      EXPECT_EQ(got, expected_pairs(c.p, c.bonds, opt)) << "seed " << seed << " skin " << skin;
      expect_consistent(l, c.p, c.bonds);
      // The far bonds are there (they are the point of the test), broken ones only by proximity.
      int far_in = 0;
      for (const auto& b : c.bonds) {
        const double gap = norm(c.p.position[b.i] - c.p.position[b.j]) -
                           0.5 * (c.p.diameter[b.i] + c.p.diameter[b.j]);
        const bool in = std::binary_search(got.begin(), got.end(), std::pair{b.i, b.j});
        if (b.intact) {
          EXPECT_TRUE(in);
        } else if (gap >= skin) {
          EXPECT_FALSE(in);
        }
        if (b.intact && gap > 0.5) ++far_in;
      }
      EXPECT_GT(far_in, 25);        // 40 far bonds, one in 7 broken
      EXPECT_GT(got.size(), 500u);  // a non-trivial list
    }
  }
}

TEST(PairList, ClampedPairsOfOneLayerAreLeftOut) {
  Cloud c = make_cloud(4);
  for (std::size_t i = 0; i < c.p.size(); ++i) {
    if (c.p.position[i].z < 1.5) c.p.family[i] = Family::bottom;
  }
  const PairListOptions opt{0.1, true};
  PairList l;
  build_pair_list(l, c.p, c.bonds, bond_offsets(c.bonds, c.p.size()), opt);
  EXPECT_EQ(list_pairs(l), brute_force_pairs(c.p, c.bonds, opt));
  EXPECT_EQ(list_pairs(l), expected_pairs(c.p, c.bonds, opt));
  for (std::size_t k = 0; k < l.size(); ++k) {
    EXPECT_FALSE(c.p.family[l.first[k]] == Family::bottom &&
                 c.p.family[l.second[k]] == Family::bottom);
  }
  // Without the option every pair is in.
  const PairListOptions all{0.1, false};
  build_pair_list(l, c.p, c.bonds, bond_offsets(c.bonds, c.p.size()), all);
  EXPECT_EQ(list_pairs(l), expected_pairs(c.p, c.bonds, all));
}

TEST(PairList, PairsAcrossTheTwoClampedLayersAreKept) {
  // The header: "both particles in the same clamped layer never move relative to
  // each other" -- that is why such pairs are left out. A bottom-layer bead and a
  // top-layer bead DO move relative to each other (the bottom layer rises at v),
  // so their contact or bond must stay in the list: in a thin sample the bottom
  // layer would otherwise pass through the top one, and the force on the top
  // layer (the stress) would miss that pair. (A regression guard: pair_list.cpp
  // once left out every pair of two clamped beads, whatever their layers.)
  Particles p;
  p.add(0, {0.0, 0.0, 0.0}, 1.0);
  p.add(1, {0.0, 0.0, 1.05}, 1.0);
  p.family[0] = Family::bottom;
  p.family[1] = Family::top;
  Bonds bonds{Bond{0, 1, 0.05, 0.12, {}, true}};
  const PairListOptions opt{0.1, true};
  PairList l;
  build_pair_list(l, p, bonds, bond_offsets(bonds, p.size()), opt);
  EXPECT_EQ(list_pairs(l), (PairSet{{0, 1}}));
}

TEST(PairList, ThresholdMarksTheIntactBondsOnly) {
  // A listed pair carries its bond's Griffith threshold while the bond is
  // intact, and kNoBond otherwise (no bond, or a broken one): the pair kernel
  // reads that one array as both the flag and the threshold.
  Cloud c = make_cloud(8);
  for (std::size_t b = 2; b < c.bonds.size(); b += 5) c.bonds[b].intact = false;
  std::vector<double> threshold(c.bonds.size());
  for (std::size_t b = 0; b < c.bonds.size(); ++b) threshold[b] = 1e-3 * static_cast<double>(b + 1);
  const PairListOptions opt{0.1, true};
  PairList l;
  build_pair_list(l, c.p, c.bonds, bond_offsets(c.bonds, c.p.size()), opt, threshold);
  int bonded = 0, unbonded = 0;
  for (std::size_t k = 0; k < l.size(); ++k) {
    if (l.bond[k] >= 0) {
      const auto b = static_cast<std::size_t>(l.bond[k]);
      ASSERT_TRUE(c.bonds[b].intact) << k;  // only intact bonds are listed as bonds
      EXPECT_EQ(l.threshold[k], threshold[b]) << k;
      EXPECT_TRUE(l.bonded(k));
      ++bonded;
    } else {
      EXPECT_EQ(l.threshold[k], kNoBond) << k;
      EXPECT_FALSE(l.bonded(k));
      ++unbonded;
    }
  }
  EXPECT_GT(bonded, 50);
  EXPECT_GT(unbonded, 50);
  // Without thresholds, an intact bond is listed with threshold 0 (still bonded).
  build_pair_list(l, c.p, c.bonds, bond_offsets(c.bonds, c.p.size()), opt);
  for (std::size_t k = 0; k < l.size(); ++k) {
    EXPECT_EQ(l.threshold[k], l.bond[k] >= 0 ? 0.0 : kNoBond) << k;
  }
}

TEST(PairList, SameListForOneAndTwoThreads) {
  const Cloud c = make_cloud(5);
  const PairListOptions opt{0.1, true};
  const int saved = omp_get_max_threads();
  PairList l1, l2;
  omp_set_num_threads(1);
  build_pair_list(l1, c.p, c.bonds, bond_offsets(c.bonds, c.p.size()), opt);
  omp_set_num_threads(2);
  build_pair_list(l2, c.p, c.bonds, bond_offsets(c.bonds, c.p.size()), opt);
  omp_set_num_threads(saved);
  EXPECT_EQ(l1.first, l2.first);
  EXPECT_EQ(l1.second, l2.second);
  EXPECT_EQ(l1.bond, l2.bond);
  EXPECT_EQ(l1.contact_distance, l2.contact_distance);
  EXPECT_EQ(l1.rest_gap, l2.rest_gap);
}

TEST(PairList, ContactHistorySurvivesARebuild) {
  Cloud c = make_cloud(6);
  const PairListOptions opt{0.1, true};
  const auto off = bond_offsets(c.bonds, c.p.size());
  PairList l;
  build_pair_list(l, c.p, c.bonds, off, opt);
  EXPECT_EQ(l.builds, 1u);
  // Tag each pair's history with its identity.
  std::vector<std::pair<std::pair<std::uint32_t, std::uint32_t>, Vec3>> tagged;
  for (std::size_t k = 0; k < l.size(); ++k) {
    l.set_s_c(k, {1.0 * l.first[k], 1e-3 * l.second[k], 0.5});
    tagged.push_back({{l.first[k], l.second[k]}, l.s_c(k)});
  }
  // Move every bead by up to 0.3 (some pairs leave the list, others join), and
  // break a few bonds, then rebuild.
  std::mt19937_64 rng(60);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (auto& r : c.p.position) r += Vec3{u(rng), u(rng), u(rng)};
  for (std::size_t b = 3; b < c.bonds.size(); b += 11) c.bonds[b].intact = false;
  EXPECT_GT(max_displacement2(l, c.p), 0.05 * 0.05);  // a rebuild would be due
  build_pair_list(l, c.p, c.bonds, off, opt);
  EXPECT_EQ(l.builds, 2u);
  EXPECT_EQ(list_pairs(l), expected_pairs(c.p, c.bonds, opt));
  EXPECT_EQ(max_displacement2(l, c.p), 0.0);  // the reference is the new positions
  int kept = 0, fresh = 0;
  for (std::size_t k = 0; k < l.size(); ++k) {
    const auto key = std::pair{l.first[k], l.second[k]};
    const auto it = std::lower_bound(tagged.begin(), tagged.end(), key,
                                     [](const auto& a, const auto& b) { return a.first < b; });
    if (it != tagged.end() && it->first == key) {
      EXPECT_EQ(l.s_c(k), it->second)
          << key.first << "," << key.second;  // carried over bit for bit
      ++kept;
    } else {
      EXPECT_EQ(l.s_c(k), Vec3{});  // a new pair starts without history
      ++fresh;
    }
  }
  EXPECT_GT(kept, 100);
  EXPECT_GT(fresh, 10);
}

}  // namespace
}  // namespace cgdem

namespace cgdem {
namespace {

/// The pairs of a list as (i, j) with i < j.
std::set<std::pair<std::uint32_t, std::uint32_t>> pair_set(const PairList& l) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> s;
  for (std::size_t k = 0; k < l.size(); ++k) {
    s.insert({std::min(l.first[k], l.second[k]), std::max(l.first[k], l.second[k])});
  }
  return s;
}

TEST(PairListFar, FarBeadsNeitherBlowTheGridUpNorLosePairs) {
  // Beads at 1e10 D (an outlier of an imported packing, a bead that left
  // the sample) with and without a domain: the grid stays small (coarser
  // cells, or boundary cells) and the close pairs, even two far beads
  // touching each other, are all found.
  Particles p;
  p.add(0, {0.0, 0.0, 0.0}, 1.0);
  p.add(1, {1.05, 0.0, 0.0}, 1.0);
  p.add(2, {0.0, 1.05, 0.0}, 1.0);
  p.add(3, {1e10, 0.0, 0.0}, 1.0);
  p.add(4, {1e10 + 1.0, 0.0, 0.0}, 1.0);
  p.add(5, {5.0, 5.0, 5.0}, 1.0);
  const Bonds none;
  const std::set<std::pair<std::uint32_t, std::uint32_t>> expected = {
      {0, 1}, {0, 2}, {3, 4}};  // (1, 2) are 1.48 apart: beyond 1 + skin
  for (const bool with_domain : {false, true}) {
    PairListOptions opt;
    opt.skip_clamped_pairs = false;
    if (with_domain) {
      opt.domain_lo = {-10.0, -10.0, -10.0};
      opt.domain_hi = {10.0, 10.0, 10.0};
    }
    PairList l;
    build_pair_list(l, p, none, bond_offsets(none, p.size()), opt);
    EXPECT_EQ(pair_set(l), expected) << "with domain: " << with_domain;
  }
}

}  // namespace
}  // namespace cgdem

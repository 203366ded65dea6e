// Consistency of the engine: 1 thread vs 2 threads (and any split of the work
// over any number of threads), and a run interrupted and
// resumed from its checkpoint vs an uninterrupted run, must give the same
// series.csv and breaks.csv byte for byte (ARCHITECTURE.md: every sum has a
// fixed order). Also: the same seed gives the same sample files.

#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>

#include "cgdem/io/sample_io.hpp"
#include "cgdem/sim/simulation.hpp"
#include "small_run.hpp"

namespace cgdem {
namespace {

TEST(Consistency, OneAndTwoThreadsAreBitIdentical) {
  const Sample sample = prepare_sample(test::small_config());
  RunOptions a, b;
  a.dir = test::scratch("threads1");
  b.dir = test::scratch("threads2");
  const RunSummary sa = run_compression(test::small_config({"run.threads=1"}), sample, a);
  const RunSummary sb = run_compression(test::small_config({"run.threads=2"}), sample, b);
  EXPECT_EQ(sa.threads, 1);
  EXPECT_EQ(sb.threads, 2);
  ASSERT_EQ(sa.status, "completed");
  EXPECT_GT(sa.broken_bonds, 0u);  // the comparison covers breaking, not only elasticity
  // series.csv differs only in the comment line with run.threads; compare the data.
  EXPECT_EQ(test::data_lines(a.dir / "series.csv"), test::data_lines(b.dir / "series.csv"));
  EXPECT_EQ(test::data_lines(a.dir / "breaks.csv"), test::data_lines(b.dir / "breaks.csv"));
  EXPECT_EQ(read_file(a.dir / "snapshots" / "snap_0001.npy"),
            read_file(b.dir / "snapshots" / "snap_0001.npy"));
  omp_set_num_threads(2);
}

// The state after `steps` steps of the small sample on `threads` threads with
// the work split `shares` (empty: balanced by the threads' measured speeds).
struct EngineState {
  std::vector<Vec3> x, v, w, f;
  Bonds bonds;
  std::size_t intact = 0;
};
EngineState run_steps(int threads, const std::vector<double>& shares, int steps) {
  omp_set_num_threads(threads);
  const Config config = test::small_config({"loading.velocity=2e-3"});  // breaks early
  Simulation sim(prepare_sample(config), config);
  if (!shares.empty()) sim.set_thread_shares(shares);
  for (int k = 0; k < steps; ++k) sim.step();
  omp_set_num_threads(2);
  const Particles& p = sim.particles();
  return {p.position, p.velocity, p.omega, p.force, sim.bonds(), sim.intact_bonds()};
}

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

TEST(Consistency, AnySplitOfTheWorkGivesTheSameBits) {
  // The threads own ranges of particles; a pair across two ranges is advanced
  // by one thread and mirrored by the other. However the work is split, and
  // whether it is rebalanced while running, the state is the same to the bit.
  constexpr int kSteps = 6000;
  const EngineState one = run_steps(1, {}, kSteps);
  ASSERT_LT(one.intact, one.bonds.size());  // bonds broke: the comparison covers breaking
  const std::vector<std::pair<int, std::vector<double>>> cases = {
      {2, {}}, {2, {0.9, 0.1}}, {2, {0.15, 0.85}}, {3, {0.5, 0.3, 0.2}}, {4, {}}};
  for (const auto& [threads, shares] : cases) {
    SCOPED_TRACE(::testing::Message() << threads << " threads, " << shares.size() << " shares");
    const EngineState other = run_steps(threads, shares, kSteps);
    EXPECT_TRUE(same_bits(one.x, other.x));
    EXPECT_TRUE(same_bits(one.v, other.v));
    EXPECT_TRUE(same_bits(one.w, other.w));
    EXPECT_TRUE(same_bits(one.f, other.f));
    ASSERT_EQ(one.bonds.size(), other.bonds.size());
    EXPECT_EQ(one.intact, other.intact);
    for (std::size_t b = 0; b < one.bonds.size(); ++b) {
      ASSERT_EQ(one.bonds[b].intact, other.bonds[b].intact) << b;
      ASSERT_EQ(std::memcmp(&one.bonds[b].s_b, &other.bonds[b].s_b, sizeof(Vec3)), 0) << b;
    }
  }
}

TEST(Consistency, ResumeEqualsUninterrupted) {
  const Config config = test::small_config();
  const Sample sample = prepare_sample(config);
  RunOptions whole, parts;
  whole.dir = test::scratch("whole");
  parts.dir = test::scratch("parts");
  const RunSummary s_whole = run_compression(config, sample, whole);
  ASSERT_EQ(s_whole.status, "completed");
  // Interrupt twice at awkward places (not on a row or checkpoint step), then finish.
  parts.stop_after_steps = 7919;
  RunSummary s = run_compression(config, sample, parts);
  ASSERT_EQ(s.status, "interrupted");
  s = resume_compression(parts);
  ASSERT_EQ(s.status, "interrupted");
  parts.stop_after_steps = 0;
  s = resume_compression(parts);
  ASSERT_EQ(s.status, "completed");
  EXPECT_EQ(read_file(whole.dir / "series.csv"), read_file(parts.dir / "series.csv"));
  EXPECT_EQ(read_file(whole.dir / "breaks.csv"), read_file(parts.dir / "breaks.csv"));
  EXPECT_EQ(read_file(whole.dir / "snapshots" / "snap_0001.npy"),
            read_file(parts.dir / "snapshots" / "snap_0001.npy"));
  EXPECT_EQ(s.broken_bonds, s_whole.broken_bonds);
  EXPECT_EQ(s.peak_stress, s_whole.peak_stress);
}

TEST(Consistency, SameSeedSameSampleFiles) {
  const Config config = test::small_config();
  const auto a = test::scratch("sample_a");
  const auto b = test::scratch("sample_b");
  write_sample(a, prepare_sample(config), config);
  write_sample(b, prepare_sample(config), config);
  EXPECT_EQ(read_file(a / "particles.csv"), read_file(b / "particles.csv"));
  EXPECT_EQ(read_file(a / "bonds.csv"), read_file(b / "bonds.csv"));
}

}  // namespace
}  // namespace cgdem

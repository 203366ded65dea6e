// The block kernel of the engine (sim/pair_kernel.hpp) against the reference
// law PairInteraction::evaluate: the same forces, levers, histories, flags and
// breaks, bit for bit, over random pairs that cover every branch of the law
// (apart and bonded, apart and far, touching with and without a bond, sliding
// at the Coulomb cap, bonds that break, springs at zero, pairs skipped), in
// blocks of every length from 1 to a full block (vector body and remainder),
// for the default law and with friction, tangential stiffness or damping at zero.

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "cgdem/law/pair_interaction.hpp"
#include "cgdem/sim/pair_kernel.hpp"

namespace cgdem {
namespace {

std::uint64_t bits(double x) {
  return std::bit_cast<std::uint64_t>(x);
}

::testing::AssertionResult same_bits(const Vec3& a, const Vec3& b) {
  if (bits(a.x) == bits(b.x) && bits(a.y) == bits(b.y) && bits(a.z) == bits(b.z)) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "(" << a.x << ", " << a.y << ", " << a.z << ") vs ("
                                       << b.x << ", " << b.y << ", " << b.z << ")";
}

PairInteraction law(bool shear_in_contact) {
  PairInteraction p;
  p.contact = ContactLaw{1.0, 0.0564236, 0.5, 0.5};
  p.bond = BondLaw{0.1, 0.00555556, 0.5};
  p.dt = 0.0444;
  p.bond_shear_in_contact = shear_in_contact;
  return p;
}

// A random set of particles and listed pairs, with every per-pair state the
// kernel reads or writes.
struct Rig : PairSubset {  // the pair columns, threshold kNoBond where unbonded
  std::vector<Vec3> x, v, w;
  std::vector<double> d;
  std::vector<Vec3> spin;  // (D/2) w, as the engine keeps it
  std::vector<Vec3> s_c;   // reference side (sc_x, sc_y, sc_z: kernel side, equal on input)

  explicit Rig(std::uint32_t seed, std::size_t n_pairs) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto vec = [&](double s) { return Vec3{s * u(rng), s * u(rng), s * u(rng)}; };
    for (std::size_t k = 0; k < n_pairs; ++k) {
      const auto i = static_cast<std::uint32_t>(x.size());
      const double di = 1.0 + 0.1 * u(rng);
      const double dj = 1.0 + 0.1 * u(rng);
      const Vec3 xi = vec(20.0);
      const Vec3 dir = vec(1.0);
      const double len = std::sqrt(norm2(dir));
      // Gaps from overlapping (-0.06) to beyond the bond's reach (+0.15);
      // one pair in eight exactly at contact (gap = 0 up to rounding).
      const double gap = (k % 8 == 3) ? 0.0 : 0.105 * u(rng) + 0.045;
      const Vec3 xj = xi - (0.5 * (di + dj) + gap) * (dir * (1.0 / len));
      x.push_back(xi);
      x.push_back(xj);
      d.push_back(di);
      d.push_back(dj);
      for (int c = 0; c < 2; ++c) {
        v.push_back(vec(k % 5 == 0 ? 0.5 : 0.01));  // some pairs fast enough to slide
        w.push_back(vec(0.02));
      }
      first.push_back(i);
      second.push_back(i + 1);
      contact_distance.push_back(0.5 * (di + dj));
      spin.push_back((0.5 * di) * w[i]);
      spin.push_back((0.5 * dj) * w[i + 1]);
      const bool bonded = k % 3 != 0;
      rest_gap.push_back(bonded ? 0.04 * (1.0 + u(rng)) : 0.0);
      // Thresholds from "breaks at once" to "never", through the pair's own state.
      threshold.push_back(bonded ? std::abs(0.003 * u(rng)) : kNoBond);
      const bool zero_sb = k % 7 == 1;
      const Vec3 sb = zero_sb ? Vec3{} : vec(0.05);
      sb_x.push_back(sb.x);
      sb_y.push_back(sb.y);
      sb_z.push_back(sb.z);
      s_c.push_back(k % 4 == 0 ? Vec3{} : vec(0.05));
      sc_x.push_back(s_c.back().x);
      sc_y.push_back(s_c.back().y);
      sc_z.push_back(s_c.back().z);
    }
  }

  PairKernelData data() { return PairSubset::data(x.data(), v.data(), spin.data()); }
};

// The reference result of pair k of `rig`, advancing the rig's state as the engine did.
PairResult reference(const PairInteraction& p, Rig& rig, std::size_t k) {
  const std::uint32_t i = rig.first[k];
  const std::uint32_t j = rig.second[k];
  const PairKinematics kin{rig.x[i], rig.x[j], rig.v[i], rig.v[j],
                           rig.w[i], rig.w[j], rig.d[i], rig.d[j]};
  if (rig.threshold[k] < 0.0) return p.evaluate(kin, rig.s_c[k], nullptr);
  BondState b{rig.rest_gap[k], rig.threshold[k], {rig.sb_x[k], rig.sb_y[k], rig.sb_z[k]}, true};
  const PairResult r = p.evaluate(kin, rig.s_c[k], &b);
  rig.sb_x[k] = b.s_b.x;
  rig.sb_y[k] = b.s_b.y;
  rig.sb_z[k] = b.s_b.z;
  if (!b.intact) rig.threshold[k] = kNoBond;
  return r;
}

// The law's parameters, including those that switch a term off (no
// friction, no tangential springs, no damping): each takes other paths
// through the Coulomb cap and the slip rule.
struct LawCase {
  const char* name;
  bool shear_in_contact;
  double mu_scale, kt_scale, zeta_scale;
};

PairInteraction law(const LawCase& c) {
  PairInteraction p = law(c.shear_in_contact);
  p.contact.mu *= c.mu_scale;
  p.contact.k_t *= c.kt_scale;
  p.bond.k_t *= c.kt_scale;
  p.contact.zeta *= c.zeta_scale;
  p.bond.zeta *= c.zeta_scale;
  return p;
}

class KernelVsReference : public ::testing::TestWithParam<LawCase> {};

TEST_P(KernelVsReference, SameBitsForEveryPairAndBlockLength) {
  const PairInteraction p = law(GetParam());
  std::size_t touching = 0, broke = 0, slid = 0;
  for (std::size_t m = 1; m <= PairBlock::kSize; ++m) {
    for (std::uint32_t seed = 1; seed <= 4; ++seed) {
      Rig ref(seed * 1000 + static_cast<std::uint32_t>(m), m);
      Rig ker = ref;
      PairBlock blk;
      evaluate_block(p, ker.data(), 0, m, 0xffffffffU, blk);
      for (std::size_t k = 0; k < m; ++k) {
        const Vec3 s_c_before = ref.s_c[k];
        const PairResult r = reference(p, ref, k);
        SCOPED_TRACE(::testing::Message() << "block " << m << " seed " << seed << " pair " << k);
        EXPECT_TRUE(same_bits(r.force, {blk.fx[k], blk.fy[k], blk.fz[k]}));
        EXPECT_TRUE(same_bits(r.lever, {blk.lx[k], blk.ly[k], blk.lz[k]}));
        EXPECT_EQ(r.touching, blk.touch[k] != 0.0);
        EXPECT_EQ(r.broke, blk.broke[k] != 0.0);
        EXPECT_TRUE(same_bits(ref.s_c[k], {ker.sc_x[k], ker.sc_y[k], ker.sc_z[k]}));
        EXPECT_TRUE(same_bits({ref.sb_x[k], ref.sb_y[k], ref.sb_z[k]},
                              {ker.sb_x[k], ker.sb_y[k], ker.sb_z[k]}));
        EXPECT_EQ(ref.threshold[k], ker.threshold[k]);
        touching += r.touching ? 1 : 0;
        broke += r.broke ? 1 : 0;
        // A slip: the spring came out shorter than its trial length.
        if (r.touching && norm2(ref.s_c[k]) + 1e-18 < norm2(s_c_before)) ++slid;
      }
    }
  }
  // The rig exercised each branch many times (not a vacuous comparison).
  EXPECT_GT(touching, 500U);
  EXPECT_GT(broke, 500U);
  EXPECT_GT(slid, 50U);
}

INSTANTIATE_TEST_SUITE_P(
    Laws, KernelVsReference,
    ::testing::Values(LawCase{"default", true, 1.0, 1.0, 1.0},
                      LawCase{"no_bond_shear_in_contact", false, 1.0, 1.0, 1.0},
                      LawCase{"mu0", true, 0.0, 1.0, 1.0}, LawCase{"kt0", true, 1.0, 0.0, 1.0},
                      LawCase{"zeta0", true, 1.0, 1.0, 0.0},
                      LawCase{"zeta0_no_bond_shear", false, 1.0, 1.0, 0.0}),
    [](const auto& law_case) { return std::string(law_case.param.name); });

TEST(PairKernel, SkipsPairsAtOrAboveTheLimit) {
  const PairInteraction p = law(true);
  Rig rig(7, PairBlock::kSize);
  const Rig before = rig;
  PairBlock blk;
  // Pairs k use particles 2k, 2k + 1: a limit of 40 keeps pairs 0..19.
  evaluate_block(p, rig.data(), 0, PairBlock::kSize, 40, blk);
  Rig ref = before;
  for (std::size_t k = 0; k < PairBlock::kSize; ++k) {
    if (k < 20) {
      const PairResult r = reference(p, ref, k);
      EXPECT_TRUE(same_bits(r.force, {blk.fx[k], blk.fy[k], blk.fz[k]})) << k;
      EXPECT_TRUE(same_bits(ref.s_c[k], {rig.sc_x[k], rig.sc_y[k], rig.sc_z[k]})) << k;
    } else {
      EXPECT_EQ(blk.touch[k], 0.0) << k;
      EXPECT_EQ(blk.broke[k], 0.0) << k;
      EXPECT_TRUE(same_bits(before.s_c[k], {rig.sc_x[k], rig.sc_y[k], rig.sc_z[k]})) << k;
      EXPECT_TRUE(same_bits({before.sb_x[k], before.sb_y[k], before.sb_z[k]},
                            {rig.sb_x[k], rig.sb_y[k], rig.sb_z[k]}))
          << k;
      EXPECT_EQ(before.threshold[k], rig.threshold[k]) << k;
    }
  }
}

TEST(PairKernel, BlockOffsetIsHonoured) {
  // Evaluating pairs [k0, k0 + m) of a longer list equals evaluating them alone.
  const PairInteraction p = law(true);
  Rig whole(11, 3 * PairBlock::kSize);
  Rig ref = whole;
  PairBlock blk;
  const std::size_t k0 = PairBlock::kSize + 5;
  evaluate_block(p, whole.data(), k0, 17, 0xffffffffU, blk);
  for (std::size_t q = 0; q < 17; ++q) {
    const PairResult r = reference(p, ref, k0 + q);
    EXPECT_TRUE(same_bits(r.force, {blk.fx[q], blk.fy[q], blk.fz[q]})) << q;
    EXPECT_TRUE(same_bits(r.lever, {blk.lx[q], blk.ly[q], blk.lz[q]})) << q;
  }
  for (std::size_t k : {k0 - 1, k0 + 17}) {  // neighbours untouched
    EXPECT_TRUE(same_bits(ref.s_c[k], {whole.sc_x[k], whole.sc_y[k], whole.sc_z[k]})) << k;
  }
}

TEST(PairKernel, FlagsLeftInTheBlockPastItsLengthAreIgnored) {
  // The engine reuses one PairBlock: a short block follows full ones, whose
  // flags stay in the lanes past its length. Here every lane says "at the
  // Coulomb cap" before a block of 13 pairs is evaluated.
  const PairInteraction p = law(true);
  Rig whole(13, 2 * PairBlock::kSize);
  Rig ref = whole;
  const Rig before = whole;
  PairBlock blk;
  std::fill(std::begin(blk.slip), std::end(blk.slip), 1.0);
  constexpr std::size_t kShort = 13;
  evaluate_block(p, whole.data(), 0, kShort, 0xffffffffU, blk);
  for (std::size_t k = 0; k < kShort; ++k) {
    const PairResult r = reference(p, ref, k);
    EXPECT_TRUE(same_bits(r.force, {blk.fx[k], blk.fy[k], blk.fz[k]})) << k;
    EXPECT_TRUE(same_bits(ref.s_c[k], {whole.sc_x[k], whole.sc_y[k], whole.sc_z[k]})) << k;
  }
  for (std::size_t k = kShort; k < before.first.size(); ++k) {  // pairs past the block untouched
    EXPECT_TRUE(same_bits(before.s_c[k], {whole.sc_x[k], whole.sc_y[k], whole.sc_z[k]})) << k;
  }
}

}  // namespace
}  // namespace cgdem

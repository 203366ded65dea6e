// docs/model.md section 8: a simple cubic lattice of bonded beads (spacing a, no
// contacts) compressed uniaxially has Young's modulus k_n^bond / a, with zero
// lateral contraction, through the real Simulation and its loading.
//
// Realisation: an n_x x n_y x n_z block of beads (D = 1) at spacing a = 1.05
// (rest gap 0.05), bonded to its 6 nearest neighbours only (the next-nearest gap,
// a sqrt2 - 1 = 0.48, is beyond the 0.1 cutoff). The bottom layer (z = 0) and the
// top layer (z = (n_z - 1) a) are the clamped layers (clamp_depth = a / 2); the
// bottom one rises at v. Each column is then a chain of n_z - 1 springs between
// the two clamped beads, so:
// - the sample height H is set to (n_z - 1) a, the distance over which the
//   displacement is actually applied: the Simulation's strain (bottom
//   displacement / H) is then exactly each bond's compression / a;
// - the cylinder radius R is set so that pi R^2 = (n_x a)(n_y a), the
//   cross-section the n_x n_y columns stand for: the Simulation's stress (force
//   on the top layer / pi R^2) is then the column force / a^2.
// Hence sigma = n_x n_y k dl / (n_x n_y a^2) and eps = dl / a: E = k / a.

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "cgdem/io/config.hpp"
#include "cgdem/law/griffith.hpp"
#include "cgdem/sim/simulation.hpp"
#include "rig.hpp"
#include "support.hpp"

namespace cgdem {
namespace {

using test::near;
using test::OneThread;

/// An n_x x n_y x n_z simple cubic block of beads (D = 1) at spacing a, its
/// bottom layer at height z0, bonded to its 6 nearest neighbours only (the
/// next-nearest gap, a sqrt2 - 1, is beyond the cutoff), bonds sorted by (i, j).
struct Lattice {
  int nx, ny, nz;
  double a;
  [[nodiscard]] std::uint32_t index(int x, int y, int z) const {
    return static_cast<std::uint32_t>((z * ny + y) * nx + x);
  }
  void fill(Sample& s, double z0, const Config& cfg) const {
    for (int z = 0; z < nz; ++z) {
      for (int y = 0; y < ny; ++y) {
        for (int x = 0; x < nx; ++x)
          s.particles.add(index(x, y, z), {x * a, y * a, z0 + z * a}, 1.0);
      }
    }
    for (int z = 0; z < nz; ++z) {
      for (int y = 0; y < ny; ++y) {
        for (int x = 0; x < nx; ++x) {
          const std::uint32_t i = index(x, y, z);
          std::vector<std::uint32_t> js;
          if (x + 1 < nx) js.push_back(index(x + 1, y, z));
          if (y + 1 < ny) js.push_back(index(x, y + 1, z));
          if (z + 1 < nz) js.push_back(index(x, y, z + 1));
          for (std::uint32_t j : js) {
            const auto& p = s.particles;
            const double gap = norm(p.position[i] - p.position[j]) - 1.0;
            s.bonds.push_back(
                Bond{i, j, gap,
                     bond_length(gap, 1.0, 1.0, cfg.material.bond_diameter, cfg.bond.cap_height)});
          }
        }
      }
    }
    std::sort(s.bonds.begin(), s.bonds.end(),
              [](const Bond& l, const Bond& r) { return l.i != r.i ? l.i < r.i : l.j < r.j; });
  }
};

TEST(CubicLattice, YoungsModulusIsBondStiffnessOverSpacing) {
  const OneThread one;
  const int nx = 3, ny = 3, nz = 5;
  const double a = 1.05;
  Config cfg = default_config();
  cfg.loading.clamp_depth = 0.5 * a;
  cfg.loading.velocity = 1e-5;  // slow: quasi-static (see the tolerance below)
  Sample s;
  s.cylinder.height = (nz - 1) * a;
  s.cylinder.radius = a * std::sqrt(nx * ny / std::numbers::pi);
  const Lattice lattice{nx, ny, nz, a};
  lattice.fill(s, 0.0, cfg);
  const auto index = [&](int x, int y, int z) { return lattice.index(x, y, z); };
  Simulation sim(s, cfg);
  const auto& p = sim.particles();
  // The Simulation orders particles spatially: map the ids back.
  std::vector<std::size_t> at(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) at[p.id[k]] = k;
  int bottom = 0, top = 0;
  for (Family f : p.family) {
    bottom += f == Family::bottom;
    top += f == Family::top;
  }
  ASSERT_EQ(bottom, nx * ny);
  ASSERT_EQ(top, nx * ny);

  // Compress to strain 0.004: bond compression 0.0042, far from contact (0.05)
  // and from the Griffith closure (0.069 at delta_0 = 0.05).
  const double final_strain = 0.004;
  std::vector<double> eps, sig;
  while (sim.strain() < final_strain) {
    sim.step();
    if (sim.step_count() % 50 == 0) {
      eps.push_back(sim.strain());
      sig.push_back(sim.stress());
      ASSERT_EQ(sim.observe().contacts, 0u);
    }
  }
  EXPECT_TRUE(sim.take_breaks().empty());
  // Least-squares slope through the origin (stress is 0 at zero strain).
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t k = 0; k < eps.size(); ++k) {
    sxy += eps[k] * sig[k];
    sxx += eps[k] * eps[k];
  }
  const double E = sxy / sxx;
  const double expected = cfg.material.bond_normal_stiffness / a;
  // The free beads start at rest while the bottom layer starts at v: each column
  // oscillates about the quasi-static state with a displacement amplitude ~ v /
  // omega_1 (omega_1 = 2 sqrt(k/m) sin(pi / 8) = 0.24 for 4 springs in series),
  // i.e. ~4e-5, undamped (no normal dashpot on bonds). Against the final bond
  // compression of 4.2e-3 that is a ~1 % ripple on the stress (0.5 % measured),
  // which the fit over ~20 periods averages to a few 1e-4: 1e-3. That still tells
  // k/a from, e.g., k/(a - 1) or k/(n_z a).
  EXPECT_TRUE(near(E, expected, 1e-3));
  // The stress at the end, directly (the ripple unaveraged: 2 %).
  EXPECT_TRUE(near(sig.back(), expected * eps.back(), 2e-2));
  // Zero lateral contraction: no free bead moved sideways (the columns are
  // independent chains; only rounding, ~1e-15 of the coordinates).
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_TRUE(near(p.position[i].x, p.position0[i].x, 0.0, 1e-12)) << i;
    EXPECT_TRUE(near(p.position[i].y, p.position0[i].y, 0.0, 1e-12)) << i;
  }
  // And every column is compressed uniformly: the middle bead of each column sits
  // halfway (to the ripple, ~v / omega_1 = 4e-5).
  const double lift = cfg.loading.velocity * sim.time();
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      const std::size_t m = at[index(x, y, nz / 2)];
      EXPECT_TRUE(near(p.position[m].z - p.position0[m].z, 0.5 * lift, 0.0, 1e-4)) << x << "," << y;
    }
  }
  // The clamped layers are where the loading puts them at this step's time,
  // t = n dt, to round-off (~1e-15 of the coordinates; one step of the loading
  // is v dt = 4e-6): bottom at z0 + v t, top at z0.
  EXPECT_EQ(sim.time(), static_cast<double>(sim.step_count()) * sim.dt());
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.family[i] == Family::bottom) {
      EXPECT_TRUE(near(p.position[i].z, p.position0[i].z + lift, 0.0, 1e-12)) << i;
    } else if (p.family[i] == Family::top) {
      EXPECT_EQ(p.position[i].z, p.position0[i].z) << i;
    }
  }
}

// The other reading of the publication's clamps (`loading.ends = "guided"`):
// the same lattice between platens, its end layers free to move vertically
// but not sideways, unturned. Each column is then a chain of the bottom
// platen's glass contact, n_z - 1 bonds and the top platen's contact, in
// series: compliance 2 / k_n^glass + (n_z - 1) / k_n^bond, over the height
// H = (n_z - 1) a + D between the platens, so E = (H / a^2) / compliance.
TEST(CubicLattice, GuidedEndsAddThePlatenContactsInSeries) {
  const OneThread one;
  const int nx = 3, ny = 3, nz = 5;
  const double a = 1.05;
  Config cfg = default_config();
  cfg.loading.ends = EndRule::guided;
  cfg.loading.clamp_depth = 0.5 + 0.5 * a;  // the bead layer touching each face
  cfg.loading.velocity = 1e-5;
  Sample s;
  s.cylinder.height = (nz - 1) * a + 1.0;
  s.cylinder.radius = a * std::sqrt(nx * ny / std::numbers::pi);
  Lattice{nx, ny, nz, a}.fill(s, 0.5, cfg);  // the end layers touch the faces z = 0 and z = H
  Simulation sim(s, cfg);
  const auto& p = sim.particles();
  int guided = 0;
  for (Family f : p.family) guided += f == Family::guided;
  ASSERT_EQ(guided, 2 * nx * ny);

  const double final_strain = 0.004;
  std::vector<double> eps, sig;
  while (sim.strain() < final_strain) {
    sim.step();
    if (sim.step_count() % 50 == 0) {
      eps.push_back(sim.strain());
      sig.push_back(sim.stress());
    }
  }
  EXPECT_TRUE(sim.take_breaks().empty());
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t k = 0; k < eps.size(); ++k) {
    sxy += eps[k] * sig[k];
    sxx += eps[k] * eps[k];
  }
  const double E = sxy / sxx;
  const double compliance =
      2.0 / cfg.material.glass_normal_stiffness + (nz - 1) / cfg.material.bond_normal_stiffness;
  const double expected = s.cylinder.height / (a * a) / compliance;
  // As for the clamped lattice: a ripple of ~v / omega_1 on the column, averaged by the fit.
  EXPECT_TRUE(near(E, expected, 1e-3)) << E << " vs " << expected;
  // The guided beads moved only vertically and never turned; the bottom
  // ones rose with their platen, less its contact's compression.
  const double lift = cfg.loading.velocity * sim.time();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.family[i] != Family::guided) continue;
    EXPECT_EQ(p.position[i].x, p.position0[i].x) << i;
    EXPECT_EQ(p.position[i].y, p.position0[i].y) << i;
    EXPECT_EQ(norm(p.omega[i]), 0.0) << i;
    if (p.position0[i].z < 1.0) {
      EXPECT_GT(p.position[i].z - p.position0[i].z, 0.9 * lift) << i;
      EXPECT_LT(p.position[i].z - p.position0[i].z, lift) << i;
    }
  }
}

}  // namespace
}  // namespace cgdem

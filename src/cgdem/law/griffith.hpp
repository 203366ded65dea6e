#pragma once
/// \file griffith.hpp
/// Bond geometry and the Griffith breaking rule of docs/model.md section 4.

#include <cmath>
#include <numbers>

#include "cgdem/core/params.hpp"
#include "cgdem/core/vec3.hpp"

namespace cgdem {

/// Height of the spherical cap of a bead of diameter `D` under a bond footprint
/// of diameter `d`: w = D/2 - sqrt(D^2/4 - d^2/4).
[[nodiscard]] inline double cap_height(double D, double d) noexcept {
  return 0.5 * D - std::sqrt(0.25 * D * D - 0.25 * d * d);
}

/// Pillar length l_ij = 2 w + delta_0 (docs/model.md section 4); w from the mean
/// diameter (D = 1, the Decision) or from the pair's mean diameter.
[[nodiscard]] inline double bond_length(double rest_gap, double d_i, double d_j,
                                        double bond_diameter, CapHeightRule rule) noexcept {
  const double D = rule == CapHeightRule::mean_diameter ? 1.0 : 0.5 * (d_i + d_j);
  return 2.0 * cap_height(D, bond_diameter) + rest_gap;
}

/// The Griffith criterion for one bond:
///   (delta_n - delta_0)^2 + |s_b|^2 / 12 >= 2 G l / E_p.
/// The threshold 2 G l / E_p is precomputed per bond (`threshold`).
struct Griffith {
  double surface_energy;         ///< G
  double bond_diameter;          ///< d
  double bond_normal_stiffness;  ///< k_n^bond (for the from-stiffness rule)
  BondModulusRule rule;
  double modulus;  ///< E_p when rule == material

  /// E_p of a bond of length l.
  [[nodiscard]] double young_modulus(double l) const noexcept {
    const double area = std::numbers::pi * bond_diameter * bond_diameter / 4.0;
    return rule == BondModulusRule::material ? modulus : bond_normal_stiffness * l / area;
  }

  /// 2 G l / E_p: the critical value of (dr^2 + |s_b|^2/12) for a bond of length l.
  [[nodiscard]] double threshold(double l) const noexcept {
    return 2.0 * surface_energy * l / young_modulus(l);
  }

  /// Elastic energies of a bond at stretch dr and tangential displacement s_b:
  /// normal (1/2) V E_p (dr/l)^2, tangential (1/2) V E_g (|s_b|/(2l))^2, E_g = E_p/3.
  struct Energy {
    double normal;
    double tangential;
  };
  [[nodiscard]] Energy energy(double l, double dr, double s_b2) const noexcept {
    const double area = std::numbers::pi * bond_diameter * bond_diameter / 4.0;
    const double V = area * l;
    const double E = young_modulus(l);
    return {0.5 * V * E * dr * dr / (l * l), 0.5 * V * (E / 3.0) * s_b2 / (4.0 * l * l)};
  }

  /// True when the bond breaks: dr^2 + |s_b|^2 / 12 >= threshold.
  [[nodiscard]] static bool breaks(double dr, double s_b2, double threshold) noexcept {
    constexpr double kTwelfth = 1.0 / 12.0;  // a multiply, not a division, in the hot loop
    return dr * dr + s_b2 * kTwelfth >= threshold;
  }
};

}  // namespace cgdem

#pragma once
/// \file bond_law.hpp
/// The bond springs of a polymer bridge (docs/model.md section 3): a normal spring
/// about the rest gap delta_0 and a tangential spring on s_b.

#include "cgdem/core/vec3.hpp"

namespace cgdem {

/// Parameters (scaled): k_n = k_n^bond, k_t = k_t^bond, zeta (tangential dashpot).
struct BondLaw {
  double k_n = 0.1;
  double k_t = 0.00555556;
  double zeta = 0.5;

  /// Normal force of the bond while apart (delta_n > 0): F_n = -k_n (delta_n - delta_0).
  [[nodiscard]] double normal(double gap, double delta_0) const noexcept {
    return -k_n * (gap - delta_0);
  }

  /// The bond's share of the normal force while overlapping: + k_n delta_0,
  /// its value at contact (the bond is not compressed further; the glass takes over).
  [[nodiscard]] double normal_in_contact(double delta_0) const noexcept { return k_n * delta_0; }

  /// Tangential force of the bond while apart: F_t = -k_t s_b - zeta v_t.
  [[nodiscard]] Vec3 tangential(const Vec3& s_b, const Vec3& v_t) const noexcept {
    return -k_t * s_b - zeta * v_t;
  }

  /// Elastic energy whose derivative gives the normal force above:
  /// apart (1/2) k_n (delta_n - delta_0)^2, overlapping (1/2) k_n delta_0^2 - k_n delta_0 delta_n
  /// (continuous at contact), plus the tangential (1/2) k_t |s_b|^2.
  [[nodiscard]] double energy(double gap, double delta_0, const Vec3& s_b) const noexcept {
    const double normal_part = gap > 0.0 ? 0.5 * k_n * (gap - delta_0) * (gap - delta_0)
                                         : 0.5 * k_n * delta_0 * delta_0 - k_n * delta_0 * gap;
    return normal_part + 0.5 * k_t * norm2(s_b);
  }
};

}  // namespace cgdem

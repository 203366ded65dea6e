#pragma once
/// \file contact_law.hpp
/// The glass-glass contact: linear spring-dashpot in the normal direction,
/// linear tangential spring with Coulomb friction (docs/model.md section 3).
/// Also used, with an infinite-mass partner, for the platens.

#include <algorithm>
#include <cmath>

#include "cgdem/core/vec3.hpp"

namespace cgdem {

/// Parameters (scaled): k_n = k_n^glass, k_t = k_t^glass, mu, zeta.
struct ContactLaw {
  double k_n = 1.0;
  double k_t = 0.0564236;
  double mu = 0.5;
  double zeta = 0.5;

  /// Normal force of the glass contact while overlapping (gap delta_n <= 0):
  /// F_n = -k_n delta_n - zeta v_n (positive pushes the beads apart).
  [[nodiscard]] double normal(double gap, double v_n) const noexcept {
    return -k_n * gap - zeta * v_n;
  }

  /// Tangential force of the contact with the Cundall-Strack slip rule.
  /// `s_c` (the spring, already in the tangent plane and advanced by v_t dt)
  /// gives the trial force F_t = -k_t s_c - zeta v_t; when |F_t| > mu |F_n|
  /// the force is capped to mu |F_n| along the trial direction and s_c is
  /// shortened so that the spring alone gives the capped force: s_c = -F_t / k_t.
  ///
  /// With the dashpot in the trial force the cap can act while the spring is
  /// still shorter than mu |F_n| / k_t (zeta |v_t| large); s_c = -F_t / k_t
  /// would then lengthen it and store energy no work put in. The spring is
  /// therefore never lengthened: it turns to -F_t / |F_t| and keeps its length
  /// when it is shorter than mu |F_n| / k_t (docs/model.md section 3 says
  /// "shortened"; this is that rule where it applies).
  [[nodiscard]] Vec3 tangential(Vec3& s_c, const Vec3& v_t, double f_n) const noexcept {
    Vec3 f = -k_t * s_c - zeta * v_t;
    const double cap = mu * std::abs(f_n);
    const double f2 = norm2(f);
    if (f2 > cap * cap) {
      const double inv = 1.0 / std::sqrt(f2);
      f *= cap * inv;
      if (k_t > 0.0 && cap > 0.0) {
        const double s_len = std::sqrt(norm2(s_c));
        const double len = std::min(cap / k_t, s_len);  // never longer than before
        s_c = f * (-len / cap);
      } else {
        s_c = Vec3{};
      }
    }
    return f;
  }

  /// Elastic energy of the contact: (1/2) k_n delta_n^2 + (1/2) k_t |s_c|^2.
  [[nodiscard]] double energy(double gap, const Vec3& s_c) const noexcept {
    return 0.5 * k_n * gap * gap + 0.5 * k_t * norm2(s_c);
  }
};

}  // namespace cgdem

#pragma once
/// \file pair_interaction.hpp
/// The interaction of one pair i, j: contact, bond and Griffith breaking,
/// composed as docs/model.md section 3 writes it, line by line.

#include <cmath>

#include "cgdem/core/vec3.hpp"
#include "cgdem/law/bond_law.hpp"
#include "cgdem/law/contact_law.hpp"
#include "cgdem/law/griffith.hpp"
#include "cgdem/law/tangent_plane.hpp"

namespace cgdem {

/// The kinematics of a pair at one instant (i relative to j).
struct PairKinematics {
  Vec3 r_i, r_j;    ///< centres
  Vec3 v_i, v_j;    ///< velocities
  Vec3 w_i, w_j;    ///< angular velocities
  double d_i, d_j;  ///< diameters
};

/// The bond of a pair as the interaction sees it. `threshold` = 2 G l / E_p.
struct BondState {
  double delta_0;
  double threshold;
  Vec3 s_b;
  bool intact;
};

/// What one evaluation returns: the force on i (on j it is -force), the
/// torque lever c = (-n) x F_t (torque on i is (D_i/2) c, on j (D_j/2) c),
/// and whether the bond broke in this evaluation (with its Griffith energies).
struct PairResult {
  Vec3 force{};
  Vec3 lever{};
  bool broke = false;
  bool touching = false;
  double gap = 0.0;
  double break_dr = 0.0;    ///< delta_n - delta_0 at breaking
  double break_s_b2 = 0.0;  ///< |s_b|^2 at breaking
};

/// docs/model.md section 3 and 4 for one pair, advancing its tangential histories
/// by one step dt. Pure: no global state; a GPU kernel can call it as is.
struct PairInteraction {
  ContactLaw contact;
  BondLaw bond;
  double dt = 0.0444;
  bool bond_shear_in_contact = true;  ///< bond.shear_in_contact = "spring"

  /// Evaluates the pair. `s_c` is the contact spring (zeroed when the contact
  /// opens); `b` is the bond or nullptr. A bond that meets the Griffith rule
  /// breaks before the forces are computed: it carries no force from then on.
  [[nodiscard]] [[gnu::always_inline]] inline PairResult evaluate(const PairKinematics& k,
                                                                  Vec3& s_c,
                                                                  BondState* b) const noexcept {
    PairResult out;
    const Vec3 d = k.r_i - k.r_j;
    const double r2 = norm2(d);
    const double sum_r = 0.5 * (k.d_i + k.d_j);
    bool bonded = b != nullptr && b->intact;
    if (!bonded && r2 > sum_r * sum_r) {
      s_c = Vec3{};  // s_c is forgotten when the contact opens
      out.gap = std::sqrt(r2) - sum_r;
      return out;
    }
    const double r = std::sqrt(r2);
    const Vec3 n = d * (1.0 / r);  // n_ij points from j to i
    const double gap = r - sum_r;
    out.gap = gap;
    // Relative velocity of the contact point (lever arms without the overlap).
    const Vec3 v = k.v_i - k.v_j + cross(n, 0.5 * k.d_i * k.w_i + 0.5 * k.d_j * k.w_j);
    const double v_n = dot(v, n);
    const Vec3 v_t = v - v_n * n;

    if (bonded) {
      rotate_to_tangent_plane(b->s_b, n);
      b->s_b += v_t * dt;
      const double dr = gap - b->delta_0;
      const double s2 = norm2(b->s_b);
      if (Griffith::breaks(dr, s2, b->threshold)) {
        b->intact = false;
        bonded = false;
        out.broke = true;
        out.break_dr = dr;
        out.break_s_b2 = s2;
      }
    }

    double f_n = 0.0;
    Vec3 f_t{};
    if (gap <= 0.0) {
      out.touching = true;
      f_n = contact.normal(gap, v_n) + (bonded ? bond.normal_in_contact(b->delta_0) : 0.0);
      rotate_to_tangent_plane(s_c, n);
      s_c += v_t * dt;
      f_t = contact.tangential(s_c, v_t, f_n);
      // The bridge is still there and still sheared (s_b integrates v_t since
      // the bond was made): its spring acts beside the glass contact's, outside
      // the Coulomb cap, which is the glass friction. Without it (docs/model.md
      // section 3 as written) s_b grows silently through a contact and its
      // energy appears from nothing when the contact opens.
      if (bonded && bond_shear_in_contact) f_t -= bond.k_t * b->s_b;
    } else {
      s_c = Vec3{};
      if (bonded) {
        f_n = bond.normal(gap, b->delta_0);
        f_t = bond.tangential(b->s_b, v_t);
      }
    }
    out.force = f_n * n + f_t;
    out.lever = cross(-n, f_t);
    return out;
  }
};

}  // namespace cgdem

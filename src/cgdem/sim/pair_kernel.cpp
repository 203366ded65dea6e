#include "cgdem/sim/pair_kernel.hpp"

#include <cmath>

#include "cgdem/law/griffith.hpp"
#include "cgdem/law/tangent_plane.hpp"

namespace cgdem {

// Every expression below is the one PairInteraction::evaluate (and the laws it
// calls) writes, with the same association, so that each lane rounds as the
// reference does. Where the reference branches, both sides are computed and
// one is selected. Conditions combine with & rather than && (no branch,
// which the vectoriser needs).
void bond_pass(const PairInteraction& law, const PairKernelData& p, std::size_t k0,
               std::size_t m, std::uint32_t j_limit, PairBlock& out) noexcept {
  const std::uint32_t* __restrict first = p.first + k0;
  const std::uint32_t* __restrict second = p.second + k0;
  // Vec3 arrays as flat arrays of doubles (x, y, z of particle i at 3i, 3i+1,
  // 3i+2), which the vectoriser gathers.
  const double* __restrict x = &p.x->x;
  const double* __restrict v = &p.v->x;
  const double* __restrict w = &p.w->x;
  const double* __restrict d = p.d;
  double* __restrict on = p.bond_on + k0;
  const double* __restrict delta0 = p.rest_gap + k0;
  const double* __restrict thr = p.threshold + k0;
  double* __restrict sbx = p.sb_x + k0;
  double* __restrict sby = p.sb_y + k0;
  double* __restrict sbz = p.sb_z + k0;
  const double dt = law.dt;
  const double kn_b = law.bond.k_n;
  const double kt_b = law.bond.k_t;
  const double zeta_b = law.bond.zeta;
  constexpr double kTwelfth = 1.0 / 12.0;  // as in Griffith::breaks
  double* __restrict ofx = out.fx;
  double* __restrict ofy = out.fy;
  double* __restrict ofz = out.fz;
  double* __restrict olx = out.lx;
  double* __restrict oly = out.ly;
  double* __restrict olz = out.lz;
  double* __restrict onx = out.nx;
  double* __restrict ony = out.ny;
  double* __restrict onz = out.nz;
  double* __restrict ovtx = out.vtx;
  double* __restrict ovty = out.vty;
  double* __restrict ovtz = out.vtz;
  double* __restrict ovn = out.vn;
  double* __restrict ogap = out.gap;
  double* __restrict otouch = out.touch;
  double* __restrict obroke = out.broke;

#pragma omp simd
  for (std::size_t q = 0; q < m; ++q) {
    const std::uint32_t i = first[q];
    const std::uint32_t j = second[q];
    const bool active = j < j_limit;
    // Geometry: d = r_i - r_j, n = d / r, gap = r - (D_i + D_j) / 2.
    const double dx = x[3 * i + 0] - x[3 * j + 0];
    const double dy = x[3 * i + 1] - x[3 * j + 1];
    const double dz = x[3 * i + 2] - x[3 * j + 2];
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double sum_r = 0.5 * (d[i] + d[j]);
    const bool had_bond = on[q] != 0.0;
    const bool far = !had_bond & (r2 > sum_r * sum_r);
    const double r = std::sqrt(r2);
    const double inv_r = 1.0 / r;
    const double nx = dx * inv_r;
    const double ny = dy * inv_r;
    const double nz = dz * inv_r;
    const double gap = r - sum_r;
    // Relative velocity of the contact point: v_i - v_j + n x (D_i/2 w_i + D_j/2 w_j).
    const double hi = 0.5 * d[i];
    const double hj = 0.5 * d[j];
    const double ax = w[3 * i + 0] * hi + w[3 * j + 0] * hj;
    const double ay = w[3 * i + 1] * hi + w[3 * j + 1] * hj;
    const double az = w[3 * i + 2] * hi + w[3 * j + 2] * hj;
    const double vx = (v[3 * i + 0] - v[3 * j + 0]) + (ny * az - nz * ay);
    const double vy = (v[3 * i + 1] - v[3 * j + 1]) + (nz * ax - nx * az);
    const double vz = (v[3 * i + 2] - v[3 * j + 2]) + (nx * ay - ny * ax);
    const double vn = vx * nx + vy * ny + vz * nz;
    const double vtx = vx - nx * vn;
    const double vty = vy - ny * vn;
    const double vtz = vz - nz * vn;

    // The bond: s_b kept in the tangent plane at its length, advanced by v_t dt.
    const double s0x = sbx[q];
    const double s0y = sby[q];
    const double s0z = sbz[q];
    const double old2 = s0x * s0x + s0y * s0y + s0z * s0z;
    const double sn = s0x * nx + s0y * ny + s0z * nz;
    const double tx = s0x - nx * sn;
    const double ty = s0y - ny * sn;
    const double tz = s0z - nz * sn;
    const double new2 = old2 - sn * sn;
    const double scale = std::sqrt(old2 / new2);
    const bool keep = old2 == 0.0;
    const bool flat = !(new2 > 0.0);
    const double rx = keep ? s0x : (flat ? 0.0 : tx * scale);
    const double ry = keep ? s0y : (flat ? 0.0 : ty * scale);
    const double rz = keep ? s0z : (flat ? 0.0 : tz * scale);
    const double s1x = rx + vtx * dt;
    const double s1y = ry + vty * dt;
    const double s1z = rz + vtz * dt;
    const double dr = gap - delta0[q];
    const double s2 = s1x * s1x + s1y * s1y + s1z * s1z;
    const bool breaks = dr * dr + s2 * kTwelfth >= thr[q];
    const bool bonded = had_bond & !breaks;
    const bool update = active & had_bond;
    sbx[q] = update ? s1x : s0x;
    sby[q] = update ? s1y : s0y;
    sbz[q] = update ? s1z : s0z;
    on[q] = active ? (bonded ? 1.0 : 0.0) : on[q];

    // Apart: the bond's springs (and tangential dashpot) alone.
    const double fn = bonded ? (-kn_b) * (gap - delta0[q]) : 0.0;
    const double ftx = bonded ? s1x * (-kt_b) - vtx * zeta_b : 0.0;
    const double fty = bonded ? s1y * (-kt_b) - vty * zeta_b : 0.0;
    const double ftz = bonded ? s1z * (-kt_b) - vtz * zeta_b : 0.0;
    const double mnx = -nx;
    const double mny = -ny;
    const double mnz = -nz;
    ofx[q] = far ? 0.0 : nx * fn + ftx;
    ofy[q] = far ? 0.0 : ny * fn + fty;
    ofz[q] = far ? 0.0 : nz * fn + ftz;
    olx[q] = far ? 0.0 : mny * ftz - mnz * fty;
    oly[q] = far ? 0.0 : mnz * ftx - mnx * ftz;
    olz[q] = far ? 0.0 : mnx * fty - mny * ftx;
    onx[q] = nx;
    ony[q] = ny;
    onz[q] = nz;
    ovtx[q] = vtx;
    ovty[q] = vty;
    ovtz[q] = vtz;
    ovn[q] = vn;
    ogap[q] = gap;
    otouch[q] = active & !far & (gap <= 0.0) ? 1.0 : 0.0;
    obroke[q] = update & breaks ? 1.0 : 0.0;
  }
}

void contact_pass(const PairInteraction& law, const PairKernelData& p, std::size_t k0,
                  std::size_t m, std::uint32_t j_limit, PairBlock& out) noexcept {
  for (std::size_t q = 0; q < m; ++q) {
    const std::size_t k = k0 + q;
    if (p.second[k] >= j_limit) continue;
    Vec3& s_c = p.s_c[k];
    if (out.touch[q] == 0.0) {
      if (s_c != Vec3{}) s_c = Vec3{};  // s_c is forgotten when the contact opens
      continue;
    }
    const Vec3 n{out.nx[q], out.ny[q], out.nz[q]};
    const Vec3 v_t{out.vtx[q], out.vty[q], out.vtz[q]};
    const bool bonded = p.bond_on[k] != 0.0;
    const double f_n = law.contact.normal(out.gap[q], out.vn[q]) +
                       (bonded ? law.bond.normal_in_contact(p.rest_gap[k]) : 0.0);
    rotate_to_tangent_plane(s_c, n);
    s_c += v_t * law.dt;
    Vec3 f_t = law.contact.tangential(s_c, v_t, f_n);
    if (bonded && law.bond_shear_in_contact) {
      f_t -= law.bond.k_t * Vec3{p.sb_x[k], p.sb_y[k], p.sb_z[k]};
    }
    const Vec3 force = f_n * n + f_t;
    const Vec3 lever = cross(-n, f_t);
    out.fx[q] = force.x;
    out.fy[q] = force.y;
    out.fz[q] = force.z;
    out.lx[q] = lever.x;
    out.ly[q] = lever.y;
    out.lz[q] = lever.z;
  }
}

}  // namespace cgdem

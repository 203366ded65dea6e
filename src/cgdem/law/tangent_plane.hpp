#pragma once
/// \file tangent_plane.hpp
/// Keeping a tangential spring in the current tangent plane (Luding 2008).

#include "cgdem/core/vec3.hpp"

namespace cgdem {

/// Removes the component of `s` along the unit normal `n` and rescales the
/// rest to the former length |s|, so that rotating the pair turns the spring
/// without storing or losing elastic energy (docs/model.md section 3).
inline void rotate_to_tangent_plane(Vec3& s, const Vec3& n) noexcept {
  const double old2 = norm2(s);
  if (old2 == 0.0) return;
  const double sn = dot(s, n);
  const Vec3 t = s - sn * n;
  // |t|^2 = |s|^2 - (s.n)^2; the spring is kept tangent every step, so the
  // subtraction loses nothing and saves a dot product in the pair loop.
  const double new2 = old2 - sn * sn;
  s = new2 > 0.0 ? t * std::sqrt(old2 / new2) : Vec3{};
}

}  // namespace cgdem

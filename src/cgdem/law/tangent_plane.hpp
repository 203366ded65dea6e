#pragma once
/// \file tangent_plane.hpp
/// Keeping a tangential spring in the current tangent plane (Luding 2008).

#include "cgdem/core/vec3.hpp"

namespace cgdem {

/// Removes the component of `s` along the unit normal `n` and rescales the
/// rest to the former length |s|, so that rotating the pair turns the spring
/// without storing or losing elastic energy (MODEL.md section 3).
inline void rotate_to_tangent_plane(Vec3& s, const Vec3& n) noexcept {
  const double old2 = norm2(s);
  if (old2 == 0.0) return;
  const Vec3 t = s - dot(s, n) * n;
  const double new2 = norm2(t);
  s = new2 > 0.0 ? t * std::sqrt(old2 / new2) : Vec3{};
}

}  // namespace cgdem

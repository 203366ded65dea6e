#pragma once
/// \file compression_frame.hpp
/// The uniform compression of a sample (docs/model.md section 6), the frame the
/// analyses remove or follow: the bottom layer moves up by eps H, the top
/// layer is fixed. With clamped layers of depth c moving rigidly, the free
/// part between them, initially z in [c, H - c], takes the whole shortening:
///   u_z^uniform(z_0) = eps H                          z_0 <= c,
///                    = eps H (H - c - z_0) / (H - 2c)  c < z_0 < H - c,
///                    = 0                              z_0 >= H - c.
/// **Decision** (`--reference-region`): c = loading.clamp_depth for clamped
/// ends ("free", the default: no bond inside a rigid layer can break, so
/// random damage and uniform strain live in the free part), or c = 0 ("cylinder",
/// docs/model.md's letter, and the frame of platen ends): the whole cylinder
/// compresses affinely, u_z = eps (H - z_0).

#include <algorithm>

namespace cgdem::analysis {

struct CompressionFrame {
  double height = 29.4177;  ///< H (scaled)
  double clamp = 0.0;       ///< c: depth of each rigid end layer (0: none)

  /// Current height of the free part at strain eps.
  [[nodiscard]] double free_height(double eps) const noexcept {
    return height - 2 * clamp - eps * height;
  }

  /// u_z of the uniform compression at initial height z0 (see the file comment).
  [[nodiscard]] double uniform_uz(double z0, double eps) const noexcept {
    if (z0 <= clamp) return eps * height;
    if (z0 >= height - clamp) return 0.0;
    return eps * height * (height - clamp - z0) / (height - 2 * clamp);
  }

  /// The initial height that the uniform compression takes to the current
  /// height z at strain eps (its inverse), for an event seen at z.
  [[nodiscard]] double reference_z(double z, double eps) const noexcept {
    const double shift = eps * height;
    if (z <= clamp + shift) return z - shift;
    if (z >= height - clamp) return z;
    const double now = free_height(eps);
    return now > 0 ? clamp + (z - clamp - shift) * (height - 2 * clamp) / now : clamp;
  }
};

}  // namespace cgdem::analysis

#include "cgdem/prepare/cylinder.hpp"

#include <algorithm>
#include <cmath>

namespace cgdem {

void cut_cylinder(Particles& particles, const Cylinder& cylinder, SelectRule rule) {
  const double big_r = cylinder.radius;
  const double h = cylinder.height;
  particles.keep_if([&](std::size_t i) {
    const Vec3& r = particles.position[i];
    const double rho2 = r.x * r.x + r.y * r.y;
    if (rule == SelectRule::centre) {
      return rho2 <= big_r * big_r && r.z >= 0.0 && r.z <= h;
    }
    const double a = 0.5 * particles.diameter[i];
    return std::sqrt(rho2) + a <= big_r && r.z >= a && r.z <= h - a;
  });
}

double surface_radius(const Particles& particles) {
  double r = 0.0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const Vec3& x = particles.position[i];
    r = std::max(r, std::hypot(x.x, x.y) + 0.5 * particles.diameter[i]);
  }
  return r;
}

}  // namespace cgdem

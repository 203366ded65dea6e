#pragma once
/// \file particles.hpp
/// The particle store: one array per quantity (structure of arrays).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "cgdem/core/vec3.hpp"

namespace cgdem {

/// What moves a particle: the integrator (free) or a boundary (a clamped layer).
enum class Family : std::uint8_t {
  free = 0,
  bottom = 1,  ///< clamped to the bottom layer (moves with the loading)
  top = 2,     ///< clamped to the top layer (fixed)
  guided = 3,  ///< near a face with guided ends: moves only vertically, under its forces
};

/// Spheres of docs/model.md section 2. Scaled units: D = 1, m = 1.
/// Invariant: every array has size(); use resize/permute/erase_if, which move
/// all fields together.
struct Particles {
  std::vector<std::uint32_t> id;  ///< stable identity (index in the prepared sample)
  std::vector<Vec3> position;     ///< r_i
  std::vector<Vec3> position0;    ///< r_i at the start of the test (Lagrangian frame)
  std::vector<Vec3> velocity;     ///< v_i
  std::vector<Vec3> omega;        ///< angular velocity w_i
  std::vector<Vec3> force;        ///< F_i of the current step
  std::vector<Vec3> torque;       ///< T_i of the current step
  std::vector<double> diameter;   ///< D_i
  std::vector<double> mass;       ///< m_i = D_i^3
  std::vector<double> inertia;    ///< I_i = m_i D_i^2 / 10
  std::vector<Family> family;

  [[nodiscard]] std::size_t size() const noexcept { return position.size(); }

  /// Appends a particle at rest; mass and inertia follow from the diameter.
  void add(std::uint32_t pid, const Vec3& r, double d) {
    id.push_back(pid);
    position.push_back(r);
    position0.push_back(r);
    velocity.push_back({});
    omega.push_back({});
    force.push_back({});
    torque.push_back({});
    diameter.push_back(d);
    mass.push_back(d * d * d);
    inertia.push_back(d * d * d * d * d / 10.0);
    family.push_back(Family::free);
  }

  /// Keeps the particles for which keep(i) is true, in order, all fields together.
  template <class Pred>
  void keep_if(Pred keep) {
    std::size_t out = 0;
    for (std::size_t i = 0; i < size(); ++i) {
      if (!keep(i)) continue;
      if (out != i) move_entry(i, out);
      ++out;
    }
    resize(out);
  }

  /// Reorders all fields together: particle k of the result is particle order[k].
  void permute(const std::vector<std::uint32_t>& order) {
    auto apply = [&order](auto& v) {
      auto copy = v;
      for (std::size_t k = 0; k < order.size(); ++k) v[k] = copy[order[k]];
    };
    apply(id);
    apply(position);
    apply(position0);
    apply(velocity);
    apply(omega);
    apply(force);
    apply(torque);
    apply(diameter);
    apply(mass);
    apply(inertia);
    apply(family);
  }

  void resize(std::size_t n) {
    id.resize(n);
    position.resize(n);
    position0.resize(n);
    velocity.resize(n);
    omega.resize(n);
    force.resize(n);
    torque.resize(n);
    diameter.resize(n);
    mass.resize(n);
    inertia.resize(n);
    family.resize(n);
  }

 private:
  void move_entry(std::size_t from, std::size_t to) {
    id[to] = id[from];
    position[to] = position[from];
    position0[to] = position0[from];
    velocity[to] = velocity[from];
    omega[to] = omega[from];
    force[to] = force[from];
    torque[to] = torque[from];
    diameter[to] = diameter[from];
    mass[to] = mass[from];
    inertia[to] = inertia[from];
    family[to] = family[from];
  }
};

}  // namespace cgdem

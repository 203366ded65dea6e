#pragma once
/// \file timestep.hpp
/// The time step of a configuration and the stability bound of the
/// integrator it must stay below (docs/model.md section 6).

#include "cgdem/core/params.hpp"

namespace cgdem {

/// The time step: `run.timestep`, or t_c / dt_fraction with
/// t_c = pi sqrt(m_eff / k_n^glass), m_eff = 1/2 (docs/model.md section 6).
[[nodiscard]] double choose_timestep(const Config& config);

/// The stability bound of the integrator for a configuration: the stiffness
/// and damping rates of the stiffest modes (a bead of the lightest mass with
/// twelve neighbours) and the largest stable dt, the root of
/// omega2 dt^2 + 2 gamma dt = 4 (docs/model.md section 6).
struct TimestepBound {
  double omega2 = 0.0;  ///< the largest k/m
  double gamma = 0.0;   ///< the largest c/m
  double dt_max = 0.0;
};
[[nodiscard]] TimestepBound timestep_bound(const Config& config, double min_mass);

/// Throws ConfigError (naming run.timestep and run.dt_fraction) if `dt` is
/// not below timestep_bound(config, min_mass).dt_max.
void check_timestep(double dt, const Config& config, double min_mass);

/// The most steps a run may need to reach loading.final_strain: beyond it,
/// the run would not finish (nor reach its first output row) in any time.
inline constexpr double kMaxRunSteps = 1e12;

/// Throws ConfigError if `dt` underflows or if loading.final_strain needs more
/// than kMaxRunSteps steps of `dt` on a sample of height `height`, naming the
/// key at fault (loading.velocity, run.timestep or the stiffnesses) and the steps.
void check_step_count(double dt, const Config& config, double height);

}  // namespace cgdem

#pragma once
/// \file prepare_sample.hpp
/// The whole of docs/model.md section 5: generate (or import), cut, bond.

#include <functional>

#include "cgdem/core/params.hpp"
#include "cgdem/prepare/packing.hpp"
#include "cgdem/state/sample.hpp"

namespace cgdem {

/// Prepares the sample of `config.sample`: a grown packing in a box of side
/// 2 R + 2 margin and height H cut to the cylinder, or the packing of
/// `config.sample.from` (its own cylinder); bonded within
/// `config.sample.bond_cutoff`, or the cutoff that yields `target_z`.
/// The chosen cutoff is in Sample::bond_cutoff. Particle ids are renumbered
/// 0..N-1 (the index in the sample). A generated sample records phi and the
/// seed; an imported one has target_packing_fraction = 0 and seed = 0, and
/// `from` is opened as given (relative to the working directory).
/// Throws InputError (bad packing file, unreachable target_z) or
/// SimulationError (unreachable phi).
[[nodiscard]] Sample prepare_sample(
    const Config& config, const std::function<void(const PackingProgress&)>& progress = {});

}  // namespace cgdem

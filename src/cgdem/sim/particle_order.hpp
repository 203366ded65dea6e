#pragma once
/// \file particle_order.hpp
/// The order of the particles in memory (`run.particle_order`), chosen once
/// when a simulation is built.

#include "cgdem/core/params.hpp"
#include "cgdem/state/bonds.hpp"
#include "cgdem/state/particles.hpp"

namespace cgdem {

/// Orders particles by cells of one diameter, so that neighbours are close in
/// memory, and renumbers the bonds to match (i < j, sorted). Deterministic:
/// ties keep the input order.
/// - morton: along a Morton (Z-order) curve of the cells.
/// - slabs: row by row, slab by slab along the longest axis of the sample.
///   The neighbours of a particle then lie within about two slabs of it in
///   memory (a window that stays in cache as N grows), and a split of the
///   particles into ranges is a plane across the sample, which has the
///   fewest pairs across it.
void sort_spatially(Particles& p, Bonds& bonds, ParticleOrder rule);

}  // namespace cgdem

#pragma once
/// \file packing.hpp
/// Random packings by growth (MODEL.md section 5, step 1): a box periodic in x
/// and y with flat walls at z = 0 and z = lz; point particles seeded at random
/// grow (all diameters scaled together) while overlaps are removed, until
/// their diameters reach the drawn values (Gaussian, mean 1).

#include <cstddef>
#include <cstdint>
#include <functional>

#include "cgdem/state/particles.hpp"

namespace cgdem {

/// The packing box: x in [-lx/2, lx/2), y in [-ly/2, ly/2) (periodic),
/// z in [0, lz] between flat walls. Scaled units.
struct PackingBox {
  double lx = 23.0;
  double ly = 23.0;
  double lz = 29.4;
};

/// Reported while packing.
struct PackingProgress {
  double phi = 0.0;          ///< packing fraction reached so far (box)
  double max_overlap = 0.0;  ///< largest overlap left (D)
  double elapsed_s = 0.0;
};

struct PackingOptions {
  double phi = 0.58;              ///< target packing fraction of the box
  double polydispersity = 0.01;   ///< std/mean of the Gaussian diameters
  std::uint64_t seed = 1;
  double overlap_tolerance = 1e-4;  ///< largest overlap left at the end (D)
  std::function<void(const PackingProgress&)> progress;  ///< may be empty
};

/// Number of beads that fill `box` to `phi` with diameters of mean 1 and
/// relative std `polydispersity` (expected volume (pi/6)(1 + 3 s^2) each).
[[nodiscard]] std::size_t particles_for(const PackingBox& box, double phi, double polydispersity);

/// Grows a random, isotropic, overlap-free packing of particles_for() beads.
/// Deterministic: the same options give the same bytes on every machine.
/// Ids are 0..N-1 in creation order. Throws SimulationError if the target
/// cannot be reached.
[[nodiscard]] Particles grow_packing(const PackingBox& box, const PackingOptions& options);

}  // namespace cgdem

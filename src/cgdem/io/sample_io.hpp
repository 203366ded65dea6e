#pragma once
/// \file sample_io.hpp
/// The sample directory written by `cgdem pack` and read by later commands:
///   particles.csv  id,x,y,z,diameter        (scaled units, D = 1; %.17g, exact)
///   bonds.csv      i,j,rest_gap             (particle ids, rest gap in D)
///   sample.json    statistics and the resolved configuration
/// Positions: cylinder axis along z through x = y = 0, bottom face at z = 0.

#include <filesystem>
#include <string>

#include "cgdem/io/params.hpp"
#include "cgdem/state/sample.hpp"

namespace cgdem {

/// Statistics of a prepared sample (MODEL.md section 5, step 2).
struct SampleStats {
  std::size_t n_particles = 0;
  double packing_fraction = 0.0;  ///< of the cylinder: sum of bead volumes / (pi R^2 H)
  std::size_t n_bonds = 0;
  double mean_bonds_per_particle = 0.0;
  double std_bonds_per_particle = 0.0;
  double mean_diameter = 0.0;
  double std_diameter = 0.0;
  double max_overlap = 0.0;       ///< largest overlap between two beads (D)
};

/// Computes the statistics of `sample`.
[[nodiscard]] SampleStats sample_stats(const Sample& sample);

/// Writes particles.csv, bonds.csv and sample.json into `dir` (created).
/// `extra_json` is merged into sample.json (e.g. timing, chosen cutoff).
void write_sample(const std::filesystem::path& dir, const Sample& sample, const Config& config,
                  const std::string& extra_json = "{}");

/// Reads a sample directory written by write_sample. Bond lengths follow from
/// the rest gaps by bond_length() (law/griffith.hpp); particles are at rest.
[[nodiscard]] Sample read_sample(const std::filesystem::path& dir, const MaterialParams& material,
                                 const BondParams& bond);

}  // namespace cgdem

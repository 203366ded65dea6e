#pragma once
/// \file sample_io.hpp
/// The sample directory written by `cgdem pack` and read by later commands:
///   particles.csv  id,x,y,z,diameter        (scaled units, D = 1; %.17g, exact)
///   bonds.csv      i,j,rest_gap             (particle ids, rest gap in D)
///   sample.json    statistics and the resolved configuration
/// Positions: cylinder axis along z through x = y = 0, bottom face at z = 0.

#include <filesystem>
#include <string>
#include <vector>

#include "cgdem/core/params.hpp"
#include "cgdem/state/sample.hpp"

namespace cgdem {

/// Statistics of a prepared sample (docs/model.md, "Sample preparation").
/// The structure near contact sets the modulus (glass contacts are stiffer
/// than bridges), so it is reported with N, phi and Z.
struct SampleStats {
  /// A bonded pair counts as in contact when its rest gap is below this (D).
  static constexpr double kContactGap = 1e-3;
  /// Edges of the rest-gap histogram (D): overlaps, near contact on a log
  /// scale, then steps of 0.01 up to the largest cutoff a sample may use.
  static constexpr double kGapEdges[] = {-1.0, 0.0,  1e-4, 1e-3, 0.005, 0.01, 0.02, 0.03,
                                         0.04, 0.05, 0.06, 0.07, 0.08,  0.09, 0.1,  1.0};
  std::size_t n_particles = 0;
  double packing_fraction = 0.0;  ///< of the cylinder: sum of bead volumes / (pi R^2 H)
  std::size_t n_bonds = 0;
  double mean_bonds_per_particle = 0.0;
  double std_bonds_per_particle = 0.0;
  double mean_diameter = 0.0;
  double std_diameter = 0.0;
  double max_overlap = 0.0;                ///< largest overlap between two beads (D)
  std::size_t bonds_in_contact = 0;        ///< bonds with rest gap < kContactGap
  double bonds_in_contact_fraction = 0.0;  ///< bonds_in_contact / n_bonds
  double contacts_per_particle = 0.0;      ///< 2 bonds_in_contact / N
  double min_rest_gap = 0.0;               ///< smallest rest gap (negative: overlap)
  double median_rest_gap = 0.0;
  /// counts[k]: bonds with kGapEdges[k] <= rest gap < kGapEdges[k + 1].
  std::vector<std::size_t> rest_gap_counts;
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

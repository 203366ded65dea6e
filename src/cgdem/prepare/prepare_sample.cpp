#include "cgdem/prepare/prepare_sample.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "cgdem/core/error.hpp"
#include "cgdem/prepare/bonding.hpp"
#include "cgdem/prepare/cylinder.hpp"
#include "cgdem/prepare/import.hpp"

namespace cgdem {

namespace {

/// Refuses an imported packing whose beads overlap by more than the packing
/// tolerance (unless sample.from_overlap = "accept"), naming the worst pair
/// by its data rows (ids are the rows, counted from 0, until the cut).
void check_overlaps(const Particles& p, const SampleParams& sp, const Config& config) {
  if (sp.from_overlap == ImportOverlap::accept) return;
  const Bonds overlapping =
      bond_pairs(p, -sp.overlap_tolerance, config.material.bond_diameter, config.bond.cap_height);
  if (overlapping.empty()) return;
  const auto worst =
      std::min_element(overlapping.begin(), overlapping.end(),
                       [](const Bond& a, const Bond& b) { return a.rest_gap < b.rest_gap; });
  throw InputError(fmt::format(
      "{}: {} pair(s) of beads overlap by more than sample.overlap_tolerance = {:g} D; the worst, "
      "the beads of data rows {} and {}, by {:.4g} D. Correct the file, or set "
      "sample.from_overlap = \"accept\" to start those pairs pre-compressed",
      sp.from, overlapping.size(), sp.overlap_tolerance, p.id[worst->i] + 1, p.id[worst->j] + 1,
      -worst->rest_gap));
}

}  // namespace

Sample prepare_sample(const Config& config,
                      const std::function<void(const PackingProgress&)>& progress) {
  const SampleParams& sp = config.sample;
  Sample sample;
  if (sp.from.empty()) {
    // Step 1: the packing box holds the cylinder with a margin on each side;
    // its x-y centre (x = y = 0) is the cylinder's axis, its walls z = 0 and
    // z = H are the cylinder's faces, so no shift is needed.
    PackingBox box;
    box.lx = 2.0 * sp.radius + 2.0 * sp.box_margin;
    box.ly = box.lx;
    box.lz = sp.height;
    PackingOptions options;
    options.phi = sp.phi;
    options.polydispersity = config.material.polydispersity;
    options.seed = sp.seed;
    options.protocol = sp.protocol;
    options.seeding = sp.seeding;
    options.cylinder_radius = sp.radius;
    options.expansion = sp.expansion;
    options.overlap_tolerance = sp.overlap_tolerance;
    options.progress = progress;
    sample.particles = grow_packing(box, options);
    // Step 2: the cylinder cut.
    sample.cylinder = Cylinder{sp.radius, sp.height};
    cut_cylinder(sample.particles, sample.cylinder, sp.select);
    sample.target_packing_fraction = sp.phi;
    sample.seed = sp.seed;
  } else {
    // Step 4: a user's packing, in the configured cylinder or its own.
    sample.particles = read_packing_csv(sp.from, config.units);
    check_overlaps(sample.particles, sp, config);
    if (sp.from_cylinder == ImportCylinder::config) {
      sample.cylinder = Cylinder{sp.radius, sp.height};
      const Vec3 origin{sp.from_origin.at(0), sp.from_origin.at(1), sp.from_origin.at(2)};
      place_in_cylinder(sample.particles, sample.cylinder, origin, sp.select);
      if (sample.particles.size() == 0) {
        throw InputError(fmt::format(
            "{}: no bead lies in the configured cylinder (sample.radius, sample.height, "
            "sample.from_origin); use sample.from_cylinder = \"infer\" to take the packing's own",
            sp.from));
      }
    } else {
      sample.cylinder = place_imported(sample.particles, sp.select);
    }
    sample.target_packing_fraction = 0.0;
    sample.seed = 0;
  }
  // Ids are the indices in the prepared sample.
  for (std::size_t i = 0; i < sample.particles.size(); ++i) {
    sample.particles.id[i] = static_cast<std::uint32_t>(i);
  }
  // Step 3: bonds.
  sample.bond_cutoff =
      sp.target_z > 0.0 ? cutoff_for_mean_z(sample.particles, sp.target_z) : sp.bond_cutoff;
  sample.bonds = bond_pairs(sample.particles, sample.bond_cutoff, config.material.bond_diameter,
                            config.bond.cap_height);
  return sample;
}

}  // namespace cgdem

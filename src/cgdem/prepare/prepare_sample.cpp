#include "cgdem/prepare/prepare_sample.hpp"

#include "cgdem/prepare/bonding.hpp"
#include "cgdem/prepare/cylinder.hpp"
#include "cgdem/prepare/import.hpp"

namespace cgdem {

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
    // Step 4: a user's packing, in its own (smallest enclosing) cylinder.
    sample.particles = read_packing_csv(sp.from, config.units);
    sample.cylinder = place_imported(sample.particles);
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

/// `cgdem pack`: prepare a sample (docs/model.md section 5) into a directory.

#include <fmt/core.h>

#include <chrono>
#include <filesystem>

#include "cgdem/core/error.hpp"
#include "cgdem/io/config.hpp"
#include "cgdem/io/dir_lock.hpp"
#include "cgdem/io/sample_io.hpp"
#include "cgdem/prepare/cylinder.hpp"
#include "cgdem/prepare/prepare_sample.hpp"
#include "commands.hpp"

namespace cgdem::cli {

namespace {

/// The cylinder inferred for an imported packing and, under the centre rule,
/// the radius of its farthest bead surface: where a mould's wall was, for a
/// packing made in one. The stress, the modulus and the peak scale as 1/R^2.
std::string inferred_cylinder_text(const Sample& sample, SelectRule select) {
  const Cylinder& c = sample.cylinder;
  if (select == SelectRule::entire) {
    return fmt::format("cylinder inferred: R = {:.4f} D (the farthest bead surface), H = {:.4f} D",
                       c.radius, c.height);
  }
  return fmt::format(
      "cylinder inferred: R = {:.4f} D (the circle through the centres), H = {:.4f} D; the "
      "farthest bead surface is at {:.4f} D: for a packing made in a mould (its beads against "
      "the wall), sample.select = \"entire\" takes that radius (stress and modulus scale as "
      "1/R^2)",
      c.radius, c.height, surface_radius(sample.particles));
}

}  // namespace

namespace fs = std::filesystem;

void add_pack_command(CLI::App& app, int& status) {
  struct Options {
    ConfigOptions config;
    std::string out;
    std::string from;
    double target_z = 0.0;
    bool overwrite = false;
    bool quiet = false;
  };
  auto opts = std::make_shared<Options>();
  auto* cmd =
      app.add_subcommand("pack", "Prepare a bonded cylindrical sample (docs/model.md section 5)");
  add_config_options(cmd, opts->config);
  cmd->add_option("--out", opts->out, "Output directory")->required();
  cmd->add_option("--from", opts->from,
                  "Read a user's packing (CSV x,y,z,diameter with a unit header) instead");
  cmd->add_option("--target-z", opts->target_z,
                  "Choose the bond cutoff that yields this mean number of bonds per particle");
  cmd->add_flag("--overwrite", opts->overwrite, "Replace a sample already in --out");
  cmd->add_flag("--quiet", opts->quiet, "No progress lines");
  cmd->callback([opts, &status] {
    auto sets = opts->config.sets;
    if (!opts->from.empty()) sets.push_back("sample.from=" + opts->from);
    if (opts->target_z != 0.0) {
      if (!(opts->target_z > 0.0 && opts->target_z < 30.0)) {
        throw ConfigError(
            fmt::format("--target-z {}: must be a number in (0, 30)", opts->target_z));
      }
      sets.push_back(fmt::format("sample.target_z={}", opts->target_z));
    }
    const Config config = load_config(opts->config.file, sets);
    const fs::path out = opts->out;
    const DirectoryLock lock(out, "pack");
    std::error_code ec;
    for (const char* f : {"summary.json", "checkpoint.bin", "config.toml"}) {
      if (fs::exists(out / f, ec)) {
        throw InputError(
            fmt::format("--out {}: the directory holds a run ({} exists); a sample "
                        "goes into a directory of its own",
                        opts->out, f));
      }
    }
    if (!opts->overwrite && fs::exists(out / "sample.json", ec)) {
      throw InputError(fmt::format(
          "--out {}: the directory already holds a sample; pass --overwrite to replace it",
          opts->out));
    }
    const auto t0 = std::chrono::steady_clock::now();
    ProgressLine line(opts->quiet);
    const Sample sample = prepare_sample(config, [&](const PackingProgress& p) {
      line.show(fmt::format("packing: phi {:.4f}  max overlap {:.2e}  {:.1f} s", p.phi,
                            p.max_overlap, p.elapsed_s));
    });
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    line.finish();
    write_sample(opts->out, sample, config, fmt::format(R"({{"prepare_seconds": {}}})", seconds));
    const SampleStats st = sample_stats(sample);
    fmt::print(
        "sample: {} particles, packing fraction {:.4f} (target {:.4f}), {} bonds, "
        "Z = {:.3f} +- {:.3f}, bond cutoff {:.6g}, {:.1f} s -> {}\n",
        st.n_particles, st.packing_fraction, sample.target_packing_fraction, st.n_bonds,
        st.mean_bonds_per_particle, st.std_bonds_per_particle, sample.bond_cutoff, seconds,
        opts->out);
    const bool generated = config.sample.from.empty();
    fmt::print("        {}\n",
               contact_structure_text(st.bonds_in_contact_fraction, SampleStats::kContactGap,
                                      st.contacts_per_particle, st.median_rest_gap,
                                      generated ? option_name(config.sample.protocol) : "",
                                      generated ? option_name(config.sample.seeding) : ""));
    if (!generated && config.sample.from_cylinder == ImportCylinder::infer)
      fmt::print("        {}\n", inferred_cylinder_text(sample, config.sample.select));
    status = kOk;
  });
}

}  // namespace cgdem::cli

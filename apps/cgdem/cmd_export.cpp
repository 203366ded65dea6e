/// `cgdem export`: a run's snapshots for OVITO and LAMMPS.

#include <fmt/core.h>

#include "cgdem/analysis/export.hpp"
#include "cgdem/analysis/run_reader.hpp"
#include "commands.hpp"

namespace cgdem::cli {

void add_export_command(CLI::App& app, int& status) {
  struct Options {
    std::string dir;
    std::string format;
    std::string out;
    double strain = -1.0;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "export",
      "Write a run's snapshots as extended XYZ or a LAMMPS dump (OVITO), or one as a "
      "LAMMPS data file");
  cmd->add_option("dir", o->dir, "Run directory")->required();
  cmd->add_option("--format", o->format, "xyz, lammps-dump or lammps-data")->required();
  cmd->add_option("--out", o->out, "Output file")->required();
  cmd->add_option("--strain", o->strain,
                  "Only the snapshot nearest this strain (default: every snapshot)");
  cmd->callback([o, &status] {
    const analysis::ExportFormat format = analysis::export_format(o->format);
    const analysis::RunData run = analysis::read_run(o->dir);
    const auto chosen = analysis::export_selection(run, o->strain);
    analysis::write_export(o->out, run, chosen, format);
    fmt::print("export: {} snapshot(s) of {} ({} to strain {:.4g}) -> {}\n", chosen.size(), o->dir,
               o->format, chosen.back().strain, o->out);
    status = kOk;
  });
}

}  // namespace cgdem::cli

/// `cgdem export`: a run's snapshots for OVITO and LAMMPS.

#include <fmt/core.h>

#include <algorithm>
#include <filesystem>

#include "cgdem/analysis/export.hpp"
#include "cgdem/analysis/run_reader.hpp"
#include "cgdem/core/error.hpp"
#include "commands.hpp"

namespace cgdem::cli {

namespace {

namespace fs = std::filesystem;

/// Refuses an --out that is a file of the run (never replaced, even with
/// --overwrite), a directory, or an existing file without --overwrite.
void check_export_target(const fs::path& run_dir, const fs::path& out, bool overwrite) {
  std::error_code ec;
  const fs::path run = fs::weakly_canonical(run_dir, ec);
  const fs::path target = fs::weakly_canonical(out, ec);
  const bool exists = fs::exists(target, ec);
  if (fs::is_directory(target, ec)) {
    throw InputError(fmt::format("--out {}: a directory; give the file to write", out.string()));
  }
  const auto [r, t] = std::mismatch(run.begin(), run.end(), target.begin(), target.end());
  if (exists && r == run.end()) {
    throw InputError(
        fmt::format("--out {}: a file of the run in {}; cgdem never writes over a run's own files",
                    out.string(), run_dir.string()));
  }
  if (exists && !overwrite) {
    throw InputError(
        fmt::format("--out {}: the file exists; pass --overwrite to replace it", out.string()));
  }
}

}  // namespace

void add_export_command(CLI::App& app, int& status) {
  struct Options {
    std::string dir;
    std::string format;
    std::string out;
    double strain = -1.0;
    bool overwrite = false;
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
                  "Only the snapshot nearest this strain (default: every snapshot)")
      ->check(in_range(0.0, 1.0));
  cmd->add_flag("--overwrite", o->overwrite, "Replace an existing --out file (never a run's own)");
  cmd->callback([o, &status] {
    const analysis::ExportFormat format = analysis::export_format(o->format);
    check_export_target(o->dir, o->out, o->overwrite);
    const analysis::RunData run = analysis::read_run(o->dir);
    const auto chosen = analysis::export_selection(run, o->strain);
    analysis::write_export(o->out, run, chosen, format);
    fmt::print("export: {} snapshot(s) of {} ({} to strain {:.4g}) -> {}\n", chosen.size(), o->dir,
               o->format, chosen.back().strain, o->out);
    status = kOk;
  });
}

}  // namespace cgdem::cli

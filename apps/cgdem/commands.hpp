#pragma once
/// \file commands.hpp
/// The subcommands of the cgdem front end. Each registers itself on the app
/// and returns the exit status through `status`.

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace cgdem::cli {

/// Exit statuses of the front end.
inline constexpr int kOk = 0;
inline constexpr int kFailure = 1;        ///< the simulation or analysis failed
inline constexpr int kBadInput = 2;       ///< bad configuration or input files
inline constexpr int kOutputError = 3;    ///< output cannot be written (disk full, read-only)
inline constexpr int kFigureError = 4;    ///< the data were written, a figure was not
inline constexpr int kInterrupted = 130;  ///< SIGINT or SIGTERM; resumable

/// The options every study command takes: a config file and --set overrides.
struct ConfigOptions {
  std::string file;
  std::vector<std::string> sets;
};

/// Registers CONFIG and --set on `cmd`, bound to `opts`.
inline void add_config_options(CLI::App* cmd, ConfigOptions& opts) {
  cmd->add_option("config", opts.file, "Configuration file (TOML); defaults when omitted");
  cmd->add_option("--set", opts.sets, "Override a key: --set section.key=value (repeatable)");
}

/// A sample's contact structure as `pack` and `analyze` print it (what sets
/// the modulus); `protocol` empty for none, `seeding` empty or "imported" for none.
inline std::string contact_structure_text(double in_contact_fraction, double contact_gap,
                                          double contacts_per_particle, double median_rest_gap,
                                          std::string_view protocol, std::string_view seeding) {
  std::string made;
  if (!protocol.empty()) {
    made = fmt::format(", protocol {}", protocol);
    if (!seeding.empty() && seeding != "imported") made += fmt::format(" ({} seeding)", seeding);
  }
  return fmt::format(
      "{:.1f} % of the bonds in contact (rest gap < {:g} D), {:.2f} contacts per particle, median "
      "rest gap {:.4f} D{}",
      100.0 * in_contact_fraction, contact_gap, contacts_per_particle, median_rest_gap, made);
}

void add_config_command(CLI::App& app, int& status);
void add_pack_command(CLI::App& app, int& status);
void add_run_command(CLI::App& app, int& status);
void add_bench_command(CLI::App& app, int& status);
void add_analyze_command(CLI::App& app, int& status);
void add_sweep_command(CLI::App& app, int& status);
void add_report_command(CLI::App& app, int& status);
void add_export_command(CLI::App& app, int& status);

}  // namespace cgdem::cli

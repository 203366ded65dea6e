/// cgdem: a discrete element engine for cemented granular materials.
/// The front end parses the command line and hands over to the library.

#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <filesystem>

#include "cgdem/core/error.hpp"
#include "cgdem/version.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"cgdem: discrete element simulation of cemented granular materials"};
  app.set_version_flag("--version", std::string("cgdem ") + cgdem::kVersion);
  app.require_subcommand(1);
  app.footer(
      "Exit status: 0 success; 1 the simulation failed (a blow-up; what was written is kept);\n"
      "2 bad configuration or input; 3 output could not be written; 4 data written but a\n"
      "figure was not; 130 interrupted (a checkpoint was written: continue with --resume).");
  int status = cgdem::cli::kOk;
  cgdem::cli::add_config_command(app, status);
  cgdem::cli::add_pack_command(app, status);
  cgdem::cli::add_run_command(app, status);
  cgdem::cli::add_bench_command(app, status);
  cgdem::cli::add_analyze_command(app, status);
  cgdem::cli::add_sweep_command(app, status);
  cgdem::cli::add_report_command(app, status);
  cgdem::cli::add_export_command(app, status);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : cgdem::cli::kBadInput;
  } catch (const cgdem::ConfigError& e) {
    fmt::print(stderr, "cgdem: configuration error: {}\n", e.what());
    return cgdem::cli::kBadInput;
  } catch (const cgdem::InputError& e) {
    fmt::print(stderr, "cgdem: input error: {}\n", e.what());
    return cgdem::cli::kBadInput;
  } catch (const cgdem::OutputError& e) {
    fmt::print(stderr, "cgdem: output error: {}\n", e.what());
    return cgdem::cli::kOutputError;
  } catch (const std::filesystem::filesystem_error& e) {
    fmt::print(stderr, "cgdem: output error: {}\n", e.what());
    return cgdem::cli::kOutputError;
  } catch (const cgdem::SimulationError& e) {
    fmt::print(stderr, "cgdem: simulation stopped: {}\n", e.what());
    return cgdem::cli::kFailure;
  } catch (const std::exception& e) {
    fmt::print(stderr, "cgdem: error: {}\n", e.what());
    return cgdem::cli::kFailure;
  }
  return status;
}

#pragma once
/// \file figure_script.hpp
/// The figures are drawn by Python scripts (python/plot_*.py, numpy and
/// matplotlib under /usr/bin/python3). One helper finds a script and runs it,
/// for `cgdem analyze` and for the study report.

#include <filesystem>
#include <string>
#include <string_view>

namespace cgdem {

/// python/NAME: `given` if not empty, else $ENV_VAR, else beside the program
/// (installed: ../share/cgdem; in a build tree: python/ or ../python), else
/// in the source tree cgdem was built from. Empty if none exists.
[[nodiscard]] std::filesystem::path find_figure_script(std::string_view name,
                                                       const std::filesystem::path& given,
                                                       const char* env_var);

/// What became of the figures: "written", "skipped" (no script, no Python,
/// or no numpy/matplotlib: the script's exit status 3) or "failed".
struct ScriptOutcome {
  std::string status;
  std::string message;
};

/// Runs `python script arg` (stdout flushed first, the script's output passes
/// through). `name` and `env_var` go into the message when no script is found.
[[nodiscard]] ScriptOutcome run_figure_script(const std::string& python,
                                              const std::filesystem::path& script,
                                              const std::filesystem::path& arg,
                                              std::string_view name, std::string_view env_var);

}  // namespace cgdem

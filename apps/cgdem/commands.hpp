#pragma once
/// \file commands.hpp
/// The subcommands of the cgdem front end. Each registers itself on the app
/// and returns the exit status through `status`.

#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "cgdem/core/threads.hpp"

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

/// A number option's range, checked on its text before conversion: NaN,
/// infinities and values outside [lo, hi] (or not whole, with `whole`) are
/// refused; CLI11 names the option and cgdem exits 2.
inline CLI::Validator in_range(double lo, double hi, bool whole = false) {
  return {[=](std::string& text) -> std::string {
            char* end = nullptr;
            const double v = std::strtod(text.c_str(), &end);
            if (end == text.c_str() || *end != '\0' || !std::isfinite(v)) {
              return "must be a finite number, got '" + text + "'";
            }
            if (whole && v != std::floor(v)) return "must be a whole number, got " + text;
            if (v < lo || v > hi)
              return fmt::format("must lie in [{:g}, {:g}], got {}", lo, hi, text);
            return {};
          },
          fmt::format("in [{:g}, {:g}]", lo, hi)};
}

/// A thread count: 0 (all cores) up to max_threads() of this machine.
inline CLI::Validator thread_count() {
  return {[](std::string& text) -> std::string {
            char* end = nullptr;
            const long long n = std::strtoll(text.c_str(), &end, 10);
            if (end == text.c_str() || *end != '\0')
              return "must be a whole number, got '" + text + "'";
            return threads_problem(n);
          },
          fmt::format("0 to {}", max_threads())};
}

/// A progress line on stderr: redrawn in place on a terminal; in a log (stdout
/// or stderr not a terminal) a plain line at most every kLogInterval and a
/// final one, so that a batch job's log holds lines, not one 100 kB line.
class ProgressLine {
 public:
  static constexpr std::chrono::seconds kLogInterval{15};
  explicit ProgressLine(bool quiet)
      : quiet_(quiet), redraw_(::isatty(STDERR_FILENO) == 1 && ::isatty(STDOUT_FILENO) == 1) {}

  void show(const std::string& text) {
    if (quiet_) return;
    if (redraw_) {
      fmt::print(stderr, "\r{}   ", text);
      drawn_ = true;
      return;
    }
    const auto now = std::chrono::steady_clock::now();
    pending_ = text;
    if (!printed_ || now - last_ >= kLogInterval) {
      fmt::print(stderr, "{}\n", text);
      printed_ = true;
      last_ = now;
      pending_.clear();
    }
  }
  /// Ends the line (a terminal) or prints the last state not yet printed (a log).
  void finish() {
    if (quiet_) return;
    if (redraw_ && drawn_) fmt::print(stderr, "\n");
    if (!redraw_ && !pending_.empty()) fmt::print(stderr, "{}\n", pending_);
    drawn_ = false;
    pending_.clear();
  }

 private:
  bool quiet_;
  bool redraw_;
  bool drawn_ = false;
  bool printed_ = false;
  std::string pending_;
  std::chrono::steady_clock::time_point last_{};
};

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

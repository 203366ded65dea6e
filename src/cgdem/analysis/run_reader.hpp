#pragma once
/// \file run_reader.hpp
/// Reads a run directory written by `cgdem run` (sim/run.hpp) into RunData.
/// Tolerant of partial runs: a missing or truncated file becomes a note in
/// RunData::notes (and empty data), never an exception, so that a run still
/// going, or one that stopped early, can be analysed as far as it got.

#include <cstdint>
#include <filesystem>
#include <string_view>

#include "cgdem/analysis/run_data.hpp"
#include "cgdem/io/snapshot_io.hpp"

namespace cgdem::analysis {

/// Reads config.toml, summary.json, series.csv, breaks.csv and
/// snapshots/index.csv of `dir`. What is missing is noted. The logs are held
/// to what the run recorded, as `cgdem run --resume` holds them: the rows up
/// to its checkpoint's byte counts, and, once the run has ended, the whole
/// files, the breaks of summary.json and its last step. Throws InputError
/// naming the file (and line) if `dir` is not a run directory, a log is not
/// a table of numbers (but for a last line being written) or does not agree.
[[nodiscard]] RunData read_run(const std::filesystem::path& dir);

/// Loads the snapshot of `entry` (step and strain from the index).
[[nodiscard]] Snapshot load_snapshot(const SnapshotEntry& entry);

/// A CSV table as written by cgdem: lines starting with '#' are comments, the
/// first other line is the header, then one row of numbers per line.
struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  ///< complete rows only
  std::size_t dropped_rows = 0;           ///< malformed or partial lines left out
  bool partial_last_line = false;         ///< the last line had no newline (file being written)
  std::size_t first_bad_line = 0;       ///< 1-based line of the first malformed whole row (0: none)
  std::vector<std::uint64_t> row_ends;  ///< byte offset just past each row's newline
  /// Index of `name` in columns, or -1.
  [[nodiscard]] int column(std::string_view name) const;
};

/// Parses `text` (see CsvTable). Numbers only; a row with a field that is not
/// a number, or with the wrong number of fields, is dropped and counted.
[[nodiscard]] CsvTable parse_csv(std::string_view text);

}  // namespace cgdem::analysis

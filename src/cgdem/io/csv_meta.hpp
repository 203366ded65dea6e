#pragma once
/// \file csv_meta.hpp
/// Every CSV file of cgdem starts with its header line, so that
/// pandas.read_csv and numpy.genfromtxt(names=True) read it without options.
/// What it holds, its units and the configuration that made it go into
/// NAME.meta.json beside NAME.csv.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace cgdem {

/// The metadata file of a CSV file: series.csv -> series.meta.json.
[[nodiscard]] std::filesystem::path csv_meta_path(const std::filesystem::path& csv);

/// Writes csv_meta_path(csv) atomically: program, version, file, `description`
/// (one string per line) and the fields of `extra`.
void write_csv_meta(const std::filesystem::path& csv, const std::vector<std::string>& description,
                    const nlohmann::ordered_json& extra = nlohmann::ordered_json::object());

}  // namespace cgdem

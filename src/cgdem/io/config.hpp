#pragma once
/// \file config.hpp
/// Configuration: one TOML file describes a study. Every key has the docs/model.md
/// default; a bare number is in scaled units, a string with a unit is SI.
/// Parsed once, here, into the plain structs of params.hpp.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "cgdem/core/params.hpp"

namespace cgdem {

/// The configuration of docs/model.md with every default.
[[nodiscard]] Config default_config();

/// Reads `path` (empty: defaults only), then applies each "section.key=value"
/// of `overrides` in order, then validates. Throws ConfigError naming the key,
/// the file and the line at fault.
[[nodiscard]] Config load_config(const std::filesystem::path& path,
                                 const std::vector<std::string>& overrides = {});

/// Parses configuration text (as if read from a file called `origin`).
[[nodiscard]] Config parse_config(std::string_view text, std::string_view origin,
                                  const std::vector<std::string>& overrides = {});

/// Checks ranges and relations between keys. Throws ConfigError naming the key.
void validate(const Config& config);

/// The default configuration file, every key with its doc comment.
[[nodiscard]] std::string defaults_toml();

/// The resolved configuration as TOML in scaled units (bare numbers), which
/// parses back to the same Config bit for bit.
[[nodiscard]] std::string resolved_toml(const Config& config);

/// The resolved configuration as a JSON object text (scaled units).
[[nodiscard]] std::string resolved_json(const Config& config);

/// All configuration keys, "section.key", in file order.
[[nodiscard]] std::vector<std::string> config_keys();

/// Name of an option value as it is written in the config file.
[[nodiscard]] std::string_view option_name(BondModulusRule r);
[[nodiscard]] std::string_view option_name(CapHeightRule r);
[[nodiscard]] std::string_view option_name(SelectRule r);
[[nodiscard]] std::string_view option_name(PackingProtocol r);
[[nodiscard]] std::string_view option_name(Seeding r);
[[nodiscard]] std::string_view option_name(ImportCylinder r);
[[nodiscard]] std::string_view option_name(ImportOverlap r);
[[nodiscard]] std::string_view option_name(EndRule r);
[[nodiscard]] std::string_view option_name(SpinSigns r);
[[nodiscard]] std::string_view option_name(ParticleOrder r);

}  // namespace cgdem

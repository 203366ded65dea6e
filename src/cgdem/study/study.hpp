#pragma once
/// \file study.hpp
/// A study (docs/model.md section 7, item 8): a base configuration and the axes to
/// sweep. The study file is a normal cgdem configuration file plus
///
///   [sweep]                       # the cases are the cartesian product
///   "sample.phi" = [0.40, 0.58]   # quoted dotted configuration keys
///   "sample.seed" = [1, 2]        # (unquoted sample.phi = [...] works too)
///
///   [study]                       # optional: what to analyse
///   case_figures = false          # per-case figures of `cgdem analyze`
///   analyze_args = []             # extra arguments of `cgdem analyze`
///
/// Both tables are taken out here (their lines blanked, so that the line
/// numbers of the configuration parser's messages stay right) before the rest
/// goes to io/config. The first axis in the file is the outermost loop.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "cgdem/core/params.hpp"

namespace cgdem::study {

/// One value of a swept key.
struct SweepValue {
  std::string literal;  ///< as a TOML literal for `--set key=literal`
  std::string label;    ///< in case names ("0.40", "1", "platens")
  std::string json;     ///< as a JSON value ("0.4", "1", "\"platens\"", "true")
};

/// One axis of the sweep: a configuration key and its values, in file order.
struct SweepAxis {
  std::string key;         ///< "sample.phi"
  std::string short_name;  ///< "phi" (the full key, dots as '-', if two axes share it)
  std::vector<SweepValue> values;
  int line = 0;  ///< of the key in the study file
};

/// One case: a point of the product of the axes.
struct StudyCase {
  std::string name;                    ///< "phi0.40_seed1", or "base" without axes
  std::vector<std::size_t> index;      ///< value index along each axis
  std::vector<std::string> overrides;  ///< "key=literal", one per axis
};

/// What the [study] table asks for.
struct StudyOptions {
  bool case_figures = false;              ///< run the per-case figures of `cgdem analyze`
  std::vector<std::string> analyze_args;  ///< extra arguments of `cgdem analyze`
};

/// A parsed study.
struct Study {
  std::string origin;                  ///< the file name, for messages
  std::string text;                    ///< the whole study file as given
  std::string base_text;               ///< the configuration part ([sweep], [study] blanked)
  std::vector<std::string> base_sets;  ///< --set overrides for every case (before the axes)
  std::vector<SweepAxis> axes;
  std::vector<StudyCase> cases;
  StudyOptions options;
};

/// Parses study text (as if read from a file called `origin`). Every case's
/// configuration is built and validated here, so a bad value fails before
/// anything runs. Throws ConfigError naming the key, the file and the line.
[[nodiscard]] Study parse_study(std::string_view text, std::string_view origin,
                                const std::vector<std::string>& sets = {});

/// Reads and parses a study file. Throws ConfigError if it cannot be read.
[[nodiscard]] Study load_study(const std::filesystem::path& path,
                               const std::vector<std::string>& sets = {});

/// The resolved configuration of case `c` of `study`.
[[nodiscard]] Config case_config(const Study& study, const StudyCase& c);

/// The swept values of case `c` as a JSON object text {"sample.phi": 0.4, ...}.
[[nodiscard]] std::string case_values_json(const Study& study, const StudyCase& c);

}  // namespace cgdem::study

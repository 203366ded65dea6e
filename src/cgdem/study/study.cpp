#include "cgdem/study/study.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "cgdem/core/error.hpp"
#include "cgdem/io/config.hpp"

namespace cgdem::study {

namespace {

std::string toml_string(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<int>(c));
      continue;
    }
    out += c;
  }
  return out + "\"";
}

/// A name part of a case directory: letters, digits, '.', '-' and '+' only.
std::string sanitize(std::string_view s) {
  std::string out;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '-' || c == '+';
    out += ok ? c : '-';
  }
  return out;
}

[[noreturn]] void fail(std::string_view origin, int line, std::string_view what) {
  throw ConfigError(fmt::format("{}:{}: {}", origin, line, what));
}

int line_of(const toml::node& n) {
  return static_cast<int>(n.source().begin.line);
}

/// The last line of `n` and of everything inside it.
int last_line(const toml::node& n) {
  int last = static_cast<int>(n.source().end.line);
  if (const auto* t = n.as_table()) {
    for (auto&& [k, v] : *t) last = std::max(last, last_line(v));
  } else if (const auto* a = n.as_array()) {
    for (const auto& e : *a) last = std::max(last, last_line(e));
  }
  return last;
}

/// The values of one swept key, from its TOML array.
SweepAxis make_axis(const std::string& key, const toml::node& node, std::string_view origin) {
  SweepAxis axis;
  axis.key = key;
  axis.line = line_of(node);
  const auto keys = config_keys();
  if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
    fail(origin, axis.line, fmt::format("[sweep] \"{}\": unknown configuration key", key));
  }
  const auto* arr = node.as_array();
  if (!arr) fail(origin, axis.line, fmt::format("[sweep] \"{}\": must be a list of values", key));
  if (arr->empty()) fail(origin, axis.line, fmt::format("[sweep] \"{}\": the list is empty", key));
  // Numbers are labelled with the same number of decimals along the axis
  // (0.40, 0.45, ...), so that case names sort and line up.
  int decimals = 0;
  bool exponent = false;
  for (const auto& e : *arr) {
    if (e.is_floating_point()) {
      const std::string s = fmt::format("{}", *e.value<double>());
      if (s.find_first_of("eEn") != std::string::npos) exponent = true;
      const auto dot = s.find('.');
      if (dot != std::string::npos)
        decimals = std::max(decimals, static_cast<int>(s.size() - dot - 1));
    }
  }
  for (const auto& e : *arr) {
    SweepValue v;
    if (e.is_integer()) {
      const auto i = e.as_integer()->get();
      v.literal = fmt::format("{}", i);
      v.json = v.literal;
      v.label = exponent || decimals == 0
                    ? v.literal
                    : fmt::format("{:.{}f}", static_cast<double>(i), decimals);
    } else if (e.is_floating_point()) {
      double d = e.as_floating_point()->get();
      // -0.0 runs as 0.0: one case, not two named clamp_depth0 and clamp_depth-0.
      if (d == 0.0) d = 0.0;
      if (!std::isfinite(d)) {
        fail(origin, line_of(e), fmt::format("[sweep] \"{}\": values must be finite", key));
      }
      std::string s = fmt::format("{}", d);  // shortest text that reads back to the same double
      v.json = s;
      if (s.find_first_of(".eE") == std::string::npos) s += ".0";
      v.literal = s;
      v.label = exponent ? fmt::format("{}", d) : fmt::format("{:.{}f}", d, decimals);
    } else if (e.is_string()) {
      const std::string s = e.as_string()->get();
      v.literal = toml_string(s);
      v.json = json_string(s);
      v.label = sanitize(s);
    } else if (e.is_boolean()) {
      v.literal = e.as_boolean()->get() ? "true" : "false";
      v.json = v.literal;
      v.label = v.literal;
    } else {
      fail(origin, line_of(e),
           fmt::format("[sweep] \"{}\": values must be numbers, strings or booleans", key));
    }
    axis.values.push_back(std::move(v));
  }
  std::set<std::string> seen;
  for (const auto& v : axis.values) {
    if (!seen.insert(v.label).second) {
      fail(origin, axis.line,
           fmt::format("[sweep] \"{}\": the value {} is given twice", key, v.label));
    }
  }
  return axis;
}

/// Flattens [sweep] into (dotted key, array) pairs: `"sample.phi" = [...]`
/// and `sample.phi = [...]` (a nested table in TOML) mean the same.
void flatten(const toml::table& t, const std::string& prefix,
             std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (auto&& [k, v] : t) {
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = v.as_table()) {
      flatten(*sub, key, out);
    } else {
      out.emplace_back(key, &v);
    }
  }
}

void read_options(const toml::table& t, std::string_view origin, StudyOptions& o) {
  for (auto&& [k, v] : t) {
    const std::string key(k.str());
    if (key == "case_figures") {
      if (!v.is_boolean()) fail(origin, line_of(v), "[study] case_figures: must be true or false");
      o.case_figures = v.as_boolean()->get();
    } else if (key == "analyze_args") {
      const auto* a = v.as_array();
      if (!a) fail(origin, line_of(v), "[study] analyze_args: must be a list of strings");
      for (const auto& e : *a) {
        if (!e.is_string())
          fail(origin, line_of(e), "[study] analyze_args: must be a list of strings");
        o.analyze_args.push_back(e.as_string()->get());
      }
    } else {
      fail(origin, line_of(v),
           fmt::format("[study] {}: unknown key (known: case_figures, analyze_args)", key));
    }
  }
}

}  // namespace

namespace {

/// The study's text without its [sweep] and [study] tables (their lines
/// blanked, so that line numbers stay those of the file), checked to parse
/// and to hold neither table any more (they must have been whole).
std::string base_text(std::string_view text, const toml::table& root, std::string_view origin) {
  std::vector<std::string> lines;
  {
    std::string line;
    std::istringstream in{std::string(text)};
    while (std::getline(in, line)) lines.push_back(line);
  }
  for (const char* name : {"sweep", "study"}) {
    const toml::node* n = root.get(name);
    if (n == nullptr) continue;
    for (int l = std::max(1, line_of(*n));
         l <= last_line(*n) && l <= static_cast<int>(lines.size()); ++l)
      lines[static_cast<std::size_t>(l - 1)].clear();
  }
  std::string base;
  for (const auto& l : lines) base += l + "\n";
  try {
    const toml::table rest = toml::parse(std::string_view(base), origin);
    for (const char* name : {"sweep", "study"}) {
      if (rest.contains(name)) {
        fail(origin, line_of(*rest.get(name)),
             fmt::format("[{}] must be written as one table of its own", name));
      }
    }
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}: {} (after taking out [sweep] and [study])", origin,
                                  e.source().begin.line, e.description()));
  }
  return base;
}

/// The axes of [sweep], in the order of their lines.
std::vector<SweepAxis> read_axes(const toml::node& node, std::string_view origin) {
  const auto* t = node.as_table();
  if (!t) fail(origin, line_of(node), "sweep must be a table: [sweep] \"section.key\" = [values]");
  std::vector<std::pair<std::string, const toml::node*>> items;
  flatten(*t, "", items);
  std::stable_sort(items.begin(), items.end(), [](const auto& a, const auto& b) {
    return line_of(*a.second) < line_of(*b.second);
  });
  std::vector<SweepAxis> axes;
  for (const auto& [key, n] : items) axes.push_back(make_axis(key, *n, origin));
  // Short names: the last part of the key, unless two axes share it.
  const auto last_part = [](const std::string& key) { return key.substr(key.rfind('.') + 1); };
  for (auto& a : axes) {
    const auto same = std::count_if(axes.begin(), axes.end(), [&](const SweepAxis& b) {
      return last_part(b.key) == last_part(a.key);
    });
    a.short_name = last_part(a.key);
    if (same > 1) {
      a.short_name = a.key;
      std::replace(a.short_name.begin(), a.short_name.end(), '.', '-');
    }
  }
  return axes;
}

/// The cartesian product of the axes, the first axis outermost, each case
/// named by its values.
std::vector<StudyCase> product(const std::vector<SweepAxis>& axes, std::string_view origin) {
  std::size_t n_cases = 1;
  for (const auto& a : axes) n_cases *= a.values.size();
  std::set<std::string> names;
  std::vector<StudyCase> cases;
  for (std::size_t k = 0; k < n_cases; ++k) {
    StudyCase c;
    c.index.resize(axes.size());
    std::size_t rem = k;
    for (std::size_t a = axes.size(); a-- > 0;) {
      c.index[a] = rem % axes[a].values.size();
      rem /= axes[a].values.size();
    }
    for (std::size_t a = 0; a < axes.size(); ++a) {
      const SweepValue& v = axes[a].values[c.index[a]];
      c.name += (a ? "_" : "") + axes[a].short_name + v.label;
      c.overrides.push_back(axes[a].key + "=" + v.literal);
    }
    if (c.name.empty()) c.name = "base";
    if (!names.insert(c.name).second) {
      throw ConfigError(fmt::format("{}: two cases would share the name {}", origin, c.name));
    }
    cases.push_back(std::move(c));
  }
  return cases;
}

}  // namespace

Study parse_study(std::string_view text, std::string_view origin,
                  const std::vector<std::string>& sets) {
  Study st;
  st.origin = std::string(origin);
  st.text = std::string(text);
  st.base_sets = sets;
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}: {}", origin, e.source().begin.line, e.description()));
  }
  if (const auto* node = root.get("sweep")) st.axes = read_axes(*node, origin);
  if (const auto* node = root.get("study")) {
    const auto* t = node->as_table();
    if (!t) fail(origin, line_of(*node), "study must be a table: [study]");
    read_options(*t, origin, st.options);
  }
  st.base_text = base_text(text, root, origin);
  st.cases = product(st.axes, origin);
  // Every case's configuration must be valid before anything runs.
  for (const auto& c : st.cases) (void)case_config(st, c);
  return st;
}

Study load_study(const std::filesystem::path& path, const std::vector<std::string>& sets) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(fmt::format("{}: cannot open the study file", path.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_study(ss.str(), path.string(), sets);
}

Config case_config(const Study& study, const StudyCase& c) {
  std::vector<std::string> overrides = study.base_sets;
  overrides.insert(overrides.end(), c.overrides.begin(), c.overrides.end());
  try {
    return parse_config(study.base_text, study.origin, overrides);
  } catch (const ConfigError& e) {
    // Name the swept key and its line when a swept value is at fault.
    const std::string what = e.what();
    for (std::size_t a = 0; a < study.axes.size(); ++a) {
      if (what.find("--set " + c.overrides[a]) != std::string::npos) {
        throw ConfigError(fmt::format("{}:{}: [sweep] \"{}\" = {} (case {}): {}", study.origin,
                                      study.axes[a].line, study.axes[a].key,
                                      study.axes[a].values[c.index[a]].literal, c.name, what));
      }
    }
    if (study.axes.empty()) throw;
    throw ConfigError(fmt::format("case {}: {}", c.name, what));
  }
}

std::string case_values_json(const Study& study, const StudyCase& c) {
  std::string out = "{";
  for (std::size_t a = 0; a < study.axes.size(); ++a) {
    out += fmt::format("{}{}: {}", a ? ", " : "", json_string(study.axes[a].key),
                       study.axes[a].values[c.index[a]].json);
  }
  return out + "}";
}

}  // namespace cgdem::study

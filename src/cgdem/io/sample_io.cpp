#include "cgdem/io/sample_io.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <unordered_map>

#include "cgdem/core/error.hpp"
#include "cgdem/io/atomic_file.hpp"
#include "cgdem/io/config.hpp"
#include "cgdem/io/csv_meta.hpp"
#include "cgdem/io/json_text.hpp"
#include "cgdem/law/griffith.hpp"
#include "cgdem/version.hpp"

namespace cgdem {

SampleStats sample_stats(const Sample& s) {
  SampleStats st;
  const auto& p = s.particles;
  st.n_particles = p.size();
  st.n_bonds = s.bonds.size();
  double vol = 0.0;
  double sum_d = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    vol += std::numbers::pi / 6.0 * p.diameter[i] * p.diameter[i] * p.diameter[i];
    sum_d += p.diameter[i];
  }
  st.packing_fraction = vol / s.cylinder.volume();
  if (p.size() == 0) return st;
  st.mean_diameter = sum_d / static_cast<double>(p.size());
  double var_d = 0.0;
  for (double d : p.diameter) var_d += (d - st.mean_diameter) * (d - st.mean_diameter);
  st.std_diameter = std::sqrt(var_d / static_cast<double>(p.size()));
  constexpr std::size_t n_bins = std::size(SampleStats::kGapEdges) - 1;
  st.rest_gap_counts.assign(n_bins, 0);
  std::vector<int> z(p.size(), 0);
  std::vector<double> gaps;
  gaps.reserve(s.bonds.size());
  for (const auto& b : s.bonds) {
    ++z[b.i];
    ++z[b.j];
    gaps.push_back(b.rest_gap);
    if (b.rest_gap < SampleStats::kContactGap) ++st.bonds_in_contact;
    const auto* e = std::upper_bound(std::begin(SampleStats::kGapEdges),
                                     std::end(SampleStats::kGapEdges), b.rest_gap);
    const auto k = static_cast<std::size_t>(e - std::begin(SampleStats::kGapEdges));
    // Below the first edge or at or beyond the last: the outer bins take them.
    ++st.rest_gap_counts[std::clamp<std::size_t>(k, 1, n_bins) - 1];
  }
  if (!gaps.empty()) {
    std::sort(gaps.begin(), gaps.end());
    st.min_rest_gap = gaps.front();
    st.max_overlap = std::max(0.0, -st.min_rest_gap);
    const std::size_t m = gaps.size() / 2;
    st.median_rest_gap = gaps.size() % 2 ? gaps[m] : 0.5 * (gaps[m - 1] + gaps[m]);
    st.bonds_in_contact_fraction =
        static_cast<double>(st.bonds_in_contact) / static_cast<double>(gaps.size());
  }
  st.contacts_per_particle =
      2.0 * static_cast<double>(st.bonds_in_contact) / static_cast<double>(p.size());
  double mean = 0.0;
  for (int v : z) mean += v;
  mean /= static_cast<double>(p.size());
  double var = 0.0;
  for (int v : z) var += (v - mean) * (v - mean);
  st.mean_bonds_per_particle = mean;
  st.std_bonds_per_particle = std::sqrt(var / static_cast<double>(p.size()));
  return st;
}

namespace {

/// The files of a sample, written into `dir` (a staging directory).
void write_sample_files(const std::filesystem::path& dir, const Sample& s, const Config& config,
                        const std::string& extra_json) {
  const auto& p = s.particles;
  std::string csv;
  csv.reserve(p.size() * 96);
  csv += "id,x,y,z,diameter\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& r = p.position[i];
    csv +=
        fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g}\n", p.id[i], r.x, r.y, r.z, p.diameter[i]);
  }
  write_file_atomic(dir / "particles.csv", csv);
  write_csv_meta(dir / "particles.csv",
                 {fmt::format("cgdem sample: bead ids, centres and diameters in scaled units (D = "
                              "{} m); cylinder axis z, bottom z = 0",
                              config.units.length_m)});

  std::string bcsv;
  bcsv.reserve(s.bonds.size() * 40);
  bcsv += "i,j,rest_gap\n";
  for (const auto& b : s.bonds) {
    bcsv += fmt::format("{},{},{:.17g}\n", p.id[b.i], p.id[b.j], b.rest_gap);
  }
  write_file_atomic(dir / "bonds.csv", bcsv);
  write_csv_meta(dir / "bonds.csv",
                 {"cgdem bonds: particle ids (of particles.csv) and rest gap delta_0 in D"});

  const SampleStats st = sample_stats(s);
  nlohmann::ordered_json j;
  j["program"] = "cgdem";
  j["version"] = kVersion;
  j["units"] = "scaled (D = 1, m = 1, k_n^glass = 1)";
  j["n_particles"] = st.n_particles;
  j["packing_fraction"] = st.packing_fraction;
  j["target_packing_fraction"] = s.target_packing_fraction;
  j["seed"] = s.seed;
  j["n_bonds"] = st.n_bonds;
  j["mean_bonds_per_particle"] = st.mean_bonds_per_particle;
  j["std_bonds_per_particle"] = st.std_bonds_per_particle;
  j["bond_cutoff"] = s.bond_cutoff;
  j["radius"] = s.cylinder.radius;
  j["height"] = s.cylinder.height;
  j["mean_diameter"] = st.mean_diameter;
  j["std_diameter"] = st.std_diameter;
  j["max_overlap"] = st.max_overlap;
  // The packing protocol and seeding made the sample; an imported packing has none.
  const bool generated = s.target_packing_fraction > 0.0;
  j["protocol"] = generated ? option_name(config.sample.protocol) : "imported";
  j["seeding"] = generated ? option_name(config.sample.seeding) : "imported";
  j["contact_gap"] = SampleStats::kContactGap;
  j["bonds_in_contact"] = st.bonds_in_contact;
  j["bonds_in_contact_fraction"] = st.bonds_in_contact_fraction;
  j["contacts_per_particle"] = st.contacts_per_particle;
  j["min_rest_gap"] = st.min_rest_gap;
  j["median_rest_gap"] = st.median_rest_gap;
  j["rest_gap_histogram"] = {{"edges", std::vector<double>(std::begin(SampleStats::kGapEdges),
                                                           std::end(SampleStats::kGapEdges))},
                             {"counts", st.rest_gap_counts}};
  const auto extra = nlohmann::ordered_json::parse(extra_json);
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
  j["config"] = nlohmann::ordered_json::parse(resolved_json(config));
  write_file_atomic(dir / "sample.json", json_text(j));
}

}  // namespace

void write_sample(const std::filesystem::path& dir, const Sample& s, const Config& config,
                  const std::string& extra_json) {
  namespace fs = std::filesystem;
  // All or nothing: the files go to a staging directory first, so that a
  // failure (disk full, a path JSON cannot hold) leaves no half sample; a
  // sample is whole once its sample.json, moved in last, exists.
  fs::create_directories(dir);
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().filename().string().starts_with(".sample.tmp.")) fs::remove_all(e.path(), ec);
  }
  const fs::path stage = dir / fmt::format(".sample.tmp.{}", ::getpid());
  try {
    fs::create_directories(stage);
    write_sample_files(stage, s, config, extra_json);
    fs::remove(dir / "sample.json");  // a replaced sample is not whole while its files move
    for (const char* f :
         {"particles.csv", "particles.meta.json", "bonds.csv", "bonds.meta.json", "sample.json"}) {
      fs::rename(stage / f, dir / f);
    }
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(stage, ec);
    throw OutputError(fmt::format("cannot write the sample in {}: {}", dir.string(), e.what()));
  } catch (...) {
    fs::remove_all(stage, ec);
    throw;
  }
  fs::remove_all(stage, ec);
}

namespace {

/// Splits a CSV data line into numbers; throws InputError naming file:line.
std::vector<double> parse_numbers(std::string_view line, std::size_t expected,
                                  const std::string& where) {
  std::vector<double> out;
  std::size_t pos = 0;
  while (pos <= line.size()) {
    std::size_t comma = line.find(',', pos);
    if (comma == std::string_view::npos) comma = line.size();
    std::string_view field = line.substr(pos, comma - pos);
    while (!field.empty() && field.front() == ' ') field.remove_prefix(1);
    while (!field.empty() && (field.back() == ' ' || field.back() == '\r')) field.remove_suffix(1);
    double v = 0.0;
    const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
    if (ec != std::errc{} || end != field.data() + field.size() || !std::isfinite(v)) {
      throw InputError(fmt::format("{}: '{}' is not a number", where, field));
    }
    out.push_back(v);
    pos = comma + 1;
  }
  if (out.size() != expected) {
    throw InputError(fmt::format("{}: expected {} columns, found {}", where, expected, out.size()));
  }
  return out;
}

/// A particle id read as a number: a non-negative integer below 2^32.
bool is_index(double v) {
  return v >= 0.0 && v < 4294967295.0 && v == std::floor(v);
}

/// The largest overlap (in D) a bond's rest gap may record: generated samples
/// have none, an imported one accepted with its overlaps less than a diameter.
constexpr double kMaxRestOverlap = 1.0;

template <class F>
void for_data_lines(const std::filesystem::path& path, std::string_view header, F&& f) {
  const std::string text = read_file(path);
  // Every writer ends its lines: a last line without one is a cut file.
  if (!text.empty() && text.back() != '\n') {
    throw InputError(fmt::format("{}: the last line is cut (no end of line): the file is truncated",
                                 path.string()));
  }
  std::istringstream in(text);
  std::string line;
  std::size_t n = 0;
  bool seen_header = false;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!seen_header) {
      if (line != header) {
        throw InputError(fmt::format("{}:{}: expected the header '{}'", path.string(), n, header));
      }
      seen_header = true;
      continue;
    }
    f(line, fmt::format("{}:{}", path.string(), n));
  }
  if (!seen_header) throw InputError(fmt::format("{}: no header '{}'", path.string(), header));
}

}  // namespace

namespace {

/// The counts sample.json promises (checked against the files once read).
struct SampleCounts {
  std::uint64_t particles = 0, bonds = 0;
};

/// sample.json: the cylinder, the cutoff, the target, the seed, the counts.
SampleCounts read_meta(const std::filesystem::path& dir, Sample& s) {
  const auto meta = nlohmann::json::parse(read_file(dir / "sample.json"), nullptr, false);
  if (meta.is_discarded()) throw InputError((dir / "sample.json").string() + ": not valid JSON");
  const std::string meta_name = (dir / "sample.json").string();
  auto number = [&](const char* key, double lo, double hi) {
    const auto it = meta.find(key);
    if (it == meta.end() || !it->is_number() || !std::isfinite(it->get<double>()) ||
        it->get<double>() < lo || it->get<double>() > hi) {
      throw InputError(
          fmt::format("{}: field '{}' must be a number in [{:g}, {:g}]", meta_name, key, lo, hi));
    }
    return it->get<double>();
  };
  auto count = [&](const char* key) {
    const auto it = meta.find(key);
    if (it == meta.end() || !it->is_number_unsigned()) {
      throw InputError(
          fmt::format("{}: field '{}' must be a non-negative integer", meta_name, key));
    }
    return it->get<std::uint64_t>();
  };
  s.cylinder.radius = number("radius", 1e-6, 1e6);
  s.cylinder.height = number("height", 1e-6, 1e6);
  s.bond_cutoff = number("bond_cutoff", 0.0, 10.0);
  s.target_packing_fraction = number("target_packing_fraction", 0.0, 1.0);
  s.seed = count("seed");
  return {count("n_particles"), count("n_bonds")};
}

/// particles.csv into s.particles; returns the index of every id.
std::unordered_map<std::uint32_t, std::uint32_t> read_particles(const std::filesystem::path& dir,
                                                                Sample& s) {
  std::unordered_map<std::uint32_t, std::uint32_t> index;
  for_data_lines(dir / "particles.csv", "id,x,y,z,diameter",
                 [&](std::string_view line, const std::string& where) {
                   const auto v = parse_numbers(line, 5, where);
                   if (!(v[4] >= 0.1 && v[4] <= 10.0)) {
                     throw InputError(where + ": diameter must lie in [0.1, 10] D");
                   }
                   for (int q = 1; q <= 3; ++q) {
                     if (std::abs(v[q]) > 1e6) throw InputError(where + ": position beyond 1e6 D");
                   }
                   if (!is_index(v[0])) throw InputError(where + ": id must be an integer id");
                   const auto pid = static_cast<std::uint32_t>(v[0]);
                   if (!index.emplace(pid, static_cast<std::uint32_t>(s.particles.size())).second) {
                     throw InputError(fmt::format("{}: duplicate id {}", where, pid));
                   }
                   s.particles.add(pid, {v[1], v[2], v[3]}, v[4]);
                 });
  return index;
}

/// bonds.csv into s.bonds, sorted by (i, j), each bonded pair once.
void read_bonds(const std::filesystem::path& dir,
                const std::unordered_map<std::uint32_t, std::uint32_t>& index,
                const MaterialParams& material, const BondParams& bond, Sample& s) {
  for_data_lines(
      dir / "bonds.csv", "i,j,rest_gap", [&](std::string_view line, const std::string& where) {
        const auto v = parse_numbers(line, 3, where);
        if (!is_index(v[0]) || !is_index(v[1])) {
          throw InputError(where + ": i and j must be integer particle ids");
        }
        // A rest gap lies between the overlap tolerance and the cutoff.
        if (!(v[2] >= -kMaxRestOverlap && v[2] <= s.bond_cutoff + 1e-9)) {
          throw InputError(fmt::format("{}: rest gap {} D outside [-{}, bond_cutoff = {}] D", where,
                                       v[2], kMaxRestOverlap, s.bond_cutoff));
        }
        const auto a = index.find(static_cast<std::uint32_t>(v[0]));
        const auto b = index.find(static_cast<std::uint32_t>(v[1]));
        if (a == index.end() || b == index.end() || a->second == b->second) {
          throw InputError(where + ": bond between unknown or identical particles");
        }
        Bond bd;
        bd.i = std::min(a->second, b->second);
        bd.j = std::max(a->second, b->second);
        bd.rest_gap = v[2];
        bd.length = bond_length(bd.rest_gap, s.particles.diameter[bd.i], s.particles.diameter[bd.j],
                                material.bond_diameter, bond.cap_height);
        s.bonds.push_back(bd);
      });
  std::sort(s.bonds.begin(), s.bonds.end(),
            [](const Bond& x, const Bond& y) { return x.i != y.i ? x.i < y.i : x.j < y.j; });
  for (std::size_t k = 1; k < s.bonds.size(); ++k) {
    if (s.bonds[k].i == s.bonds[k - 1].i && s.bonds[k].j == s.bonds[k - 1].j) {
      throw InputError(fmt::format("{}: particles {} and {} are bonded twice",
                                   (dir / "bonds.csv").string(), s.particles.id[s.bonds[k].i],
                                   s.particles.id[s.bonds[k].j]));
    }
  }
}

}  // namespace

Sample read_sample(const std::filesystem::path& dir, const MaterialParams& material,
                   const BondParams& bond) {
  Sample s;
  const SampleCounts n = read_meta(dir, s);
  read_bonds(dir, read_particles(dir, s), material, bond, s);
  if (s.particles.size() != n.particles || s.bonds.size() != n.bonds) {
    throw InputError(fmt::format(
        "{}: {} particles and {} bonds read, sample.json says {} and {}: a file is truncated or "
        "belongs to another sample",
        dir.string(), s.particles.size(), s.bonds.size(), n.particles, n.bonds));
  }
  return s;
}

}  // namespace cgdem

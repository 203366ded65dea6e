#include "cgdem/prepare/import.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "cgdem/core/error.hpp"
#include "cgdem/core/rng.hpp"
#include "cgdem/io/atomic_file.hpp"
#include "cgdem/io/csv_meta.hpp"
#include "cgdem/prepare/cylinder.hpp"

namespace cgdem {

namespace {

constexpr std::array<std::string_view, 4> kColumns{"x", "y", "z", "diameter"};
constexpr double kMinImportDiameter = 0.1;  ///< in D
constexpr double kMaxImportDiameter = 10.0;
constexpr double kMaxImportCoordinate = 1e6;

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t pos = 0;
  for (;;) {
    const std::size_t comma = line.find(',', pos);
    out.push_back(trim(line.substr(pos, comma == std::string_view::npos ? comma : comma - pos)));
    if (comma == std::string_view::npos) return out;
    pos = comma + 1;
  }
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

/// One column of the header: which quantity (index into kColumns) and the SI
/// value of its unit, if it has one.
struct Column {
  std::size_t quantity = 0;
  std::optional<double> unit_m;
  bool radius = false;  ///< a "radius" column, in place of "diameter"
};

/// Parses the header "x,y,z,diameter", each name optionally followed by a
/// length unit in brackets ("x [mm]"); columns may come in any order.
std::vector<Column> parse_header(std::string_view line, const std::string& where) {
  const auto fields = split(line);
  std::vector<Column> cols;
  std::array<bool, kColumns.size()> seen{};
  for (const std::string_view field : fields) {
    std::string_view name = field;
    std::optional<double> unit_m;
    if (const std::size_t open = field.find('['); open != std::string_view::npos) {
      const std::size_t close = field.find(']', open);
      if (close == std::string_view::npos || !trim(field.substr(close + 1)).empty()) {
        throw InputError(
            fmt::format("{}: bad column '{}': write a unit as 'name [unit]'", where, field));
      }
      name = trim(field.substr(0, open));
      const std::string_view unit = trim(field.substr(open + 1, close - open - 1));
      Quantity q;
      try {
        q = parse_quantity("1 " + std::string(unit));
      } catch (const std::invalid_argument& e) {
        throw InputError(fmt::format("{}: bad unit in column '{}': {}", where, field, e.what()));
      }
      if (q.dimension != Dimension::length) {
        throw InputError(fmt::format("{}: the unit '{}' of column '{}' is a {}, not a length",
                                     where, unit, name, dimension_name(q.dimension)));
      }
      unit_m = q.value_si;
    }
    const std::string key = lower(name);
    const bool radius = key == "radius";
    const auto it = std::find(kColumns.begin(), kColumns.end(), radius ? "diameter" : key);
    if (it == kColumns.end()) {
      throw InputError(
          fmt::format("{}: unknown column '{}' (expected the header "
                      "'x,y,z,diameter' or 'x,y,z,radius', optionally with units: "
                      "'x [mm],...')",
                      where, name));
    }
    const auto q = static_cast<std::size_t>(it - kColumns.begin());
    if (seen[q]) {
      throw InputError(fmt::format("{}: column '{}' given twice{}", where, name,
                                   q == 3 ? " (give a diameter or a radius, not both)" : ""));
    }
    seen[q] = true;
    cols.push_back({q, unit_m, radius});
  }
  for (std::size_t q = 0; q < kColumns.size(); ++q) {
    if (!seen[q]) {
      throw InputError(
          fmt::format("{}: missing column '{}' (expected the header "
                      "'x,y,z,diameter' or 'x,y,z,radius')",
                      where, q == 3 ? "diameter' or 'radius" : kColumns[q]));
    }
  }
  // A unit on one column only applies to all; otherwise every column needs one.
  const auto with_unit =
      std::count_if(cols.begin(), cols.end(), [](const Column& c) { return c.unit_m.has_value(); });
  if (with_unit == 1) {
    const auto one = std::find_if(cols.begin(), cols.end(),
                                  [](const Column& c) { return c.unit_m.has_value(); });
    for (auto& c : cols) c.unit_m = one->unit_m;
  } else if (with_unit != 0 && with_unit != static_cast<long>(cols.size())) {
    throw InputError(fmt::format(
        "{}: give a unit on every column or on one only (which then applies to all)", where));
  }
  return cols;
}

double parse_number(std::string_view field, std::string_view column, const std::string& where) {
  std::string_view s = field;
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc{} || end != s.data() + s.size() || !std::isfinite(v)) {
    throw InputError(fmt::format("{}: {} '{}' is not a finite number", where, column, field));
  }
  return v;
}

/// A circle of the x-y plane.
struct Circle {
  double x = 0.0;
  double y = 0.0;
  double r = 0.0;
  [[nodiscard]] bool holds(const Vec3& p) const {
    return std::hypot(p.x - x, p.y - y) <= r * (1.0 + 1e-12) + 1e-12;
  }
};

Circle circle_of(const Vec3& a, const Vec3& b) {
  return {0.5 * (a.x + b.x), 0.5 * (a.y + b.y), 0.5 * std::hypot(a.x - b.x, a.y - b.y)};
}

/// The circle through three points; for (nearly) collinear ones, the circle
/// on the farthest two.
Circle circle_of(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double bx = b.x - a.x, by = b.y - a.y, cx = c.x - a.x, cy = c.y - a.y;
  const double d = 2.0 * (bx * cy - by * cx);
  const double b2 = bx * bx + by * by, c2 = cx * cx + cy * cy;
  if (std::abs(d) < 1e-12 * std::max({b2, c2, 1e-300})) {
    Circle best = circle_of(a, b);
    for (const Circle& o : {circle_of(a, c), circle_of(b, c)}) {
      if (o.r > best.r) best = o;
    }
    return best;
  }
  const double ux = (cy * b2 - by * c2) / d;
  const double uy = (bx * c2 - cx * b2) / d;
  return {a.x + ux, a.y + uy, std::hypot(ux, uy)};
}

/// The smallest circle holding every centre's x-y position (Welzl's
/// incremental algorithm). Its expected O(N) needs points in random order: a
/// file sorted by radius made it O(N^3), so they are shuffled first, by the
/// portable generator with a fixed seed (the same circle, bit for bit, every time).
Circle enclosing_circle(std::vector<Vec3> p) {
  constexpr std::uint64_t kShuffleSeed = 0x5eed'c1c1eULL;
  Rng rng(kShuffleSeed);
  for (std::size_t i = p.size(); i > 1; --i) {
    std::swap(p[i - 1], p[static_cast<std::size_t>(rng.next() % i)]);
  }
  Circle c{p[0].x, p[0].y, 0.0};
  for (std::size_t i = 1; i < p.size(); ++i) {
    if (c.holds(p[i])) continue;
    c = {p[i].x, p[i].y, 0.0};
    for (std::size_t j = 0; j < i; ++j) {
      if (c.holds(p[j])) continue;
      c = circle_of(p[i], p[j]);
      for (std::size_t k = 0; k < j; ++k) {
        if (!c.holds(p[k])) c = circle_of(p[i], p[j], p[k]);
      }
    }
  }
  return c;
}

}  // namespace

Particles read_packing_csv(const std::filesystem::path& path, const UnitSystem& units) {
  const std::string text = read_file(path);
  std::istringstream in(text);
  std::string line;
  std::size_t line_no = 0;
  std::vector<Column> cols;
  Particles out;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string_view content = trim(line);
    if (content.empty() || content.front() == '#') continue;
    const std::string where = fmt::format("{}:{}", path.string(), line_no);
    if (cols.empty()) {
      cols = parse_header(content, where);
      continue;
    }
    const auto fields = split(content);
    if (fields.size() != cols.size()) {
      throw InputError(fmt::format("{}: expected {} values (x, y, z, diameter), found {}", where,
                                   cols.size(), fields.size()));
    }
    std::array<double, kColumns.size()> v{};
    std::array<std::string_view, kColumns.size()> raw{};
    for (std::size_t c = 0; c < cols.size(); ++c) {
      double value = parse_number(fields[c], kColumns[cols[c].quantity], where);
      if (cols[c].unit_m) value = units.to_scaled(value * *cols[c].unit_m, Dimension::length);
      if (cols[c].radius) value *= 2.0;
      v[cols[c].quantity] = value;
      raw[cols[c].quantity] = fields[c];
    }
    if (!(v[3] > 0.0)) {
      throw InputError(fmt::format("{}: the diameter must be positive (found {})", where, raw[3]));
    }
    // The engine's cell list and time step assume beads of about the unit
    // size: a bead far outside it is a unit mistake, not a packing.
    if (v[3] < kMinImportDiameter || v[3] > kMaxImportDiameter) {
      throw InputError(fmt::format(
          "{}: diameter {} is {:.4g} D, outside [{}, {}] D; the length unit D is units.length = "
          "{} m (set it to the mean bead diameter of the packing)",
          where, raw[3], v[3], kMinImportDiameter, kMaxImportDiameter, units.length_m));
    }
    for (std::size_t q = 0; q < 3; ++q) {
      if (std::abs(v[q]) > kMaxImportCoordinate) {
        throw InputError(fmt::format("{}: {} = {} is {:.4g} D from the origin, beyond {:g} D",
                                     where, kColumns[q], raw[q], v[q], kMaxImportCoordinate));
      }
    }
    if (out.size() >= 0xFFFFFFFFu) throw InputError(where + ": too many beads");
    out.add(static_cast<std::uint32_t>(out.size()), {v[0], v[1], v[2]}, v[3]);
  }
  if (cols.empty()) {
    throw InputError(fmt::format("{}:{}: no header line 'x,y,z,diameter'", path.string(), line_no));
  }
  if (out.size() == 0) {
    throw InputError(fmt::format("{}:{}: no beads after the header", path.string(), line_no));
  }
  return out;
}

void write_packing_csv(const std::filesystem::path& path, const Particles& particles) {
  std::string csv;
  csv.reserve(particles.size() * 80 + 100);
  csv += "x,y,z,diameter\n";
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const Vec3& r = particles.position[i];
    csv += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g}\n", r.x, r.y, r.z, particles.diameter[i]);
  }
  write_file_atomic(path, csv);
  write_csv_meta(path, {"cgdem packing: bead centres and diameters in scaled units (D = 1)"});
}

Cylinder place_imported(Particles& particles, SelectRule rule) {
  if (particles.size() == 0) throw InputError("an imported packing without beads");
  const Circle axis = enclosing_circle(particles.position);
  double bottom = particles.position[0].z;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    bottom = std::min(bottom, particles.position[i].z - 0.5 * particles.diameter[i]);
  }
  const Vec3 shift{-axis.x, -axis.y, -bottom};
  Cylinder c{0.0, 0.0};
  for (std::size_t i = 0; i < particles.size(); ++i) {
    Vec3& r = particles.position[i];
    r += shift;
    c.height = std::max(c.height, r.z + 0.5 * particles.diameter[i]);
  }
  c.radius = rule == SelectRule::centre ? axis.r : surface_radius(particles);
  // A single bead, or beads on the axis: no radius from the centres.
  if (c.radius <= 0.0) c.radius = 0.5 * particles.diameter[0];
  return c;
}

void place_in_cylinder(Particles& particles, const Cylinder& cylinder, const Vec3& origin,
                       SelectRule rule) {
  for (auto& r : particles.position) r -= origin;
  cut_cylinder(particles, cylinder, rule);
}

}  // namespace cgdem

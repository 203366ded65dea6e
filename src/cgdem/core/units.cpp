#include "cgdem/core/units.hpp"

#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cgdem {

std::string_view dimension_name(Dimension d) {
  switch (d) {
    case Dimension::dimensionless:
      return "dimensionless";
    case Dimension::length:
      return "length";
    case Dimension::mass:
      return "mass";
    case Dimension::time:
      return "time";
    case Dimension::velocity:
      return "velocity";
    case Dimension::stiffness:
      return "stiffness or surface energy (N/m = J/m^2)";
    case Dimension::stress:
      return "stress";
    case Dimension::energy:
      return "energy";
    case Dimension::damping:
      return "damping (kg/s)";
  }
  return "?";
}

double UnitSystem::unit(Dimension d) const {
  const double time_s = std::sqrt(mass_kg / stiffness_n_per_m);
  switch (d) {
    case Dimension::dimensionless:
      return 1.0;
    case Dimension::length:
      return length_m;
    case Dimension::mass:
      return mass_kg;
    case Dimension::time:
      return time_s;
    case Dimension::velocity:
      return length_m / time_s;
    case Dimension::stiffness:
      return stiffness_n_per_m;
    case Dimension::stress:
      return stiffness_n_per_m / length_m;
    case Dimension::energy:
      return stiffness_n_per_m * length_m * length_m;
    case Dimension::damping:
      return mass_kg / time_s;
  }
  return 1.0;
}

namespace {

struct UnitEntry {
  std::string_view name;
  double factor;  // SI value of one of this unit
  Dimension dimension;
};

constexpr std::array kUnits{
    UnitEntry{"m", 1.0, Dimension::length},       UnitEntry{"cm", 1e-2, Dimension::length},
    UnitEntry{"mm", 1e-3, Dimension::length},     UnitEntry{"um", 1e-6, Dimension::length},
    UnitEntry{"µm", 1e-6, Dimension::length},     UnitEntry{"nm", 1e-9, Dimension::length},
    UnitEntry{"kg", 1.0, Dimension::mass},        UnitEntry{"g", 1e-3, Dimension::mass},
    UnitEntry{"mg", 1e-6, Dimension::mass},       UnitEntry{"ug", 1e-9, Dimension::mass},
    UnitEntry{"µg", 1e-9, Dimension::mass},       UnitEntry{"s", 1.0, Dimension::time},
    UnitEntry{"ms", 1e-3, Dimension::time},       UnitEntry{"us", 1e-6, Dimension::time},
    UnitEntry{"µs", 1e-6, Dimension::time},       UnitEntry{"ns", 1e-9, Dimension::time},
    UnitEntry{"m/s", 1.0, Dimension::velocity},   UnitEntry{"mm/s", 1e-3, Dimension::velocity},
    UnitEntry{"um/s", 1e-6, Dimension::velocity}, UnitEntry{"µm/s", 1e-6, Dimension::velocity},
    UnitEntry{"N/m", 1.0, Dimension::stiffness},  UnitEntry{"kN/m", 1e3, Dimension::stiffness},
    UnitEntry{"MN/m", 1e6, Dimension::stiffness}, UnitEntry{"J/m^2", 1.0, Dimension::stiffness},
    UnitEntry{"J/m2", 1.0, Dimension::stiffness}, UnitEntry{"mJ/m^2", 1e-3, Dimension::stiffness},
    UnitEntry{"Pa", 1.0, Dimension::stress},      UnitEntry{"kPa", 1e3, Dimension::stress},
    UnitEntry{"MPa", 1e6, Dimension::stress},     UnitEntry{"GPa", 1e9, Dimension::stress},
    UnitEntry{"J", 1.0, Dimension::energy},       UnitEntry{"mJ", 1e-3, Dimension::energy},
    UnitEntry{"uJ", 1e-6, Dimension::energy},     UnitEntry{"kg/s", 1.0, Dimension::damping},
    UnitEntry{"g/s", 1e-3, Dimension::damping},
};

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

}  // namespace

Quantity parse_quantity(std::string_view text) {
  const std::string_view s = trim(text);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec == std::errc::result_out_of_range) {
    throw std::invalid_argument("'" + std::string(text) +
                                "' is beyond the range of a double-precision number");
  }
  if (ec != std::errc{} || end == s.data()) {
    throw std::invalid_argument("'" + std::string(text) + "' does not start with a number");
  }
  const std::string_view unit = trim(std::string_view(end, s.data() + s.size() - end));
  if (unit.empty()) {
    throw std::invalid_argument("'" + std::string(text) +
                                "' has no unit (write a bare number for scaled units)");
  }
  for (const auto& u : kUnits) {
    if (u.name == unit) return Quantity{value * u.factor, u.dimension};
  }
  std::string known;
  for (const auto& u : kUnits) known += (known.empty() ? "" : ", ") + std::string(u.name);
  throw std::invalid_argument("unknown unit '" + std::string(unit) + "' (known: " + known + ")");
}

}  // namespace cgdem

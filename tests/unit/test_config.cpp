// Configuration: defaults from docs/model.md, SI and scaled values, overrides, and
// a clear error naming the key for every kind of bad input.

#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <cmath>
#include <exception>
#include <fstream>
#include <string>

#include "cgdem/core/error.hpp"
#include "cgdem/io/config.hpp"
#include "support.hpp"

namespace cgdem {
namespace {

using test::near;

std::string error_of(std::string_view text, const std::vector<std::string>& sets = {}) {
  try {
    (void)parse_config(text, "study.toml", sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, DefaultsAreTheMaterialTableOfModelMd) {
  const Config c = default_config();
  // docs/model.md section 1 gives the scaled values to 5 significant digits.
  EXPECT_TRUE(near(c.sample.radius, 21.005 / 2, 1e-4));
  EXPECT_TRUE(near(c.sample.height, 29.418, 1e-4));
  EXPECT_TRUE(near(c.material.bond_diameter, 0.37531, 1e-4));
  EXPECT_TRUE(near(c.material.bond_normal_stiffness, 0.1, 1e-12));
  EXPECT_TRUE(near(c.material.bond_tangential_stiffness, 0.0055556, 1e-4));
  EXPECT_TRUE(near(c.material.glass_normal_stiffness, 1.0, 1e-12));
  EXPECT_TRUE(near(c.material.glass_tangential_stiffness, 0.056424, 1e-4));
  EXPECT_TRUE(near(c.material.surface_energy, 1.2153e-4, 1e-4));
  EXPECT_TRUE(near(c.loading.velocity, 1e-4, 1e-3));  // 46.4 mm/s / 463.96 m/s
  EXPECT_EQ(c.bond.modulus_rule, BondModulusRule::material);
  EXPECT_TRUE(near(c.bond.modulus, 1.8e6 / 286.71e6, 1e-4));
  EXPECT_EQ(c.sample.phi, 0.58);
  EXPECT_EQ(c.sample.bond_cutoff, 0.1);
  EXPECT_EQ(c.loading.final_strain, 0.30);
  EXPECT_EQ(c.run.threads, 0);
}

TEST(Config, BareNumberIsScaledAndStringIsSi) {
  const Config a = parse_config("[sample]\nradius = 10.5\n", "a.toml");
  EXPECT_EQ(a.sample.radius, 10.5);
  const Config b = parse_config("[sample]\nradius = \"2.11 mm\"\n", "b.toml");
  EXPECT_TRUE(near(b.sample.radius, 2.11e-3 / 200.9e-6, 1e-14));
  const Config c = parse_config("[material]\nbond_normal_stiffness = \"5.76 kN/m\"\n", "c.toml");
  EXPECT_TRUE(near(c.material.bond_normal_stiffness, 0.1, 1e-14));
}

TEST(Config, SetOverridesTheFile) {
  const Config c = parse_config(
      "[sample]\nphi = 0.4\n", "a.toml",
      {"sample.phi=0.45", "loading.velocity=\"4.64 mm/s\"", "bond.modulus=from-stiffness"});
  EXPECT_EQ(c.sample.phi, 0.45);
  EXPECT_TRUE(near(c.loading.velocity, 1e-5, 1e-3));
  EXPECT_EQ(c.bond.modulus_rule, BondModulusRule::from_stiffness);
}

TEST(Config, StiffnessRatioSetsTheGlass) {
  const Config c = parse_config("[material]\nstiffness_ratio = 20\n", "a.toml");
  EXPECT_TRUE(near(c.material.glass_normal_stiffness, 2.0, 1e-14));
  EXPECT_TRUE(near(c.material.glass_tangential_stiffness, 2.0 * 0.0564236, 1e-5));
}

TEST(Config, ResolvedTomlRoundTripsBitForBit) {
  const Config c = parse_config(
      "[sample]\nphi = 0.4123\nradius = \"1.7 mm\"\n[bond]\nmodulus = "
      "\"2.5 MPa\"\n",
      "a.toml");
  const std::string text = resolved_toml(c);
  const Config d = parse_config(text, "resolved.toml");
  EXPECT_EQ(resolved_toml(d), text);
  EXPECT_EQ(d.sample.radius, c.sample.radius);
  EXPECT_EQ(d.bond.modulus, c.bond.modulus);
}

TEST(Config, DefaultsFileParsesToTheDefaults) {
  const Config c = parse_config(defaults_toml(), "defaults.toml");
  EXPECT_EQ(resolved_toml(c), resolved_toml(default_config()));
}

TEST(Config, UnknownKeyNamesKeyFileAndLine) {
  const std::string e = error_of("[sample]\nphi = 0.5\nphii = 0.5\n");
  EXPECT_NE(e.find("sample.phii"), std::string::npos) << e;
  EXPECT_NE(e.find("study.toml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(Config, UnknownSectionIsAnError) {
  const std::string e = error_of("[smaple]\nphi = 0.5\n");
  EXPECT_NE(e.find("smaple"), std::string::npos) << e;
}

TEST(Config, WrongTypeNamesTheKey) {
  const std::string e = error_of("[sample]\nseed = 1.5\n");
  EXPECT_NE(e.find("sample.seed"), std::string::npos) << e;
  EXPECT_NE(e.find("integer"), std::string::npos) << e;
  EXPECT_NE(error_of("[output]\nvtk = 1\n").find("output.vtk"), std::string::npos);
  EXPECT_NE(error_of("[sample]\nphi = [0.5]\n").find("sample.phi"), std::string::npos);
}

TEST(Config, BadUnitNamesTheKey) {
  const std::string e = error_of("[sample]\nradius = \"2.11 kg\"\n");
  EXPECT_NE(e.find("sample.radius"), std::string::npos) << e;
  EXPECT_NE(e.find("bad unit"), std::string::npos) << e;
  const std::string f = error_of("[sample]\nradius = \"2.11 parsecs\"\n");
  EXPECT_NE(f.find("unknown unit"), std::string::npos) << f;
  EXPECT_NE(error_of("[sample]\nradius = \"two mm\"\n").find("sample.radius"), std::string::npos);
}

TEST(Config, OutOfRangeNamesTheKey) {
  const std::string e = error_of("[sample]\nphi = 0.9\n");
  EXPECT_NE(e.find("sample.phi"), std::string::npos) << e;
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  EXPECT_NE(error_of("[loading]\nvelocity = -1e-4\n").find("loading.velocity"), std::string::npos);
  EXPECT_NE(error_of("[run]\nthreads = -2\n").find("run.threads"), std::string::npos);
  EXPECT_NE(error_of("[loading]\nclamp_depth = 20\n").find("loading.clamp_depth"),
            std::string::npos);
}

TEST(Config, BadChoiceListsTheOptions) {
  const std::string e = error_of("[loading]\nends = \"glue\"\n");
  EXPECT_NE(e.find("loading.ends"), std::string::npos) << e;
  EXPECT_NE(e.find("platens"), std::string::npos) << e;
}

TEST(Config, SyntaxErrorGivesFileAndLine) {
  const std::string e = error_of("[sample]\nphi = = 0.5\n");
  EXPECT_NE(e.find("study.toml:2"), std::string::npos) << e;
}

TEST(Config, BadSetIsAnError) {
  EXPECT_NE(error_of("", {"sample.nope=1"}).find("sample.nope"), std::string::npos);
  EXPECT_NE(error_of("", {"sample.phi"}).find("section.key=value"), std::string::npos);
  EXPECT_NE(error_of("", {"sample.phi=2"}).find("--set sample.phi=2"), std::string::npos);
}

TEST(Units, DerivedUnitsOfModelMd) {
  const UnitSystem u;
  // docs/model.md section 1 quotes them to 5 significant digits.
  EXPECT_TRUE(near(u.unit(Dimension::time), 4.330e-7, 1e-3));
  EXPECT_TRUE(near(u.unit(Dimension::velocity), 463.96, 1e-4));
  EXPECT_TRUE(near(u.unit(Dimension::stress), 286.71e6, 1e-4));
  EXPECT_TRUE(near(u.unit(Dimension::energy), 2.3248e-3, 1e-4));
}

TEST(Units, ParseQuantity) {
  EXPECT_TRUE(near(parse_quantity("4.22 mm").value_si, 4.22e-3, 1e-15));
  EXPECT_EQ(parse_quantity("4.22 mm").dimension, Dimension::length);
  EXPECT_TRUE(near(parse_quantity("7 J/m^2").value_si, 7.0, 1e-15));
  EXPECT_TRUE(near(parse_quantity("46.4mm/s").value_si, 0.0464, 1e-15));
  EXPECT_THROW((void)parse_quantity("4.22"), std::invalid_argument);
  EXPECT_THROW((void)parse_quantity("mm"), std::invalid_argument);
  EXPECT_THROW((void)parse_quantity("4 furlongs"), std::invalid_argument);
}

}  // namespace
}  // namespace cgdem

namespace cgdem {
namespace {

TEST(Config, StructDefaultsAreTheSchemaDefaults) {
  // The initializers of core/params.hpp restate the schema's defaults; the
  // resolved TOML prints every key to 17 digits, so this is equality to the bit.
  EXPECT_EQ(resolved_toml(Config{}), resolved_toml(default_config()));
}

/// The numbers of a resolved value: the value itself, or an array's elements
/// (empty for a string or a boolean).
std::vector<double> numbers_of(const toml::node& n) {
  std::vector<double> out;
  if (const auto* a = n.as_array()) {
    for (const toml::node& e : *a) out.push_back(e.value<double>().value_or(std::nan("")));
  } else if (n.is_number()) {
    out.push_back(*n.value<double>());
  }
  return out;
}

TEST(Config, TheReadmeTableStatesTheSchemaDefaults) {
  // Every row "| `key`[, `key`...] | `value`[, `value`...] | ..." of the
  // README's key table: each value, set with --set, resolves to the default
  // (numbers to the 5 digits the table prints).
  std::ifstream in(std::string(CGDEM_SOURCE_DIR) + "/README.md");
  std::string line;
  const toml::table defaults = toml::parse(resolved_toml(default_config()));
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.rfind("| `", 0) != 0) continue;
    const auto cell_end = line.find(" | ", 2);
    const auto value_end = line.find(" | ", cell_end + 3);
    if (cell_end == std::string::npos || value_end == std::string::npos) continue;
    const auto items = [](std::string cell) {
      std::vector<std::string> out;
      for (auto a = cell.find('`'); a != std::string::npos; a = cell.find('`', a)) {
        const auto b = cell.find('`', a + 1);
        out.push_back(cell.substr(a + 1, b - a - 1));
        a = b + 1;
      }
      return out;
    };
    const auto keys = items(line.substr(2, cell_end - 2));
    const auto values = items(line.substr(cell_end + 3, value_end - cell_end - 3));
    if (keys.empty() || keys[0].find('.') == std::string::npos) continue;
    ASSERT_EQ(keys.size(), values.size()) << line;
    for (std::size_t k = 0; k < keys.size(); ++k) {
      SCOPED_TRACE(keys[k] + " = " + values[k]);
      const toml::table mine =
          toml::parse(resolved_toml(parse_config("", "README", {keys[k] + "=" + values[k]})));
      const toml::node* got = mine.at_path(keys[k]).node();
      const toml::node* want = defaults.at_path(keys[k]).node();
      ASSERT_TRUE(got && want);
      const auto a = numbers_of(*got), b = numbers_of(*want);
      if (b.empty()) {  // a string or a boolean
        EXPECT_EQ(got->value<std::string>(), want->value<std::string>());
        EXPECT_EQ(got->value<bool>(), want->value<bool>());
      } else {
        ASSERT_EQ(a.size(), b.size());
        for (std::size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(near(a[i], b[i], 1e-4, 1e-12));
      }
      ++rows;
    }
  }
  EXPECT_EQ(rows, static_cast<int>(config_keys().size()));
}

/// The values every key is walked with: the edges where ranges are forgotten.
const char* const kExtremes[] = {"0", "-1", "nan", "1e300", "\"wrong\""};

TEST(Config, EveryKeyAtAnExtremeIsAcceptedOrRefusedNamingIt) {
  // A key without a range let 1e300 (bond.modulus, material.damping) or a
  // misspelt name through to a run that broke every bond or blew up.
  for (const std::string& key : config_keys()) {
    for (const char* value : kExtremes) {
      const std::string set = key + "=" + value;
      try {
        (void)parse_config("", "walk", {set});
      } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << set << ": " << e.what();
      } catch (const std::exception& e) {
        ADD_FAILURE() << set << ": not a ConfigError: " << e.what();
      }
    }
  }
  // The ones that slipped through before.
  for (const char* set :
       {"bond.modulus=1e300", "sample.seed=9300000000000000000", "sample.box_margin=1e300"}) {
    EXPECT_THROW((void)parse_config("", "walk", {set}), ConfigError) << set;
  }
  EXPECT_THROW((void)parse_config("[foo]\n", "walk"), ConfigError);  // an empty unknown section
  try {
    (void)parse_config("", "walk", {"sample.seed=9300000000000000000"});
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cgdem

// Study files (study/study.hpp): the [sweep] table, case names, the
// configuration of each case, and errors that name the key and the line.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cgdem/core/error.hpp"
#include "cgdem/io/atomic_file.hpp"
#include "cgdem/io/config.hpp"
#include "cgdem/study/study.hpp"

namespace cgdem::study {
namespace {

/// The message of the ConfigError that `f` throws ("" if none).
template <class F>
std::string config_error(F f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Study, TheCasesAreTheProductInFileOrder) {
  const Study s = parse_study(
      "[sample]\nradius = 3.0\n\n[sweep]\n\"sample.seed\" = [1, 2]\n\"sample.phi\" = [0.40, 0.45, "
      "0.5]\n\n"
      "[loading]\nfinal_strain = 0.01\n",
      "study.toml");
  ASSERT_EQ(s.axes.size(), 2u);
  EXPECT_EQ(s.axes[0].key, "sample.seed");  // file order, not alphabetical
  ASSERT_EQ(s.cases.size(), 6u);
  EXPECT_EQ(s.cases[0].name, "seed1_phi0.40");
  EXPECT_EQ(s.cases[1].name, "seed1_phi0.45");
  EXPECT_EQ(s.cases[5].name, "seed2_phi0.50");
  const Config c = case_config(s, s.cases[4]);
  EXPECT_EQ(c.sample.seed, 2u);
  EXPECT_EQ(c.sample.phi, 0.45);
  EXPECT_EQ(c.loading.final_strain, 0.01);  // the sections after [sweep] still count
  EXPECT_EQ(c.sample.radius, 3.0);
  EXPECT_EQ(case_values_json(s, s.cases[4]), "{\"sample.seed\": 2, \"sample.phi\": 0.45}");
}

TEST(Study, UnquotedKeysAndStudyOptions) {
  const Study s = parse_study(
      "[sweep]\nsample.phi = [0.58]\nloading.ends = [\"clamped\", \"platens\"]\n"
      "[study]\ncase_figures = true\nanalyze_args = [\"--windows\", \"10\"]\n",
      "s.toml");
  ASSERT_EQ(s.cases.size(), 2u);
  EXPECT_EQ(s.cases[1].name, "phi0.58_endsplatens");
  EXPECT_EQ(case_config(s, s.cases[1]).loading.ends, EndRule::platens);
  EXPECT_TRUE(s.options.case_figures);
  ASSERT_EQ(s.options.analyze_args.size(), 2u);
  EXPECT_EQ(s.options.analyze_args[1], "10");
}

TEST(Study, WithoutSweepOneBaseCase) {
  const Study s = parse_study("[sample]\nphi = 0.5\n", "s.toml");
  ASSERT_EQ(s.cases.size(), 1u);
  EXPECT_EQ(s.cases[0].name, "base");
  EXPECT_EQ(case_config(s, s.cases[0]).sample.phi, 0.5);
}

TEST(Study, SetOverridesEveryCaseAndTheAxesWin) {
  const Study s = parse_study("[sweep]\n\"sample.phi\" = [0.4, 0.5]\n", "s.toml",
                              {"loading.final_strain=0.02", "sample.phi=0.3"});
  EXPECT_EQ(case_config(s, s.cases[1]).loading.final_strain, 0.02);
  EXPECT_EQ(case_config(s, s.cases[1]).sample.phi, 0.5);
}

TEST(Study, BadSweepKeysAreNamedWithTheirLine) {
  auto msg = config_error([] {
    (void)parse_study("[sample]\nphi = 0.5\n[sweep]\n\"sample.phii\" = [1, 2]\n", "st.toml");
  });
  EXPECT_NE(msg.find("sample.phii"), std::string::npos) << msg;
  EXPECT_NE(msg.find("st.toml:4"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown configuration key"), std::string::npos) << msg;

  msg = config_error([] { (void)parse_study("[sweep]\n\"sample.phi\" = 0.5\n", "st.toml"); });
  EXPECT_NE(msg.find("must be a list"), std::string::npos) << msg;
  msg = config_error([] { (void)parse_study("[sweep]\n\"sample.phi\" = []\n", "st.toml"); });
  EXPECT_NE(msg.find("empty"), std::string::npos) << msg;
  msg =
      config_error([] { (void)parse_study("[sweep]\n\"sample.phi\" = [0.4, 0.4]\n", "st.toml"); });
  EXPECT_NE(msg.find("twice"), std::string::npos) << msg;
}

TEST(Study, BadSweepValuesNameTheKeyAndTheCase) {
  const auto msg = config_error(
      [] { (void)parse_study("\n[sweep]\n\"sample.phi\" = [0.4, 0.95]\n", "st.toml"); });
  EXPECT_NE(msg.find("st.toml:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sample.phi"), std::string::npos) << msg;
  EXPECT_NE(msg.find("phi0.95"), std::string::npos) << msg;
  const auto type =
      config_error([] { (void)parse_study("[sweep]\n\"sample.seed\" = [1.5]\n", "st.toml"); });
  EXPECT_NE(type.find("sample.seed"), std::string::npos) << type;
}

TEST(Study, ConfigErrorsKeepTheirLineNumbers) {
  // The [sweep] lines are blanked, not removed: the bad key after it is still on line 6.
  const auto msg = config_error([] {
    (void)parse_study("[sweep]\n\"sample.phi\" = [\n  0.4,\n  0.5]\n[sample]\nradiuss = 3\n",
                      "st.toml");
  });
  EXPECT_NE(msg.find("st.toml:6"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sample.radiuss"), std::string::npos) << msg;
  const auto opt = config_error([] { (void)parse_study("[study]\nfigures = true\n", "st.toml"); });
  EXPECT_NE(opt.find("[study] figures"), std::string::npos) << opt;
}

}  // namespace
}  // namespace cgdem::study

namespace cgdem {
namespace {

TEST(Examples, EveryExampleFileIsAValidConfigurationOrStudy) {
  // The examples are documentation a user runs: each must load, every case
  // of a study must resolve to a valid configuration.
  std::size_t n = 0;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(CGDEM_SOURCE_DIR) + "/examples")) {
    if (e.path().extension() != ".toml") continue;
    ++n;
    const std::string text = read_file(e.path());
    if (text.find("[sweep]") != std::string::npos) {
      const study::Study s = study::load_study(e.path());
      EXPECT_FALSE(s.cases.empty()) << e.path();
      for (const auto& c : s.cases) EXPECT_NO_THROW(validate(study::case_config(s, c))) << e.path();
    } else {
      EXPECT_NO_THROW(validate(load_config(e.path()))) << e.path();
    }
  }
  EXPECT_GE(n, 4u);
}

}  // namespace
}  // namespace cgdem

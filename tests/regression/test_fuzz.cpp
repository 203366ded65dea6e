// A fixed-seed fuzz suite over every file cgdem reads: configurations,
// packings, samples and checkpoints, mutated by truncations, bit flips,
// NaN/inf and huge numbers, wrong types, and lost, doubled or swapped lines.
// Every case must either be read or be refused with an InputError or
// ConfigError (exit 2 on the command line); anything else, a crash included,
// fails. The numbers of cases and outcomes are printed.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "cgdem/core/error.hpp"
#include "cgdem/io/atomic_file.hpp"
#include "cgdem/io/config.hpp"
#include "cgdem/io/sample_io.hpp"
#include "cgdem/prepare/import.hpp"
#include "cgdem/sim/run.hpp"
#include "small_run.hpp"

namespace cgdem {
namespace {

namespace fs = std::filesystem;

/// Mutations of a text or binary file; each draws from `rng`.
class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  std::string operator()(const std::string& in) {
    if (in.empty()) return in;
    switch (pick(9)) {
      case 0:
        return in.substr(0, pick(in.size()));  // truncation
      case 1: {                                // bit flip
        std::string s = in;
        s[pick(s.size())] ^= static_cast<char>(1 << pick(8));
        return s;
      }
      case 2:
        return replace_number(in, "nan");
      case 3:
        return replace_number(in, pick(2) ? "inf" : "-inf");
      case 4:
        return replace_number(in, pick(2) ? "1e308" : "-1e300");
      case 5:
        return replace_number(in, pick(2) ? "\"text\"" : "18446744073709551616");
      case 6:
        return edit_lines(in, 0);  // a line lost
      case 7:
        return edit_lines(in, 1);  // a line doubled
      default:
        return edit_lines(in, 2);  // two lines swapped
    }
  }
  std::size_t pick(std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_);
  }

 private:
  /// Replaces one number of the text (a run of digits, signs, dots, exponents).
  std::string replace_number(const std::string& in, const std::string& with) {
    std::vector<std::pair<std::size_t, std::size_t>> spans;
    for (std::size_t k = 0; k < in.size();) {
      if (std::isdigit(static_cast<unsigned char>(in[k]))) {
        std::size_t e = k;
        while (e < in.size() && (std::isdigit(static_cast<unsigned char>(in[e])) || in[e] == '.' ||
                                 in[e] == 'e' || in[e] == 'E' || in[e] == '-' || in[e] == '+')) {
          ++e;
        }
        spans.emplace_back(k, e - k);
        k = e;
      } else {
        ++k;
      }
    }
    if (spans.empty()) return in;
    const auto [at, len] = spans[pick(spans.size())];
    return in.substr(0, at) + with + in.substr(at + len);
  }
  std::string edit_lines(const std::string& in, int how) {
    std::vector<std::string> lines;
    std::size_t pos = 0;
    while (pos < in.size()) {
      const std::size_t e = in.find('\n', pos);
      const std::size_t end = e == std::string::npos ? in.size() : e + 1;
      lines.push_back(in.substr(pos, end - pos));
      pos = end;
    }
    if (lines.size() < 2) return in;
    const std::size_t a = pick(lines.size()), b = pick(lines.size());
    if (how == 0) lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(a));
    if (how == 1) lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(a), lines[a]);
    if (how == 2) std::swap(lines[a], lines[b]);
    std::string out;
    for (const auto& l : lines) out += l;
    return out;
  }
  std::mt19937_64 rng_;
};

struct Tally {
  int cases = 0, read = 0, refused = 0;
  std::map<std::string, int> by_kind;
};

/// Runs `read` on a mutated input; an exception other than the two input
/// errors fails the test.
void attempt(Tally& t, const std::string& what, const std::function<void()>& read) {
  ++t.cases;
  try {
    read();
    ++t.read;
  } catch (const InputError&) {
    ++t.refused;
    ++t.by_kind[what];
  } catch (const ConfigError&) {
    ++t.refused;
    ++t.by_kind[what];
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": unexpected " << typeid(e).name() << ": " << e.what();
  }
}

class Fuzz : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    base_ = test::scratch("fuzz_base_" + std::to_string(::getpid()));
    const Config c =
        test::small_config({"loading.final_strain=0.003", "output.checkpoint_interval=0.001"});
    RunOptions o;
    o.dir = base_;
    (void)run_compression(c, prepare_sample(c), o);
  }
  static fs::path base_;
};
fs::path Fuzz::base_;

TEST_F(Fuzz, SamplesAreReadOrRefused) {
  const Config c = test::small_config();
  Mutator mutate(20261221);
  Tally t;
  const fs::path dir = test::scratch("fuzz_sample");
  for (int k = 0; k < 240; ++k) {
    fs::remove_all(dir);
    fs::copy(base_ / "sample", dir, fs::copy_options::recursive);
    const char* file = std::array{"bonds.csv", "particles.csv", "sample.json"}[mutate.pick(3)];
    write_file_atomic(dir / file, mutate(read_file(base_ / "sample" / file)));
    attempt(t, file, [&] { (void)read_sample(dir, c.material, c.bond); });
  }
  std::printf("samples: %d cases, %d read, %d refused (bonds %d, particles %d, sample.json %d)\n",
              t.cases, t.read, t.refused, t.by_kind["bonds.csv"], t.by_kind["particles.csv"],
              t.by_kind["sample.json"]);
  EXPECT_GT(t.refused, t.cases / 2);  // most mutations break a file; some (a swap) do not
}

TEST_F(Fuzz, CheckpointsAreReadOrRefused) {
  Mutator mutate(7);
  Tally t;
  const fs::path dir = test::scratch("fuzz_checkpoint");
  const std::string good = read_file(base_ / "checkpoint.bin");
  int unchanged = 0;
  for (int k = 0; k < 160; ++k) {
    fs::remove_all(dir);
    fs::copy(base_, dir, fs::copy_options::recursive);
    fs::remove(dir / "summary.json");
    const std::string bad = mutate(good);
    unchanged += bad == good ? 1 : 0;
    write_file_atomic(dir / "checkpoint.bin", bad);
    RunOptions o;
    o.dir = dir;
    o.stop_after_steps = 1;
    attempt(t, "checkpoint", [&] { (void)resume_compression(o); });
  }
  std::printf("checkpoints: %d cases, %d read (%d unchanged by the mutation), %d refused\n",
              t.cases, t.read, unchanged, t.refused);
  // The checksum refuses every change.
  EXPECT_EQ(t.read, unchanged);
}

TEST_F(Fuzz, ConfigurationsAndPackingsAreReadOrRefused) {
  Mutator mutate(42);
  Tally t;
  const std::string toml = read_file(base_ / "config.toml");
  for (int k = 0; k < 200; ++k) {
    const std::string text = mutate(toml);
    attempt(t, "config", [&] {
      const Config c = parse_config(text, "fuzz.toml", {});
      validate(c);
    });
  }
  // A packing file: the sample's particles as x,y,z,diameter.
  std::string packing = "x,y,z,diameter\n";
  const std::string particles = read_file(base_ / "sample" / "particles.csv");
  std::size_t pos = particles.find("\n0,");
  while (pos != std::string::npos && pos + 1 < particles.size()) {
    const std::size_t e = particles.find('\n', pos + 1);
    const std::string line = particles.substr(pos + 1, e - pos - 1);
    packing += line.substr(line.find(',') + 1) + "\n";
    pos = e;
  }
  const fs::path file = test::scratch("fuzz_packing.csv");
  for (int k = 0; k < 200; ++k) {
    write_file_atomic(file, mutate(packing));
    attempt(t, "packing", [&] {
      Config c = test::small_config({"sample.from=\"" + file.string() + "\""});
      (void)prepare_sample(c);
    });
  }
  std::printf(
      "configurations and packings: %d cases, %d read, %d refused (config %d, packing %d)\n",
      t.cases, t.read, t.refused, t.by_kind["config"], t.by_kind["packing"]);
  EXPECT_GT(t.by_kind["config"], 0);
  EXPECT_GT(t.by_kind["packing"], 0);
}

}  // namespace
}  // namespace cgdem

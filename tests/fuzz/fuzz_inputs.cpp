// A libFuzzer harness over the readers of cgdem's input files, run on demand:
//
//   cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCGDEM_FUZZ=ON
//   ninja -C build-fuzz cgdem_fuzz_inputs
//   build-fuzz/tests/fuzz/cgdem_fuzz_inputs -max_total_time=60 corpus/
//
// The first byte chooses the reader (configuration, packing CSV, sample
// directory); the rest is the file. Each input must be read or refused with
// InputError or ConfigError; any other exception aborts, and AddressSanitizer
// reports memory errors.

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "cgdem/core/error.hpp"
#include "cgdem/io/atomic_file.hpp"
#include "cgdem/io/config.hpp"
#include "cgdem/io/sample_io.hpp"
#include "cgdem/prepare/import.hpp"

namespace {

const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("cgdem_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

void read_one(std::uint8_t which, const std::string& text) {
  const cgdem::Config c = cgdem::default_config();
  switch (which % 3) {
    case 0: {
      const cgdem::Config parsed = cgdem::parse_config(text, "fuzz.toml", {});
      cgdem::validate(parsed);
      break;
    }
    case 1: {
      cgdem::write_file_atomic(scratch() / "packing.csv", text);
      (void)cgdem::read_packing_csv(scratch() / "packing.csv", c.units);
      break;
    }
    default: {
      // Three files separated by form feeds: sample.json, particles.csv, bonds.csv.
      const std::size_t a = text.find('\f');
      const std::size_t b = a == std::string::npos ? a : text.find('\f', a + 1);
      if (b == std::string::npos) return;
      cgdem::write_file_atomic(scratch() / "sample.json", text.substr(0, a));
      cgdem::write_file_atomic(scratch() / "particles.csv", text.substr(a + 1, b - a - 1));
      cgdem::write_file_atomic(scratch() / "bonds.csv", text.substr(b + 1));
      (void)cgdem::read_sample(scratch(), c.material, c.bond);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  try {
    read_one(data[0], std::string(reinterpret_cast<const char*>(data + 1), size - 1));
  } catch (const cgdem::InputError&) {
  } catch (const cgdem::ConfigError&) {
  }
  return 0;
}

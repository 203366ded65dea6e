#pragma once
// Runs the cgdem program as a user does: its exit status and its messages.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "cgdem/io/atomic_file.hpp"

namespace cgdem::test {

struct CliResult {
  int status;
  std::string err;
  std::string out;
};

/// `env` goes before the program: variables (OMP_THREAD_LIMIT=1) or a
/// wrapper (timeout 60) for what would hang.
inline CliResult cgdem_cli(const std::string& args, const std::string& env = "") {
  // Names of this process: CTest runs the tests in parallel.
  const auto dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid());
  const auto out = dir / ("cgdem_cli_out_" + tag + ".txt");
  const auto err = dir / ("cgdem_cli_err_" + tag + ".txt");
  const std::string cmd = (env.empty() ? "" : env + " ") + std::string(CGDEM_BINARY) + " " + args +
                          " >" + out.string() + " 2>" + err.string();
  const int raw = std::system(cmd.c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, read_file(err), read_file(out)};
}

}  // namespace cgdem::test

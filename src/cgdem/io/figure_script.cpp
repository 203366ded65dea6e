#include "cgdem/io/figure_script.hpp"

#include <fmt/format.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

namespace cgdem {

namespace fs = std::filesystem;

namespace {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

fs::path find_figure_script(std::string_view name, const fs::path& given, const char* env_var) {
  if (!given.empty()) return given;
  if (const char* env = std::getenv(env_var)) return env;
  std::vector<fs::path> candidates;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path d = exe.parent_path();
    candidates.push_back(d / ".." / "share" / "cgdem" / name);
    candidates.push_back(d / "python" / name);
    candidates.push_back(d / ".." / "python" / name);
  }
  // src/cgdem/io/figure_script.cpp -> <source>/python/NAME
  const fs::path self = __FILE__;
  candidates.push_back(self.parent_path().parent_path().parent_path().parent_path() / "python" /
                       name);
  for (const auto& c : candidates) {
    if (fs::exists(c, ec)) return fs::weakly_canonical(c, ec);
  }
  return {};
}

ScriptOutcome run_figure_script(const std::string& python, const fs::path& script,
                                const fs::path& arg, std::string_view name,
                                std::string_view env_var) {
  std::error_code ec;
  if (script.empty()) {
    return {"skipped", fmt::format("python/{} not found (set {})", name, env_var)};
  }
  if (!fs::exists(python, ec)) {
    return {"skipped", python + " not found: figures skipped (the data files are complete)"};
  }
  const std::string cmd =
      shell_quote(python) + " " + shell_quote(script.string()) + " " + shell_quote(arg.string());
  std::fflush(stdout);
  const int rc = std::system(cmd.c_str());
  const int code = rc == -1 ? -1 : (WIFEXITED(rc) ? WEXITSTATUS(rc) : 128);
  if (code == 0) return {"written", "by " + script.string()};
  if (code == 3) {
    return {"skipped",
            python + " has no numpy/matplotlib: figures skipped (the data files are complete)"};
  }
  return {"failed", fmt::format("{} exited with status {} (its messages are above); the data "
                                "files are written",
                                script.string(), code)};
}

}  // namespace cgdem

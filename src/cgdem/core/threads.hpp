#pragma once
/// \file threads.hpp
/// The bound on thread counts: run.threads and every command's --threads.

#include <algorithm>
#include <string>
#include <thread>

namespace cgdem {

/// Threads per core a run or a command may ask for: more only oversubscribe
/// the machine, and thousands exhaust the OpenMP runtime's thread stacks.
inline constexpr int kThreadsPerCore = 4;

/// The cores of this machine as the standard library sees them (at least 1).
inline int machine_cores() {
  return static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
}

/// The most threads a run or a command may use on this machine.
inline int max_threads() {
  return kThreadsPerCore * machine_cores();
}

/// Why `n` threads are refused, or empty if they are allowed (0: all cores).
inline std::string threads_problem(long long n) {
  if (n >= 0 && n <= max_threads()) return {};
  return "must lie in [0, " + std::to_string(max_threads()) + "] (0: all cores; at most " +
         std::to_string(kThreadsPerCore) + " per core of this machine's " +
         std::to_string(machine_cores()) + "), got " + std::to_string(n);
}

}  // namespace cgdem

#include "cgdem/study/mpi_sweep.hpp"

#include <fmt/format.h>
#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <thread>
#include <vector>

namespace cgdem::study {

namespace {

constexpr int kTagRequest = 1;  ///< worker -> 0: int, kWantWork or kLeaving
constexpr int kTagAssign = 2;   ///< 0 -> worker: long long, a case index or -1 (no more)
constexpr int kWantWork = 0;
constexpr int kLeaving = 1;

bool interrupted(const CaseRunOptions& o) {
  return o.interrupt && *o.interrupt;
}

/// Rank 0's share: it hands the pending cases out, one at a time, to every
/// rank that asks, while a thread of its own runs cases too; it returns
/// once every other rank has left.
SweepCounts serve_cases(const Study& study, const std::filesystem::path& out,
                        const std::vector<std::size_t>& pending, int ranks,
                        const CaseRunOptions& options) {
  SweepCounts mine;
  std::atomic<std::size_t> next{0};
  auto take = [&]() -> long long {
    if (interrupted(options)) return -1;
    const std::size_t k = next.fetch_add(1);
    return k < pending.size() ? static_cast<long long>(pending[k]) : -1;
  };
  std::exception_ptr local_error;
  std::thread local([&] {  // (only the main thread calls MPI)
    try {
      mine = run_cases(
          study, out,
          [&]() -> std::optional<std::size_t> {
            const long long i = take();
            if (i < 0) return std::nullopt;
            return static_cast<std::size_t>(i);
          },
          1, options);
    } catch (...) {
      local_error = std::current_exception();
    }
  });
  int active = ranks - 1;
  while (active > 0) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, kTagRequest, MPI_COMM_WORLD, &flag, &st);
    if (!flag) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    int msg = 0;
    MPI_Recv(&msg, 1, MPI_INT, st.MPI_SOURCE, kTagRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (msg == kLeaving) {
      --active;
      continue;
    }
    long long i = take();
    MPI_Send(&i, 1, MPI_LONG_LONG, st.MPI_SOURCE, kTagAssign, MPI_COMM_WORLD);
  }
  local.join();
  if (local_error) {
    try {
      std::rethrow_exception(local_error);
    } catch (const std::exception& e) {
      if (options.log) options.log(fmt::format("rank 0: error: {}", e.what()));
    }
    ++mine.interrupted;
  }
  return mine;
}

/// Another rank's share: it asks rank 0 for a case, runs it, and asks again
/// until there are none (or it is interrupted or fails), then leaves.
SweepCounts work_cases(const Study& study, const std::filesystem::path& out, int rank,
                       const CaseRunOptions& options) {
  SweepCounts mine;
  for (;;) {
    if (interrupted(options)) break;
    int msg = kWantWork;
    MPI_Send(&msg, 1, MPI_INT, 0, kTagRequest, MPI_COMM_WORLD);
    long long i = -1;
    MPI_Recv(&i, 1, MPI_LONG_LONG, 0, kTagAssign, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (i < 0) break;
    try {
      const CaseOutcome o = run_case(study, study.cases[static_cast<std::size_t>(i)], out, options);
      (o == CaseOutcome::complete ? mine.complete
       : o == CaseOutcome::failed ? mine.failed
                                  : mine.interrupted)++;
    } catch (const std::exception& e) {
      if (options.log) options.log(fmt::format("rank {}: error: {}", rank, e.what()));
      ++mine.interrupted;
      break;
    }
  }
  int msg = kLeaving;
  MPI_Send(&msg, 1, MPI_INT, 0, kTagRequest, MPI_COMM_WORLD);
  return mine;
}

/// Threads per rank: `threads`, or the node's cores shared by its ranks.
int threads_per_rank(int threads) {
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  int on_node = 1;
  MPI_Comm_size(node, &on_node);
  MPI_Comm_free(&node);
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return threads > 0 ? threads : std::max(1, cores / std::max(1, on_node));
}

}  // namespace

MpiSweepResult run_sweep_mpi(const Study& study, const std::filesystem::path& out,
                             CaseRunOptions options, int threads) {
  // Only the main thread calls MPI (rank 0's worker thread never does).
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  MpiSweepResult r;
  MPI_Comm_rank(MPI_COMM_WORLD, &r.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &r.size);
  r.root = r.rank == 0;
  r.threads = threads_per_rank(threads);
  options.threads = r.threads;
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  options.worker =
      fmt::format("{} pid {} rank {}/{}", host, static_cast<long>(::getpid()), r.rank, r.size);

  // Rank 0 prepares the directory; every rank learns whether that worked.
  std::vector<std::size_t> pending;
  std::exception_ptr error;
  int ok = 1;
  if (r.root) {
    try {
      pending = prepare_sweep(study, out);
    } catch (...) {
      error = std::current_exception();
      ok = 0;
    }
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (!ok) {
    MPI_Finalize();
    if (error) std::rethrow_exception(error);
    return r;
  }
  if (r.root && options.log) {
    options.log(fmt::format("{} cases, {} to do, over {} ranks with {} threads each",
                            study.cases.size(), pending.size(), r.size, r.threads));
  }
  const SweepCounts mine = r.root ? serve_cases(study, out, pending, r.size, options)
                                  : work_cases(study, out, r.rank, options);
  unsigned long long local_counts[3] = {mine.complete, mine.failed, mine.interrupted};
  unsigned long long total[3] = {0, 0, 0};
  MPI_Reduce(local_counts, total, 3, MPI_UNSIGNED_LONG_LONG, MPI_SUM, 0, MPI_COMM_WORLD);
  r.counts = {total[0], total[1], total[2]};
  MPI_Finalize();
  return r;
}

}  // namespace cgdem::study

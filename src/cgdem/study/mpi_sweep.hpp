#pragma once
/// \file mpi_sweep.hpp
/// A sweep spread over the processes of `mpirun` (OpenMPI): rank 0 prepares
/// the sweep directory and hands out the unfinished cases one at a time, to
/// the other ranks on request and to a worker thread of its own, so that a
/// rank that finishes early takes the next case. Each rank runs one case at a
/// time with several OpenMP threads. The sweep directory must be on a file
/// system that every rank sees (as on a cluster).
///
/// mpi_sweep.cpp is the only file that includes <mpi.h>; it is built only
/// when CMake finds MPI (option CGDEM_MPI), and the front end then defines
/// CGDEM_HAVE_MPI. This header needs no MPI.

#include <cstdlib>
#include <filesystem>

#include "cgdem/study/sweep.hpp"

namespace cgdem::study {

/// The number of processes mpirun started, from its environment (OpenMPI,
/// PMI), or 0 when this process was not started by mpirun.
[[nodiscard]] inline int mpi_size_from_environment() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
    if (const char* v = std::getenv(name)) return std::atoi(v);
  }
  return std::getenv("PMIX_RANK") ? 1 : 0;
}

/// What one rank of an MPI sweep did.
struct MpiSweepResult {
  bool root = false;  ///< rank 0 (writes the report)
  int rank = 0;
  int size = 1;
  int threads = 1;     ///< OpenMP threads per case on this rank
  SweepCounts counts;  ///< summed over all ranks (on rank 0)
};

/// Runs the sweep of `study` into `out` over the ranks of MPI_COMM_WORLD
/// (MPI_Init and MPI_Finalize inside). `threads` per case, 0: the cores of
/// the node divided by the ranks on it. Errors of preparing the directory are
/// rethrown on rank 0 after every rank has stopped.
MpiSweepResult run_sweep_mpi(const Study& study, const std::filesystem::path& out,
                             CaseRunOptions options, int threads);

}  // namespace cgdem::study

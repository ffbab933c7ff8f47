// SPDX-License-Identifier: BSD-3-Clause
// The MPI side of `dlm ensemble`: a job of R ranks started by mpirun, and the gathering of the
// members' results on rank 0. Only ensemble_mpi.cc sees MPI; a build without MPI (CMake option
// DLM_WITH_MPI off) links ensemble_mpi_off.cc instead, where MpiBuiltIn() is false and MpiJob
// cannot be created, so the rest of dlm compiles and runs the same either way.
#ifndef DLM_APPS_DLM_ENSEMBLE_MPI_H_
#define DLM_APPS_DLM_ENSEMBLE_MPI_H_

#include <vector>

#include "apps/dlm/ensemble.h"

namespace dlm {

// True when this dlm was built with MPI.
bool MpiBuiltIn();

// MPI_COMM_WORLD for the lifetime of the object: MPI_Init_thread (MPI_THREAD_FUNNELED — only
// the thread that created the job calls MPI; members may run on other threads) on creation,
// MPI_Finalize on destruction. At most one per process, and only in a process that mpirun
// started. Every collective call below must be made by all ranks.
class MpiJob {
 public:
  // Throws Error(kIllInput) when MPI is not built in, Error(kInternal) when MPI_Init fails.
  MpiJob();
  ~MpiJob();
  MpiJob(const MpiJob&) = delete;
  MpiJob& operator=(const MpiJob&) = delete;

  int rank() const { return rank_; }  // 0 … size − 1
  int size() const { return size_; }  // R

  // Rank 0's `value` on every rank (collective).
  bool BroadcastFromRoot(bool value) const;

  // The results of all ranks on rank 0, in rank order (each rank's results as given);
  // an empty vector on the other ranks (collective). nx, ny: the sizes of the final states.
  std::vector<MemberResult> GatherToRoot(const std::vector<MemberResult>& local, int nx,
                                         int ny) const;

 private:
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace dlm

#endif  // DLM_APPS_DLM_ENSEMBLE_MPI_H_

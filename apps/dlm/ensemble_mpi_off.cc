// SPDX-License-Identifier: BSD-3-Clause
// MpiJob in a build without MPI (DLM_WITH_MPI off): no job can be created, so `dlm ensemble`
// runs on threads only and refuses to run under mpirun.
#include "apps/dlm/ensemble_mpi.h"

namespace dlm {

bool MpiBuiltIn() { return false; }

MpiJob::MpiJob() {
  throw Error(ReturnCode::kIllInput,
              "this dlm was built without MPI (CMake option DLM_WITH_MPI=OFF, or no MPI found): "
              "run dlm ensemble without mpirun (it uses --threads), or rebuild with "
              "libopenmpi-dev installed and -DDLM_WITH_MPI=ON");
}

MpiJob::~MpiJob() = default;

bool MpiJob::BroadcastFromRoot(bool value) const { return value; }

std::vector<MemberResult> MpiJob::GatherToRoot(const std::vector<MemberResult>& local, int,
                                               int) const {
  return local;
}

}  // namespace dlm

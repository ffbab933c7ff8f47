// SPDX-License-Identifier: BSD-3-Clause
// MpiJob on OpenMPI (or any MPI): initialisation, and the gather of member results to rank 0 as
// two MPI_Gatherv calls — one of numbers, one of the messages' characters.
#include "apps/dlm/ensemble_mpi.h"

#include <mpi.h>

#include <cmath>
#include <numeric>
#include <string>

namespace dlm {

bool MpiBuiltIn() { return true; }

MpiJob::MpiJob() {
  int provided = 0;
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
    throw Error(ReturnCode::kInternal,
                "MPI_Init_thread failed; is this process started by mpirun?");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiJob::~MpiJob() { MPI_Finalize(); }

bool MpiJob::BroadcastFromRoot(bool value) const {
  int v = value ? 1 : 0;
  MPI_Bcast(&v, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return v != 0;
}

namespace {

// A member's numbers: k, status, t_end, max |P|, max |V|, steps, message length, x, y
// (x, y NaN when failed). Integers are exact in a double up to 2^53.
constexpr int kHeadNumbers = 7;

// Gathers `local` (variable length per rank) into `all` on rank 0, in rank order.
template <typename T>
void Gatherv(const std::vector<T>& local, MPI_Datatype type, int rank, int size,
             std::vector<T>* all) {
  const int count = static_cast<int>(local.size());
  std::vector<int> counts(rank == 0 ? size : 0), offsets(counts.size());
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (rank == 0) {
    std::exclusive_scan(counts.begin(), counts.end(), offsets.begin(), 0);
    all->resize(static_cast<size_t>(std::accumulate(counts.begin(), counts.end(), 0L)));
  }
  MPI_Gatherv(local.data(), count, type, rank == 0 ? all->data() : nullptr, counts.data(),
              offsets.data(), type, 0, MPI_COMM_WORLD);
}

}  // namespace

std::vector<MemberResult> MpiJob::GatherToRoot(const std::vector<MemberResult>& local, int nx,
                                               int ny) const {
  const size_t width = static_cast<size_t>(kHeadNumbers + nx + ny);
  std::vector<double> numbers;
  std::vector<char> text;
  numbers.reserve(local.size() * width);
  for (const MemberResult& r : local) {
    for (double v :
         {static_cast<double>(r.member), static_cast<double>(r.status), r.t_end, r.max_abs_P,
          r.max_abs_V, static_cast<double>(r.steps), static_cast<double>(r.message.size())}) {
      numbers.push_back(v);
    }
    for (int i = 0; i < nx; ++i) numbers.push_back(r.ok() ? r.x[i] : std::nan(""));
    for (int i = 0; i < ny; ++i) numbers.push_back(r.ok() ? r.y[i] : std::nan(""));
    text.insert(text.end(), r.message.begin(), r.message.end());
  }
  std::vector<double> all_numbers;
  std::vector<char> all_text;
  Gatherv(numbers, MPI_DOUBLE, rank_, size_, &all_numbers);
  Gatherv(text, MPI_CHAR, rank_, size_, &all_text);

  std::vector<MemberResult> all;
  if (rank_ != 0) return all;
  size_t at = 0;
  for (size_t row = 0; row + width <= all_numbers.size(); row += width) {
    const double* v = all_numbers.data() + row;
    MemberResult r;
    r.member = static_cast<long>(v[0]);
    r.status = static_cast<ReturnCode>(static_cast<int>(v[1]));
    r.t_end = v[2];
    r.max_abs_P = v[3];
    r.max_abs_V = v[4];
    r.steps = static_cast<long>(v[5]);
    const size_t length = static_cast<size_t>(v[6]);
    r.message.assign(all_text.data() + at, length);
    at += length;
    if (r.ok()) {
      r.x = Eigen::Map<const Vector>(v + kHeadNumbers, nx);
      r.y = Eigen::Map<const Vector>(v + kHeadNumbers + nx, ny);
    }
    all.push_back(std::move(r));
  }
  return all;
}

}  // namespace dlm

// SPDX-License-Identifier: BSD-3-Clause
// An ensemble of perturbed starts: K simulations of one request whose start values are the
// request's start (or the problem's default start) plus Gaussian noise,
//
//   x0_k = x0 + σx ξ_k,   y0_k = y0 + σy η_k,   ξ_k, η_k ~ N(0, I),
//
// where the noise of member k depends only on the seed S and k (never on how many members run,
// nor on which thread or MPI rank runs it), so results are identical however they are split.
// Each member is one Simulate() call, with its own model instance, RHS workspace and SUNDIALS
// context; a member that fails (a non-finite value, singular constraints, an integrator
// failure, a throw) is reported in its result and the others go on.
#ifndef DLM_APPS_DLM_ENSEMBLE_H_
#define DLM_APPS_DLM_ENSEMBLE_H_

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "dlm/error.h"
#include "drivers/simulation.h"

namespace dlm {

struct EnsembleOptions {
  SimulationRequest request;  // what every member runs; its start (or the problem's) is the centre
  long members = 1;           // K, the number of members (>= 1)
  std::uint64_t seed = 0;     // S: member k's noise is a function of (S, k) only
  double sigma_x = 0.01;      // standard deviation σx of the position noise (>= 0)
  double sigma_y = 0.01;      // standard deviation σy of the velocity noise (>= 0; ignored by
                              // first-order problems, which have no velocities)

  // True when usable; otherwise *why names the flag and what it expects.
  bool IsValid(std::string* why) const;
};

// The noise of one member: ξ (nx components) then η (ny components), drawn in that order from
// std::normal_distribution<double>(0, σ) on a std::mt19937_64 seeded by
// std::seed_seq{S mod 2³², S div 2³², k mod 2³², k div 2³²}.
struct StartNoise {
  Vector dx;  // σx ξ_k
  Vector dy;  // σy η_k
};
StartNoise MemberNoise(std::uint64_t seed, long member, int nx, int ny, double sigma_x,
                       double sigma_y);

// What one member gave.
struct MemberResult {
  long member = 0;                           // k, 0-based
  ReturnCode status = ReturnCode::kSuccess;  // kSuccess, or why the member failed
  std::string message;                       // empty when ok; the reason otherwise
  double t_end = 0.0;      // the end time reached (when failed: the last accepted step, if known)
  Vector x, y;             // the final state (empty when failed; y empty for first-order)
  double max_abs_P = 0.0;  // max ‖P‖∞ over the steps (RunSummary::max_abs_P)
  double max_abs_V = 0.0;  // max ‖V‖∞ over the steps
  long steps = 0;          // accepted steps

  bool ok() const { return status == ReturnCode::kSuccess; }
};

// Members [first, last) of rank `rank` among `size` ranks: contiguous blocks,
// first = ⌊K·rank/size⌋, last = ⌊K·(rank+1)/size⌋, so that concatenating the ranks' blocks in
// rank order gives the members in order.
std::pair<long, long> MembersOfRank(long members, int rank, int size);

class Ensemble {
 public:
  // Checks the options and resolves the centre of the starts (builds the problem once); throws
  // Error(kIllInput) naming the flag for invalid options, an unknown problem or parameter, or
  // start values of the wrong size.
  explicit Ensemble(const EnsembleOptions& options);

  const EnsembleOptions& options() const { return options_; }
  int nx() const { return static_cast<int>(x_centre_.size()); }  // position components
  int ny() const {
    return static_cast<int>(y_centre_.size());
  }  // velocity components (0: first-order)

  // Member k's start: the centre plus MemberNoise(S, k, …).
  void MemberStart(long member, Vector* x0, Vector* y0) const;

  // Runs member k to t_end with output at the start and the end only. Never throws: a failed
  // run, a thrown Error or exception, and a non-finite final state or violation all give a
  // failed result with the reason (a bad request gives status kIllInput).
  MemberResult RunMember(long member) const;

  // Runs members [first, last) on `threads` threads (the calling one included; >= 1), each
  // taking the next member not yet started; results in member order whatever the threads.
  // `member_done` (may be empty) is called after each member, from the thread that ran it and
  // under a lock, so it may update a progress line.
  std::vector<MemberResult> RunMembers(long first, long last, int threads,
                                       const std::function<void()>& member_done = {}) const;

 private:
  EnsembleOptions options_;
  Vector x_centre_, y_centre_;
};

}  // namespace dlm

#endif  // DLM_APPS_DLM_ENSEMBLE_H_

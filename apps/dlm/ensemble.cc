// SPDX-License-Identifier: BSD-3-Clause
// Ensembles of perturbed starts: the noise of each member, one member's run, members on threads.
#include "apps/dlm/ensemble.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <random>
#include <sstream>
#include <system_error>
#include <thread>

#include "problems/problem_registry.h"

namespace dlm {

bool EnsembleOptions::IsValid(std::string* why) const {
  std::ostringstream os;
  if (members < 1) {
    os << "--members " << members << ": the number of members must be at least 1";
  } else if (!(sigma_x >= 0.0) || !std::isfinite(sigma_x)) {
    os << "--sigma-x " << sigma_x << ": the standard deviation of the position noise must be "
       << "a finite number >= 0";
  } else if (!(sigma_y >= 0.0) || !std::isfinite(sigma_y)) {
    os << "--sigma-y " << sigma_y << ": the standard deviation of the velocity noise must be "
       << "a finite number >= 0";
  } else {
    return true;
  }
  *why = os.str();
  return false;
}

StartNoise MemberNoise(std::uint64_t seed, long member, int nx, int ny, double sigma_x,
                       double sigma_y) {
  const auto k = static_cast<std::uint64_t>(member);
  std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                         static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(k >> 32)};
  std::mt19937_64 engine(sequence);
  std::normal_distribution<double> normal(0.0, 1.0);
  StartNoise noise{Vector(nx), Vector(ny)};
  for (int i = 0; i < nx; ++i) noise.dx[i] = sigma_x * normal(engine);
  for (int i = 0; i < ny; ++i) noise.dy[i] = sigma_y * normal(engine);
  return noise;
}

std::pair<long, long> MembersOfRank(long members, int rank, int size) {
  // K·(rank + 1) fits a long for any realistic K and number of ranks.
  const long first = members * rank / size;
  const long last = members * (rank + 1) / size;
  return {first, last};
}

Ensemble::Ensemble(const EnsembleOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
  const SimulationRequest& r = options_.request;
  const ProblemInstance problem = MakeProblem(FindProblem(r.problem), r.parameters);
  x_centre_ = r.x0 ? *r.x0 : problem.x0;
  y_centre_ = r.y0 ? *r.y0 : problem.y0;
  problem.StartState(x_centre_, y_centre_);  // sizes and finiteness, naming --x0/--y0
}

void Ensemble::MemberStart(long member, Vector* x0, Vector* y0) const {
  const StartNoise noise =
      MemberNoise(options_.seed, member, nx(), ny(), options_.sigma_x, options_.sigma_y);
  *x0 = x_centre_ + noise.dx;
  *y0 = y_centre_ + noise.dy;
}

MemberResult Ensemble::RunMember(long member) const {
  MemberResult result;
  result.member = member;
  try {
    SimulationRequest request = options_.request;
    Vector x0, y0;
    MemberStart(member, &x0, &y0);
    request.x0 = x0;
    request.y0 = y0;
    request.output_every = request.t_end;  // record the start and the end only
    Vector x, y;
    double t_last = 0.0;
    const RunSummary summary = Simulate(request, [&](const OutputRecord& record) {
      x = record.x;
      y = record.y;
      t_last = record.t;
    });
    result.steps = summary.steps;
    result.max_abs_P = summary.max_abs_P;
    result.max_abs_V = summary.max_abs_V;
    result.t_end = summary.t_final;
    if (!summary.ok()) {
      result.status = summary.status;
      result.message = summary.message;
    } else if (!x.allFinite() || !y.allFinite() || !std::isfinite(result.max_abs_P) ||
               !std::isfinite(result.max_abs_V)) {
      std::ostringstream os;
      os << "the run reached t = " << t_last << " but its final state or its largest violation "
         << "is not finite (NaN or Inf): the solution blew up; try a smaller --step or tighter "
         << "--rtol, or smaller --sigma-x/--sigma-y";
      result.status = ReturnCode::kNonFinite;
      result.message = os.str();
    } else {
      result.t_end = t_last;
      result.x = std::move(x);
      result.y = std::move(y);
    }
  } catch (const Error& e) {
    result.status = e.code();
    result.message = e.what();
  } catch (const std::exception& e) {
    result.status = ReturnCode::kInternal;
    result.message = std::string("unexpected exception: ") + e.what();
  } catch (...) {
    result.status = ReturnCode::kInternal;
    result.message = "unexpected exception of unknown type";
  }
  if (!result.ok() && result.message.empty()) result.message = ToString(result.status);
  return result;
}

std::vector<MemberResult> Ensemble::RunMembers(long first, long last, int threads,
                                               const std::function<void()>& member_done) const {
  std::vector<MemberResult> results(static_cast<size_t>(std::max(0L, last - first)));
  std::atomic<long> next{first};
  std::mutex done_lock;
  auto work = [&] {
    for (long k = next++; k < last; k = next++) {
      results[static_cast<size_t>(k - first)] = RunMember(k);
      if (member_done) {
        const std::lock_guard<std::mutex> hold(done_lock);
        member_done();
      }
    }
  };
  std::vector<std::thread> helpers;
  const long wanted = std::min<long>(std::max(threads, 1), std::max(1L, last - first)) - 1;
  try {
    for (long i = 0; i < wanted; ++i) helpers.emplace_back(work);
  } catch (const std::system_error&) {
    // Fewer threads than asked (the system refused more): the ones started and this one
    // still run every member.
  }
  work();
  for (std::thread& t : helpers) t.join();
  return results;
}

}  // namespace dlm

// SPDX-License-Identifier: BSD-3-Clause
// The cost of rank loss handling (docs/notes/rank_deficient.md), as ratios measured in one run:
//   1. the full-rank path with rank_deficient = least-squares against error: RHS evaluations of
//      A02 (n-four-bar, vertical start, full rank) on the dense and the augmented sparse path —
//      the option only adds a branch after a refused factorisation, so the ratio is ~1;
//   2. the rank-revealing solve (LeastSquaresSolver: dpstrf + dgeqrf + 2 dormqr) against the
//      ordinary one (DenseCholesky: LLT + 2 triangular solves) on the same full-rank S =
//      C M⁻¹ Cᵀ of A02 (81×81) and of a small 7×7: what an evaluation at rank loss costs extra.
// Usage: rank_loss_cost [repetitions, default 2000]. CPU time (std::clock); prefer callgrind
// instruction counts on a loaded machine (the notes give both).
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>

#include "dlm/internal/dense_cholesky.h"
#include "dlm/internal/least_squares_solver.h"
#include "problems/n_four_bar.h"
#include "problems/problem_registry.h"

namespace dlm {
namespace {

double Seconds(std::clock_t start) {
  return static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
}

// CPU seconds per RHS evaluation of A02 (N links) with `mode` on the back end `kind`.
double RhsSeconds(int links, LinearSolverKind kind, RankDeficient mode, long evaluations) {
  const ProblemInstance p =
      MakeProblem(FindProblem("n-four-bar"), {{"N", static_cast<double>(links)}});
  MultiplierOptions options;
  options.linear_solver.kind = kind;
  options.rank_deficient = mode;
  std::unique_ptr<SteppedRhs> rhs = p.MakeRhs(options);
  const Vector state = p.StartState(p.x0, p.y0);
  Vector state_dot(state.size());
  rhs->BeginStep(0.0, state.data(), 0.01);
  rhs->Evaluate(0.0, state.data(), state_dot.data());  // KLU's first factorisation
  const std::clock_t start = std::clock();
  for (long k = 0; k < evaluations; ++k) rhs->Evaluate(0.0, state.data(), state_dot.data());
  return Seconds(start) / evaluations;
}

// CPU seconds per factorisation + 2-column solve of S: ordinary (first) and rank-revealing.
std::pair<double, double> SolveSeconds(const Matrix& S, long repetitions) {
  const int n = static_cast<int>(S.rows());
  DenseCholesky chol(n);
  LeastSquaresSolver least_squares(n);
  Matrix B = Matrix::Ones(n, 2);
  std::clock_t start = std::clock();
  for (long k = 0; k < repetitions; ++k) {
    chol.Factorize(S);
    B.setOnes();
    chol.SolveInPlace(B);
  }
  const double ordinary = Seconds(start) / repetitions;
  start = std::clock();
  for (long k = 0; k < repetitions; ++k) {
    least_squares.Factorize(S, kDefaultRelativePivot);
    B.setOnes();
    least_squares.SolveInPlace(B);
  }
  return {ordinary, Seconds(start) / repetitions};
}

}  // namespace
}  // namespace dlm

int main(int argc, char** argv) {
  using namespace dlm;
  const long repetitions = argc > 1 ? std::atol(argv[1]) : 2000;
  std::printf(
      "1. full-rank RHS of A02 (N = 40), least-squares enabled / error (ratio ~1 "
      "expected)\n");
  for (LinearSolverKind kind : {LinearSolverKind::kDense, LinearSolverKind::kKlu}) {
    const double error = RhsSeconds(40, kind, RankDeficient::kError, repetitions);
    const double ls = RhsSeconds(40, kind, RankDeficient::kLeastSquares, repetitions);
    const double error2 = RhsSeconds(40, kind, RankDeficient::kError, repetitions);
    std::printf(
        "   %-6s error %.3g us, least-squares %.3g us, ratio %.3f (error repeated: "
        "%.3f)\n",
        ToString(kind), 1e6 * error, 1e6 * ls, ls / error, error2 / error);
  }
  std::printf("2. rank-revealing / ordinary factorisation + 2-column solve of a full-rank S\n");
  const ProblemInstance p = MakeProblem(FindProblem("n-four-bar"), {});
  const auto& model = *p.mechanical;
  Matrix M(model.nq(), model.nq()), C(model.nc(), model.nq());
  model.Mass(0.0, p.x0, M);
  model.ConstraintJacobian(0.0, p.x0, C);
  const Matrix S = C * M.llt().solve(C.transpose());
  const Matrix small = S.topLeftCorner(7, 7);
  for (const Matrix* s : {&small, &S}) {
    const auto [ordinary, revealing] = SolveSeconds(*s, repetitions);
    std::printf("   n = %3d: ordinary %.3g us, rank-revealing %.3g us, ratio %.2f\n",
                static_cast<int>(s->rows()), 1e6 * ordinary, 1e6 * revealing, revealing / ordinary);
  }
  return 0;
}

// SPDX-License-Identifier: BSD-3-Clause
// The check both least-squares solvers pass (LeastSquaresSolver, CompleteOrthogonalSolver): on
// an n×n S of rank r and a consistent right-hand side, the numerical rank is r and the solution
// is the minimum-norm one of Eigen's CompleteOrthogonalDecomposition (1e-9 relative) with a
// round-off residual (1e-12).
#ifndef DLM_TESTS_SUPPORT_MINIMUM_NORM_CHECK_H_
#define DLM_TESTS_SUPPORT_MINIMUM_NORM_CHECK_H_

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <iostream>

#include "dlm/mechanical_system.h"
#include "dlm/internal/spd_solver.h"

namespace dlm {
namespace testing {

// Factorises S with a fresh Solver, solves S z = S v for a random v and checks it as above;
// returns the solver for further solves.
template <typename Solver>
Solver ExpectMinimumNormSolution(const Matrix& S, int r) {
  const int n = static_cast<int>(S.rows());
  const Vector b = S * Vector::Random(n);  // consistent: in the range of S
  Solver solver(n);
  EXPECT_EQ(solver.Factorize(S, kDefaultRelativePivot), r);
  Vector z = b;
  const double residual = solver.SolveInPlace(z);
  Eigen::CompleteOrthogonalDecomposition<Matrix> cod(S);
  cod.setThreshold(1e-10);
  const Vector reference = cod.solve(b);
  const double difference = (z - reference).norm() / reference.norm();
  std::cout << "n = " << n << ", r = " << r << ": |z - z_cod|/|z_cod| = " << difference
            << ", relative residual " << residual << "\n";
  EXPECT_EQ(cod.rank(), r);
  EXPECT_LT(difference, 1e-9);
  EXPECT_LT(residual, 1e-12);
  return solver;
}

}  // namespace testing
}  // namespace dlm

#endif  // DLM_TESTS_SUPPORT_MINIMUM_NORM_CHECK_H_

// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The seam between the multiplier formulations and their linear algebra, the back ends of the
/// linear solver (LinearSolverOptions, `--linear-solver`): solves with the symmetric positive
/// definite S = C Z Cᵀ (docs/method.md §3), its pattern set for a run, its values new in every
/// RHS evaluation. Back ends, by their LinearSolverKind names:
///
///     dense     LAPACK Cholesky (dpotrf/dpotrs) on a dense copy (up to DenseLimit() rows;
///               refuses larger S);
///     klu       SuiteSparse KLU: analyse once (AMD), refactor every evaluation, watch the
///               reciprocal condition number and fall back to a full factorisation when it drops;
///     cholesky  a sparse L D Lᵀ (SuiteSparse LDL after an AMD ordering, analysed once);
///     banded    LAPACK banded SPD (dpbtrf/dpbtrs) after a reverse Cuthill–McKee ordering
///               (Boost.Graph), for chains and other graphs of small bandwidth;
///     auto      picks one of these by size and structure (Choose says which and why).
/// Factorize and Solve allocate nothing after Analyze (protocol: SpdSolver).
#ifndef DLM_SPD_SOLVER_H_
#define DLM_SPD_SOLVER_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Sparse>

#include "dlm/linear_solver.h"
#include "dlm/mechanical_system.h"

namespace dlm {

/// Column-major sparse matrix with 64-bit indices (SuiteSparse's klu_l_* API uses them).
using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, std::int64_t>;


/// What a back end has done; each counter counts exactly what it names.
struct SpdSolverStats {
  long analyses = 0;         ///< symbolic analyses (Analyze calls that did work)
  long factorizations = 0;   ///< numeric factorisations, refactorisations included
  long full_factorizations = 0;  ///< KLU: full (pivoting) factorisations, the first included
  long solves = 0;           ///< Solve calls
};

/// Solves S X = B for the SPD matrix S = C Z Cᵀ with a fixed pattern. Protocol: Analyze(S) once
/// with the pattern (values may be arbitrary), then for each new set of values in the SAME
/// pattern Factorize(S) and Solve(B) as often as needed. Factorize and Solve allocate nothing
/// after Analyze.
class SpdSolver {
 public:
  virtual ~SpdSolver() = default;

  /// The back end's name, as ToString(kind) gives it.
  virtual const char* name() const = 0;
  /// Symbolic analysis of the pattern of S (n×n, both triangles stored, sorted indices). Throws
  /// Error(kIllInput) when S is not square, or Error(kIllInput) when the dense back end is asked
  /// for more than DenseLimit() rows (with a message naming the sparse back ends).
  virtual void Analyze(const SparseMatrix& S) = 0;
  /// Numeric factorisation of new values in the analysed pattern. Returns false when S is
  /// singular or not positive definite; Diagnose() then says why.
  virtual bool Factorize(const SparseMatrix& S) = 0;
  /// B ← S⁻¹ B for the last factorised S; B has n rows and one or two columns.
  virtual void Solve(MatrixRef B) = 0;
  /// One sentence on why the last Factorize failed: the numerical rank found against the size
  /// expected, when the back end can tell. Allocates; failure path only.
  virtual std::string Diagnose() const = 0;

  /// What the back end has done so far.
  const SpdSolverStats& stats() const { return stats_; }

  /// A new back end of `options.kind` (kAuto is resolved at Analyze time). Throws
  /// Error(kIllInput) when the kind is not available in this build.
  static std::unique_ptr<SpdSolver> Create(const LinearSolverOptions& options);
  /// Whether `kind` is built into this library.
  static bool IsAvailable(LinearSolverKind kind);
  /// The back end `auto` picks for the pattern of S, with the reason in *why.
  static LinearSolverKind Choose(const SparseMatrix& S, std::string* why);
  /// Largest n the dense back end accepts (memory: 8 n² bytes).
  static constexpr std::int64_t DenseLimit() { return 10000; }

 protected:
  /// Updated by the back ends.
  SpdSolverStats stats_;
};

}  // namespace dlm

#endif  // DLM_SPD_SOLVER_H_

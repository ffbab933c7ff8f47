// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Internal pieces shared by the SpdSolver back ends (spd_solver_*.cc), not API: the common base
/// class that validates and keeps the pattern of S, owns the counters, enforces the protocol
/// (Analyze, then Factorize and Solve) and writes the diagnosis of a refused S; the record a back
/// end fills when it refuses S; the structural estimates that Choose compares; and one factory
/// function per back end. Every back end factorises S = L D Lᵀ in some elimination order and
/// refuses S when a pivot d_k is not above relative_pivot·max_j |S_jj| (docs/method.md §3:
/// S = C Z Cᵀ is positive semidefinite by construction, so a small pivot means rank deficiency).
#ifndef DLM_SPD_SOLVER_BACKENDS_H_
#define DLM_SPD_SOLVER_BACKENDS_H_

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "dlm/internal/spd_solver.h"

namespace dlm {
namespace internal {

/// Why the last Factorize refused S. Filled by a back end without allocating; read by Diagnose.
struct Refusal {
  enum class Kind {
    kNone,              ///< nothing refused
    kPivot,             ///< pivot d_k at step k is not above the floor (negative, tiny or NaN)
    kOffDiagonalPivot,  ///< KLU had to pivot off the diagonal: S is not positive definite
    kBackEnd,           ///< the library itself failed; `detail` says how
  };
  Kind kind = Kind::kNone;
  /// Elimination step (0-based) and the row of S eliminated there (-1 when unknown).
  std::int64_t step = -1;
  std::int64_t row = -1;
  /// The pivot d_k of S = L D Lᵀ found at that step (NaN when the back end cannot tell).
  double pivot = std::numeric_limits<double>::quiet_NaN();
  /// relative_pivot · max_j |S_jj| at that Factorize.
  double floor = 0.0;
  /// Static text with back-end detail (e.g. a LAPACK or KLU status), or nullptr.
  const char* detail = nullptr;
};

/// Throws Error(kIllInput) unless S is square, compressed, with sorted row indices without
/// duplicates in every column, and structurally symmetric (both triangles stored).
void ValidateSpdPattern(const SparseMatrix& S);

/// The common part of every back end. Derived classes implement the three hooks below; this
/// class keeps the pattern (outer(), inner()), the positions of the diagonal entries, the
/// counters and the refusal, and checks the protocol and the sizes on every call.
class SpdSolverBackend : public SpdSolver {
 public:
  explicit SpdSolverBackend(const LinearSolverOptions& options);

  /// Validates the pattern; does nothing (and counts nothing) when it equals the analysed one.
  void Analyze(const SparseMatrix& S) final;
  /// Checks that S has the analysed size and number of entries (the pattern itself is compared
  /// in debug builds only: O(nnz) per call), computes the pivot floor and calls
  /// FactorizeValues. On refusal, copies the values into storage sized by Analyze, so that
  /// Diagnose can describe S later without the caller keeping it.
  bool Factorize(const SparseMatrix& S) final;
  /// Checks B (n rows, any number of columns) and that the last Factorize succeeded.
  void Solve(MatrixRef B) final;
  /// "S (n×n) is singular: numerical rank r of n, ...; <name> found ..." (see spd_solver.cc).
  std::string Diagnose() const final;

 protected:
  /// Symbolic work on the pattern now in n(), outer(), inner(): orderings, fill, storage.
  virtual void AnalyzePattern() = 0;
  /// Numeric factorisation of `values` (nnz, in the analysed pattern). Returns false and fills
  /// *refusal when some pivot d_k is not above `floor`. Counts its factorisations in stats_.
  virtual bool FactorizeValues(const double* values, double floor, Refusal* refusal) = 0;
  /// B ← S⁻¹ B for the last accepted factorisation; B has n rows and at least one column.
  virtual void SolveInPlace(MatrixRef B) = 0;

  std::int64_t n() const { return n_; }
  std::int64_t nnz() const { return static_cast<std::int64_t>(inner_.size()); }
  /// Column pointers (n + 1) and row indices (nnz) of the analysed pattern; mutable because the
  /// SuiteSparse C interfaces take non-const pointers (they do not write through them).
  std::vector<std::int64_t>& outer() { return outer_; }
  std::vector<std::int64_t>& inner() { return inner_; }
  /// Position in the value array of S_jj, or -1 when the pattern has no diagonal entry in j.
  const std::vector<std::int64_t>& diagonal() const { return diagonal_; }

  const LinearSolverOptions options_;

 private:
  bool analysed_ = false;
  bool factorized_ = false;
  std::int64_t n_ = 0;
  std::vector<std::int64_t> outer_;
  std::vector<std::int64_t> inner_;
  std::vector<std::int64_t> diagonal_;
  Refusal refusal_;
  std::vector<double> refused_values_;  ///< sized by Analyze
};

/// Structural estimates of the cost of factorising S, from its pattern alone.
struct SpdStructure {
  std::int64_t n = 0;
  std::int64_t nnz = 0;               ///< stored entries, both triangles
  std::int64_t rcm_bandwidth = 0;     ///< kd after reverse Cuthill–McKee (Boost.Graph)
  double amd_lnz = 0.0;               ///< nnz(L) below the diagonal with AMD (Info[AMD_LNZ])
  double amd_multiply_subtracts = 0;  ///< multiply-subtract pairs of L D Lᵀ with AMD
};
/// Computes the estimates (allocates; pattern-time only). S must pass ValidateSpdPattern.
SpdStructure AnalyzeStructure(const SparseMatrix& S);

/// The reverse Cuthill–McKee order of the graph of the n×n pattern (outer, inner) of a
/// structurally symmetric S: perm[old] = new. Returns the bandwidth kd = max |perm[i] − perm[j]|
/// over the entries S_ij. Computed with Boost.Graph (every connected component).
std::int64_t ReverseCuthillMcKee(std::int64_t n, const std::int64_t* outer,
                                 const std::int64_t* inner, std::vector<std::int64_t>* perm);

/// The factory of each back end.
std::unique_ptr<SpdSolver> CreateDenseSpdSolver(const LinearSolverOptions& options);
std::unique_ptr<SpdSolver> CreateKluSpdSolver(const LinearSolverOptions& options);
std::unique_ptr<SpdSolver> CreateCholeskySpdSolver(const LinearSolverOptions& options);
std::unique_ptr<SpdSolver> CreateBandedSpdSolver(const LinearSolverOptions& options);

}  // namespace internal
}  // namespace dlm

#endif  // DLM_SPD_SOLVER_BACKENDS_H_

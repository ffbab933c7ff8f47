// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The mechanical model of the C API (dlm_c.h): a MechanicalSystem whose mass, forces and
/// constraint functions are the C callbacks a program set with DLMSetXxx. A callback's nonzero
/// return becomes Error(kRecoverable) (> 0) or Error(kCallbackFailed) (< 0) with a message naming
/// the callback and t; the callback guard of the plugin turns that back into SUNDIALS' integer,
/// so no exception reaches C. Matrices are exchanged column-major and contiguous; when Eigen hands
/// over a block with another stride, the values go through scratch storage sized once.
#ifndef DLM_C_CALLBACK_SYSTEM_H_
#define DLM_C_CALLBACK_SYSTEM_H_

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "dlm/dlm_c.h"
#include "dlm/mechanical_system.h"

namespace dlm {
namespace internal {

/// A pattern in compressed sparse rows, as DLMSetJacobianSparsity takes it (0-based).
struct CsrPattern {
  std::vector<sunindextype> row_ptr;  ///< rows + 1 offsets; empty: no pattern declared
  std::vector<sunindextype> col_idx;  ///< nnz column indices
  /// True when a pattern was declared.
  bool declared() const { return !row_ptr.empty(); }
  /// Number of nonzeros.
  std::int64_t nnz() const { return static_cast<std::int64_t>(col_idx.size()); }
};

/// Checks a CSR pattern of a rows×cols matrix and copies it into *out; throws
/// Error(kIllInput) "function: …" naming the argument (row_ptr, col_idx, nnz) that is wrong:
/// row_ptr[0] ≠ 0, a decreasing row_ptr, row_ptr[rows] ≠ nnz, a column outside [0, cols) or a
/// column repeated within a row.
void CheckCsrPattern(const char* function, int rows, int cols, sunindextype nnz,
                     const sunindextype* row_ptr, const sunindextype* col_idx, CsrPattern* out);

/// The callbacks of one C model and the pointer they receive.
struct CCallbacks {
  DLMMassFn mass = nullptr;  ///< null: M = I (or the blocks below)
  bool constant_mass = true;
  int mass_block_size = 0;  ///< > 0: M block diagonal (DLMSetMassBlocks)
  DLMMassBlocksFn mass_blocks = nullptr;
  CsrPattern c_pattern;  ///< DLMSetJacobianSparsity
  DLMSparseJacobianFn c_values = nullptr;
  int nv = 0;  ///< velocity-level constraints A y = b
  DLMVelocityMatrixFn velocity_matrix = nullptr;
  DLMConstraintTimeFn velocity_rhs = nullptr;  ///< b(x,t); null: 0
  DLMAccelerationTermFn velocity_acceleration = nullptr;
  CsrPattern a_pattern;  ///< DLMSetVelocityConstraintSparsity
  DLMSparseJacobianFn a_values = nullptr;
  DLMWeightFn x_matrix = nullptr;  ///< DLMSetWeightMatrixFns
  DLMWeightFn y_matrix = nullptr;
  DLMForcesFn forces = nullptr;
  DLMConstraintFn constraint = nullptr;
  DLMJacobianFn jacobian = nullptr;
  DLMConstraintTimeFn time_term = nullptr;  ///< null: d = 0
  DLMAccelerationTermFn acceleration = nullptr;
  DLMEvaluateFn evaluate = nullptr;  ///< null: one callback per quantity
  void* user_data = nullptr;
};

class CCallbackSystem : public MechanicalSystem {
 public:
  /// nq > 0 positions, nc >= 0 constraints; `callbacks` must outlive this object (the C memory
  /// owns both) and may change user_data between calls.
  CCallbackSystem(int nq, int nc, const CCallbacks* callbacks);
  /// Sizes the scratch storage for the callbacks as set now; call once before a run.
  void Prepare();
  /// Fixes the mass the back ends see, once before a plugin is created: without a mass call
  /// M = I, a diagonal (MassBlockSize() = 1); constant blocks (DLMSetMassBlocks) are evaluated
  /// once at t = 0, x = 0 and, when every entry off their diagonals is zero, taken as that
  /// diagonal (block size 1: what the fused sweeps need). A dense DLMSetMassFn keeps
  /// MassBlockSize() = 0 (the dense path). Throws the blocks callback's failure.
  void ResolveMass();

  /// Empty when the callbacks suffice for an attachment (with `free_motion_given`: the program
  /// supplies ẋ, M⁻¹ (B + F) itself); otherwise which DLMSetXxx is missing.
  std::string Missing(bool free_motion_given) const;

  int nq() const override { return nq_; }
  int nc() const override { return nc_; }
  void Mass(double t, ConstVectorRef x, MatrixRef M) const override;
  bool HasConstantMass() const override;
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override;
  void Constraint(double t, ConstVectorRef x, VectorRef P) const override;
  void ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const override;
  void ConstraintTimeTerm(double t, ConstVectorRef x, VectorRef d) const override;
  void AccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y, VectorRef a) const override;
  int nv() const override { return callbacks_->nv; }
  void VelocityConstraintMatrix(double t, ConstVectorRef x, MatrixRef A) const override;
  void VelocityConstraintRhs(double t, ConstVectorRef x, VectorRef b) const override;
  void VelocityAccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y,
                                VectorRef a) const override;
  /// True when the C pattern (and, with nv > 0, the A pattern) and their value functions are set.
  bool HasSparseJacobian() const override;
  void JacobianPattern(std::vector<std::pair<std::int64_t, std::int64_t>>* entries) const override;
  void JacobianValues(double t, ConstVectorRef x, double* values) const override;
  /// 0 with a dense mass function; 1 for M = I and for constant diagonal blocks (after
  /// ResolveMass); otherwise the block size given to DLMSetMassBlocks.
  int MassBlockSize() const override;
  /// The blocks of MassBlockSize(): ones for M = I, the kept diagonal of constant diagonal
  /// blocks, otherwise the program's DLMMassBlocksFn.
  void MassBlocks(double t, ConstVectorRef x, double* blocks) const override;
  /// Calls the user weight function `fn` (DLMSetWeightMatrixFns) for X or Y into W.
  void Weight(DLMWeightFn fn, const char* name, double t, ConstVectorRef x, MatrixRef W) const;
  /// The program's DLMEvaluateFn when set, else one callback per quantity.
  void Evaluate(double t, ConstVectorRef x, ConstVectorRef y,
                const EvaluationOutputs& out) const override;

 private:
  /// Writes the matrix of `fill` (a callback filling rows×cols column-major values) into out.
  template <typename Fill>
  void FillMatrix(MatrixRef out, Fill&& fill) const;

  const int nq_, nc_;
  const CCallbacks* callbacks_;
  /// Fills the dense matrix `out` (C or A) from the dense callback `dense` (named `dense_name`)
  /// or, when that is null, from the sparse `values` (named `sparse_name`) scattered in the CSR
  /// order of `pattern`.
  void FillDenseOrSparse(MatrixRef out, DLMJacobianFn dense, const char* dense_name,
                         DLMSparseJacobianFn values, const char* sparse_name,
                         const CsrPattern& pattern, double t, ConstVectorRef x) const;

  mutable Matrix scratch_;              ///< nq×nq: for a matrix block that is not contiguous
  mutable std::vector<double> values_;  ///< nnz of C or A, or the mass blocks (dense fallbacks)
  /// The diagonal of constant blocks found diagonal by ResolveMass (nq values); else empty.
  std::vector<double> mass_diagonal_;
};

/// Throws Error(kRecoverable) for flag > 0 and Error(kCallbackFailed) for flag < 0, naming the
/// callback `name` (as "the constraint function P (DLMSetConstraintFn)") and t.
void CheckCallbackFlag(int flag, const char* name, double t);

}  // namespace internal
}  // namespace dlm

#endif  // DLM_C_CALLBACK_SYSTEM_H_

// SPDX-License-Identifier: BSD-3-Clause
// The C callbacks behind a MechanicalSystem.
#include "dlm/internal/c_callback_system.h"

#include <algorithm>
#include <sstream>

#include "dlm/error.h"

namespace dlm {
namespace internal {

void CheckCallbackFlag(int flag, const char* name, double t) {
  if (flag == 0) return;
  std::ostringstream os;
  os << "at t = " << t << ": " << name << " returned " << flag
     << (flag > 0 ? " (recoverable: the integrator may retry with a smaller step)"
                  : " (fatal: the integration stops)");
  throw Error(flag > 0 ? ReturnCode::kRecoverable : ReturnCode::kCallbackFailed, os.str());
}

void CheckCsrPattern(const char* function, int rows, int cols, sunindextype nnz,
                     const sunindextype* row_ptr, const sunindextype* col_idx, CsrPattern* out) {
  auto fail = [&](const std::string& what) {
    throw Error(ReturnCode::kIllInput, std::string(function) + ": " + what);
  };
  std::ostringstream os;
  if (nnz < 0) {
    os << "nnz = " << nnz << "; expected the number of nonzeros, >= 0";
    fail(os.str());
  }
  if (row_ptr == nullptr) fail("row_ptr is NULL; pass the rows + 1 row offsets of the CSR pattern");
  if (nnz > 0 && col_idx == nullptr) fail("col_idx is NULL; pass the nnz column indices");
  if (row_ptr[0] != 0) {
    os << "row_ptr[0] = " << row_ptr[0] << "; expected 0 (0-based CSR)";
    fail(os.str());
  }
  for (int r = 0; r < rows; ++r) {
    if (row_ptr[r + 1] < row_ptr[r]) {
      os << "row_ptr[" << r + 1 << "] = " << row_ptr[r + 1] << " < row_ptr[" << r
         << "] = " << row_ptr[r] << "; row_ptr must be non-decreasing";
      fail(os.str());
    }
  }
  if (row_ptr[rows] != nnz) {
    os << "row_ptr[" << rows << "] = " << row_ptr[rows] << "; expected nnz = " << nnz
       << " (row_ptr has rows + 1 = " << rows + 1 << " entries)";
    fail(os.str());
  }
  std::vector<sunindextype> last_row(static_cast<size_t>(cols), -1);
  for (int r = 0; r < rows; ++r) {
    for (sunindextype p = row_ptr[r]; p < row_ptr[r + 1]; ++p) {
      const sunindextype c = col_idx[p];
      if (c < 0 || c >= cols) {
        os << "col_idx[" << p << "] = " << c << " is outside [0, " << cols << ") (row " << r << ")";
        fail(os.str());
      }
      if (last_row[c] == r) {
        os << "col_idx[" << p << "] = " << c << " repeats column " << c << " of row " << r
           << "; each entry once";
        fail(os.str());
      }
      last_row[c] = r;
    }
  }
  out->row_ptr.assign(row_ptr, row_ptr + rows + 1);
  out->col_idx.assign(col_idx, col_idx + nnz);
}

CCallbackSystem::CCallbackSystem(int nq, int nc, const CCallbacks* callbacks)
    : nq_(nq), nc_(nc), callbacks_(callbacks), scratch_(Matrix::Zero(nq, nq)) {}

void CCallbackSystem::Prepare() {
  const std::int64_t n =
      std::max<std::int64_t>({callbacks_->c_pattern.nnz(), callbacks_->a_pattern.nnz(),
                              static_cast<std::int64_t>(nq_) * callbacks_->mass_block_size});
  values_.assign(static_cast<size_t>(n), 0.0);
  if (callbacks_->nv > nq_) scratch_.setZero(callbacks_->nv, nq_);
}

void CCallbackSystem::ResolveMass() {
  mass_diagonal_.clear();
  const CCallbacks& c = *callbacks_;
  if (c.mass != nullptr || c.mass_blocks == nullptr || !c.constant_mass) return;
  const int b = c.mass_block_size;
  std::vector<double> blocks(static_cast<size_t>(nq_) * b);
  const std::vector<double> x(static_cast<size_t>(nq_), 0.0);
  CheckCallbackFlag(c.mass_blocks(0.0, x.data(), blocks.data(), c.user_data),
                    "the mass blocks function (DLMSetMassBlocks)", 0.0);
  std::vector<double> diagonal(static_cast<size_t>(nq_));
  for (int k = 0; k < nq_ / b; ++k) {
    const double* block = blocks.data() + static_cast<size_t>(k) * b * b;  // column-major
    for (int j = 0; j < b; ++j) {
      for (int i = 0; i < b; ++i) {
        if (i != j && block[i + j * b] != 0.0) return;  // a coupled block: keep the blocks
      }
      diagonal[k * b + j] = block[j + j * b];
    }
  }
  mass_diagonal_ = std::move(diagonal);
}

int CCallbackSystem::MassBlockSize() const {
  const CCallbacks& c = *callbacks_;
  if (c.mass != nullptr) return 0;
  if (c.mass_blocks == nullptr || !mass_diagonal_.empty()) return 1;
  return c.mass_block_size;
}

void CCallbackSystem::FillDenseOrSparse(MatrixRef out, DLMJacobianFn dense, const char* dense_name,
                                        DLMSparseJacobianFn values, const char* sparse_name,
                                        const CsrPattern& pattern, double t,
                                        ConstVectorRef x) const {
  if (dense != nullptr) {
    FillMatrix(out, [&](double* v) {
      CheckCallbackFlag(dense(t, x.data(), v, callbacks_->user_data), dense_name, t);
    });
    return;
  }
  // Only the sparse values were given: scatter them (the dense path).
  CheckCallbackFlag(values(t, x.data(), values_.data(), callbacks_->user_data), sparse_name, t);
  out.setZero();
  for (Eigen::Index r = 0; r < out.rows(); ++r) {
    for (sunindextype p = pattern.row_ptr[r]; p < pattern.row_ptr[r + 1]; ++p) {
      out(r, pattern.col_idx[p]) = values_[p];
    }
  }
}

std::string CCallbackSystem::Missing(bool free_motion_given) const {
  std::string missing;
  auto need = [&](bool present, const char* what) {
    if (present) return;
    missing += missing.empty() ? "" : ", ";
    missing += what;
  };
  const CCallbacks& c = *callbacks_;
  if (nc_ > 0) {
    need(c.constraint != nullptr, "DLMSetConstraintFn (P)");
    need(c.jacobian != nullptr || c.c_values != nullptr, "DLMSetJacobianFn (C)");
    need(c.acceleration != nullptr, "DLMSetAccelerationTermFn (Ċy − ḋ)");
  }
  need(c.c_values == nullptr || c.c_pattern.declared(),
       "DLMSetJacobianSparsity (the pattern of DLMSetSparseJacobianFn's values)");
  need(!c.c_pattern.declared() || c.c_values != nullptr,
       "DLMSetSparseJacobianFn (the values of the declared pattern)");
  if (c.nv > 0) {
    need(c.velocity_matrix != nullptr || c.a_values != nullptr,
         "DLMSetVelocityConstraintFns' A or DLMSetSparseVelocityJacobianFn");
    need(c.a_values == nullptr || c.a_pattern.declared(), "DLMSetVelocityConstraintSparsity");
    need(!c.c_pattern.declared() || c.a_pattern.declared(),
         "DLMSetVelocityConstraintSparsity (a sparse model needs the pattern of A too)");
  }
  if (!free_motion_given) need(callbacks_->forces != nullptr, "DLMSetForcesFn (B + F)");
  return missing;
}

template <typename Fill>
void CCallbackSystem::FillMatrix(MatrixRef out, Fill&& fill) const {
  if (out.outerStride() == out.rows()) {
    fill(out.data());
    return;
  }
  // A block of a larger matrix (the top rows of [C; A]): fill contiguous storage, then copy.
  double* values = scratch_.data();
  fill(values);
  out = Eigen::Map<const Matrix>(values, out.rows(), out.cols());
}

void CCallbackSystem::Mass(double t, ConstVectorRef x, MatrixRef M) const {
  if (callbacks_->mass == nullptr && callbacks_->mass_blocks != nullptr) {
    // The dense matrix from the blocks (the dense path of a block-diagonal C model).
    const int b = MassBlockSize();
    MassBlocks(t, x, values_.data());
    M.setZero();
    for (int k = 0; k < nq_ / b; ++k) {
      M.block(k * b, k * b, b, b) = Eigen::Map<const Matrix>(values_.data() + k * b * b, b, b);
    }
    return;
  }
  if (callbacks_->mass == nullptr) {
    M.setIdentity();
    return;
  }
  FillMatrix(M, [&](double* values) {
    CheckCallbackFlag(callbacks_->mass(t, x.data(), values, callbacks_->user_data),
                      "the mass function M (DLMSetMassFn)", t);
  });
}

bool CCallbackSystem::HasConstantMass() const {
  return (callbacks_->mass == nullptr && callbacks_->mass_blocks == nullptr) ||
         callbacks_->constant_mass;
}

void CCallbackSystem::Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const {
  CheckCallbackFlag(callbacks_->forces(t, x.data(), y.data(), f.data(), callbacks_->user_data),
                    "the forces function B + F (DLMSetForcesFn)", t);
}

void CCallbackSystem::Constraint(double t, ConstVectorRef x, VectorRef P) const {
  if (nc_ == 0) return;  // velocity-level constraints only
  CheckCallbackFlag(callbacks_->constraint(t, x.data(), P.data(), callbacks_->user_data),
                    "the constraint function P (DLMSetConstraintFn)", t);
}

void CCallbackSystem::ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const {
  if (nc_ == 0) return;
  FillDenseOrSparse(C, callbacks_->jacobian, "the Jacobian function C (DLMSetJacobianFn)",
                    callbacks_->c_values, "the sparse Jacobian function C (DLMSetSparseJacobianFn)",
                    callbacks_->c_pattern, t, x);
}

void CCallbackSystem::ConstraintTimeTerm(double t, ConstVectorRef x, VectorRef d) const {
  if (nc_ == 0 || callbacks_->time_term == nullptr) {
    d.setZero();
    return;
  }
  CheckCallbackFlag(callbacks_->time_term(t, x.data(), d.data(), callbacks_->user_data),
                    "the constraint time term d (DLMSetConstraintTimeFn)", t);
}

void CCallbackSystem::AccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y,
                                       VectorRef a) const {
  if (nc_ == 0) return;
  CheckCallbackFlag(
      callbacks_->acceleration(t, x.data(), y.data(), a.data(), callbacks_->user_data),
      "the acceleration term Ċy − ḋ (DLMSetAccelerationTermFn)", t);
}

void CCallbackSystem::VelocityConstraintMatrix(double t, ConstVectorRef x, MatrixRef A) const {
  FillDenseOrSparse(A, callbacks_->velocity_matrix,
                    "the velocity constraint matrix A (DLMSetVelocityConstraintFns)",
                    callbacks_->a_values,
                    "the sparse velocity constraint matrix A (DLMSetSparseVelocityJacobianFn)",
                    callbacks_->a_pattern, t, x);
}

void CCallbackSystem::VelocityConstraintRhs(double t, ConstVectorRef x, VectorRef b) const {
  if (callbacks_->velocity_rhs == nullptr) {
    b.setZero();
    return;
  }
  CheckCallbackFlag(callbacks_->velocity_rhs(t, x.data(), b.data(), callbacks_->user_data),
                    "the velocity constraint right-hand side b (DLMSetVelocityConstraintFns)", t);
}

void CCallbackSystem::VelocityAccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y,
                                               VectorRef a) const {
  CheckCallbackFlag(
      callbacks_->velocity_acceleration(t, x.data(), y.data(), a.data(), callbacks_->user_data),
      "the velocity acceleration term (DLMSetVelocityConstraintFns)", t);
}

bool CCallbackSystem::HasSparseJacobian() const {
  const CCallbacks& c = *callbacks_;
  return c.c_pattern.declared() && c.c_values != nullptr &&
         (c.nv == 0 || (c.a_pattern.declared() && c.a_values != nullptr));
}

void CCallbackSystem::JacobianPattern(
    std::vector<std::pair<std::int64_t, std::int64_t>>* entries) const {
  entries->clear();
  auto add = [&](const CsrPattern& pattern, int rows, int first_row) {
    for (int r = 0; r < rows; ++r) {
      for (sunindextype p = pattern.row_ptr[r]; p < pattern.row_ptr[r + 1]; ++p) {
        entries->emplace_back(first_row + r, pattern.col_idx[p]);
      }
    }
  };
  add(callbacks_->c_pattern, nc_, 0);
  if (callbacks_->nv > 0) add(callbacks_->a_pattern, callbacks_->nv, nc_);
}

void CCallbackSystem::JacobianValues(double t, ConstVectorRef x, double* values) const {
  CheckCallbackFlag(callbacks_->c_values(t, x.data(), values, callbacks_->user_data),
                    "the sparse Jacobian function C (DLMSetSparseJacobianFn)", t);
  if (callbacks_->nv > 0) {
    CheckCallbackFlag(callbacks_->a_values(t, x.data(), values + callbacks_->c_pattern.nnz(),
                                           callbacks_->user_data),
                      "the sparse velocity constraint matrix A (DLMSetSparseVelocityJacobianFn)",
                      t);
  }
}

void CCallbackSystem::MassBlocks(double t, ConstVectorRef x, double* blocks) const {
  if (callbacks_->mass_blocks == nullptr) {  // M = I
    std::fill(blocks, blocks + nq_, 1.0);
    return;
  }
  if (!mass_diagonal_.empty()) {  // constant blocks found diagonal
    std::copy(mass_diagonal_.begin(), mass_diagonal_.end(), blocks);
    return;
  }
  CheckCallbackFlag(callbacks_->mass_blocks(t, x.data(), blocks, callbacks_->user_data),
                    "the mass blocks function (DLMSetMassBlocks)", t);
}

void CCallbackSystem::Weight(DLMWeightFn fn, const char* name, double t, ConstVectorRef x,
                             MatrixRef W) const {
  FillMatrix(W, [&](double* values) {
    CheckCallbackFlag(fn(t, x.data(), values, callbacks_->user_data), name, t);
  });
}

void CCallbackSystem::Evaluate(double t, ConstVectorRef x, ConstVectorRef y,
                               const EvaluationOutputs& out) const {
  if (callbacks_->evaluate == nullptr) {
    MechanicalSystem::Evaluate(t, x, y, out);
    return;
  }
  const DLMEvaluation c_out{out.M, out.f,  out.P, out.C, out.ld_C > 0 ? out.ld_C : nc_,
                            out.d, out.acc};
  CheckCallbackFlag(callbacks_->evaluate(t, x.data(), y.data(), &c_out, callbacks_->user_data),
                    "the one-pass evaluation (DLMSetEvaluateFn)", t);
}

}  // namespace internal
}  // namespace dlm

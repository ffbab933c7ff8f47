// SPDX-License-Identifier: BSD-3-Clause
// Sparse multipliers for structured mechanical systems.
#include "dlm/internal/sparse_mechanical_rhs.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "dlm/internal/compensated_rhs.h"
#include "dlm/error.h"
#include "dlm/internal/finite_check.h"
#include "dlm/internal/short_loops.h"

namespace dlm {
namespace {

bool IsMass(Weighting w) { return w == Weighting::kInverseMass; }

}  // namespace

SparseMechanicalRhs::SparseMechanicalRhs(const MechanicalSystem& system,
                                         const MultiplierOptions& options)
    : MechanicalWorkspace(system),
      system_(system),
      options_(options),
      shared_(options.x_weight == options.y_weight && system.nv() == 0),
      mass_(system.nq(), std::max(1, system.MassBlockSize())) {
  std::string why;
  if (!options.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
  if (!system.HasSparseJacobian() || system.MassBlockSize() < 1) {
    throw Error(ReturnCode::kIllInput,
                "the sparse back ends need a model that declares its Jacobian pattern and a "
                "block-diagonal mass (HasSparseJacobian, MassBlockSize); this one does not: "
                "use --linear-solver dense");
  }
  if (options.x_weight == Weighting::kUser || options.y_weight == Weighting::kUser) {
    throw Error(ReturnCode::kIllInput,
                "user-supplied weighting matrices are dense n×n; the sparse back ends take X, "
                "Y in {identity, inverse-mass}: use MakeConstrainedRhs (which takes the dense "
                "path for user weightings) or --linear-solver dense");
  }
  InitStepStart(nc_, nk_);
  system.JacobianPattern(&pattern_);
  J_.assign(pattern_.size(), 0.0);
  BuildRowAndColumnLists();
  const int b = system.MassBlockSize();
  mass_blocks_.assign(static_cast<size_t>(nq_) * b, 0.0);
  if (nk_ > 0) {
    plan_y_.emplace(nk_, nq_, pattern_, b, !IsMass(options.y_weight), nk_);
    const LinearSolverKind kind = options.linear_solver.kind == LinearSolverKind::kAuto
                                      ? SpdSolver::Choose(plan_y_->S(), &solver_reason_)
                                      : options.linear_solver.kind;
    if (options.linear_solver.kind != LinearSolverKind::kAuto) solver_reason_ = "requested";
    LinearSolverOptions solver_options = options.linear_solver;
    solver_options.kind = kind;
    solver_y_ = SpdSolver::Create(solver_options);
    solver_y_->Analyze(plan_y_->S());
    // The fused sweeps need one S for both multipliers (X = Y, or no μ) and a diagonal W.
    const bool one_matrix = options.formulation == Formulation::kClassical ||
                            (options.formulation == Formulation::kDiscrete && shared_);
    if (kind == LinearSolverKind::kBanded && options.fuse_tridiagonal && nv_ == 0 && b == 1 &&
        one_matrix) {
      std::string why_not;
      sweeps_ = TridiagonalSweeps::Plan(nk_, nq_, pattern_, plan_y_->S(),
                                        IsMass(options.y_weight),
                                        options.linear_solver.relative_pivot, &why_not);
      fusion_ = sweeps_ ? " with fused tridiagonal sweeps (path graph, diagonal mass)"
                        : " (not fused: " + why_not + ")";
    }
    if (!shared_ && nc_ > 0 && options.formulation == Formulation::kDiscrete) {
      plan_x_.emplace(nk_, nq_, pattern_, b, !IsMass(options.x_weight), nc_);
      solver_x_ = SpdSolver::Create(solver_options);
      solver_x_->Analyze(plan_x_->S());
    }
  }
  rhs_ = Matrix::Zero(nk_, 2);
  free_x_dot_ = Vector::Zero(sweeps_ ? nq_ : 0);
  if (system_.HasConstantMass()) FactorizeMass(0.0, Vector::Zero(nq_), /*count=*/false);
}

const char* SparseMechanicalRhs::solver_name() const {
  return solver_y_ ? solver_y_->name() : "none";
}

const SpdSolverStats& SparseMechanicalRhs::solver_stats() const {
  static const SpdSolverStats kNone;
  return solver_y_ ? solver_y_->stats() : kNone;
}

void SparseMechanicalRhs::FactorizeMass(double t, ConstVectorRef x, bool count) {
  system_.MassBlocks(t, x, mass_blocks_.data());
  if (count) ++mutable_counters().factorizations;
  if (mass_.Factorize(mass_blocks_.data())) return;
  std::ostringstream os;
  os << "at t = " << t << ": " << mass_.Diagnose();
  throw Error(ReturnCode::kSingularMatrix, os.str());
}

bool SparseMechanicalRhs::Factorize(SpdSolver& solver, const SparseMatrix& S, const char* name,
                                    double t, bool count, int which) {
  if (count) ++mutable_counters().factorizations;
  if (solver.Factorize(S)) return false;
  const bool allowed = options_.rank_deficient == RankDeficient::kLeastSquares;
  if (allowed && S.rows() <= kLeastSquaresLimit) {
    if (least_squares_[which].size() != S.rows()) {  // the first rank loss sizes the storage
      dense_S_[which] = Matrix::Zero(S.rows(), S.rows());
      least_squares_[which].Resize(static_cast<int>(S.rows()));
    }
    dense_S_[which] = S;
    const int rank =
        least_squares_[which].Factorize(dense_S_[which], options_.linear_solver.relative_pivot);
    if (count && which == 0) RecordRankDeficiency(t, rank);
    return true;
  }
  std::ostringstream os;
  os << "at t = " << t << ": " << name << " (" << S.rows() << "×" << S.rows() << ", "
     << solver.name() << "): " << solver.Diagnose()
     << ". Check for redundant constraints, a degenerate configuration or a start value far "
        "from the constraint manifold";
  if (allowed) {
    os << "; the least-squares multipliers of the sparse path are dense, for at most "
       << kLeastSquaresLimit << " rows";
  } else {
    os << kRankDeficientHint;
  }
  throw Error(ReturnCode::kSingularMatrix, os.str());
}

void SparseMechanicalRhs::SolveLeastSquares(int which, MatrixRef B, int first_column,
                                            const double* y, const char* name,
                                            const char* multipliers, double t) {
  const double j_norm = Eigen::Map<const Vector>(J_.data(), J_.size()).norm();
  const bool discrete = options_.formulation == Formulation::kDiscrete;
  const bool baumgarte = options_.formulation == Formulation::kBaumgarte;
  const double scales[2] = {
      j_norm * Eigen::Map<const Vector>(y, nq_).norm() + d_.norm() +
          inverse_step() * compensation_P().norm(),
      j_norm * f_.norm() + acc_.norm() +
          (discrete ? inverse_step() * compensation_V().norm() : 0.0) +
          (baumgarte ? 2.0 * options_.alpha * V_.norm() +
                           options_.beta * options_.beta * P_.norm()
                     : 0.0)};
  SolveMinimumNorm(least_squares_[which], B, scales + first_column,
                   options_.inconsistency_tolerance, name, multipliers, t);
}

void SparseMechanicalRhs::BuildRowAndColumnLists() {
  const std::int64_t nnz = static_cast<std::int64_t>(pattern_.size());
  if (nnz >= std::numeric_limits<std::int32_t>::max()) {
    throw Error(ReturnCode::kIllInput, "the constraint Jacobian has more than 2^31 nonzeros");
  }
  for (std::int64_t e = 0; e < nnz; ++e) {
    const auto [r, c] = pattern_[e];
    if (r < 0 || r >= nk_ || c < 0 || c >= nq_) {
      std::ostringstream os;
      os << "Jacobian pattern entry " << e << " (" << r << ", " << c << ") is outside the "
         << nk_ << "×" << nq_ << " matrix J = [C; A]";
      throw Error(ReturnCode::kIllInput, os.str());
    }
  }
  std::vector<std::int32_t> order(nnz);
  std::iota(order.begin(), order.end(), 0);
  // Rows: the entries of each row in pattern order (a stable sort keeps a row-ordered pattern
  // as it is, so that J's values need no gather).
  std::stable_sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
    return pattern_[a].first < pattern_[b].first;
  });
  row_first_.assign(nk_ + 1, 0);
  row_col_.resize(nnz);
  bool identity = true;
  for (std::int64_t p = 0; p < nnz; ++p) {
    ++row_first_[pattern_[order[p]].first + 1];
    row_col_[p] = static_cast<std::int32_t>(pattern_[order[p]].second);
    if (order[p] != p) identity = false;
  }
  for (int r = 0; r < nk_; ++r) row_first_[r + 1] += row_first_[r];
  row_value_.clear();
  if (!identity) row_value_ = order;
  // Columns: by column, then by row (holonomic rows first).
  std::sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
    return pattern_[a].second != pattern_[b].second ? pattern_[a].second < pattern_[b].second
                                                    : pattern_[a].first < pattern_[b].first;
  });
  col_first_.assign(nq_ + 1, 0);
  col_holonomic_end_.assign(nq_, 0);
  col_row_.resize(nnz);
  col_value_ = order;
  for (std::int64_t p = 0; p < nnz; ++p) {
    const auto [r, c] = pattern_[order[p]];
    ++col_first_[c + 1];
    col_row_[p] = static_cast<std::int32_t>(r);
  }
  for (int c = 0; c < nq_; ++c) col_first_[c + 1] += col_first_[c];
  for (int c = 0; c < nq_; ++c) {
    std::int64_t p = col_first_[c];
    while (p < col_first_[c + 1] && col_row_[p] < nc_) ++p;
    col_holonomic_end_[c] = static_cast<std::int32_t>(p);
  }
}

void SparseMechanicalRhs::MultiplyJ(const double* v, double* out, std::int64_t rows) const {
  const double* J = J_.data();
  const std::int32_t* value = row_value_.empty() ? nullptr : row_value_.data();
  for (std::int64_t r = 0; r < rows; ++r) {
    double sum = 0.0;
    for (std::int64_t p = row_first_[r]; p < row_first_[r + 1]; ++p) {
      sum += J[value ? value[p] : p] * v[row_col_[p]];
    }
    out[r] = sum;
  }
}

namespace {

// rhs_λ[r] = (J f)_r + acc_r + h⁻¹ V_n,r and, with kMu, rhs_μ[r] = (C y)_r − d_r + h⁻¹ P_n,r for
// the rows r in [begin, end) of J in CSR (J[value[p]] or, with kIdentity, J[p]).
template <bool kIdentity, bool kMu, bool kCompensate>
DLM_SHORT_LOOPS void RowPass(std::int64_t begin, std::int64_t end, const std::int32_t* first,
             const std::int32_t* col, const std::int32_t* value, const double* J,
             const double* f, const double* y, const double* acc, const double* d,
             const double* Pn, const double* Vn, double inverse_h, double* rhs_mu,
             double* rhs_lambda) {
  for (std::int64_t r = begin; r < end; ++r) {
    double jf = 0.0, jy = 0.0;
    for (std::int64_t p = first[r]; p < first[r + 1]; ++p) {
      const double j = J[kIdentity ? p : value[p]];
      jf += j * f[col[p]];
      if (kMu) jy += j * y[col[p]];
    }
    rhs_lambda[r] = jf + VelocityCompensation<kCompensate>(acc[r], Vn[r], inverse_h);
    if (kMu) rhs_mu[r] = jy + PositionCompensation(d[r], Pn[r], inverse_h);
  }
}

}  // namespace

void SparseMechanicalRhs::BuildRightHandSides(const double* y, double inverse_h, bool with_mu) {
  const std::int32_t* first = row_first_.data();
  const std::int32_t* col = row_col_.data();
  const std::int32_t* value = row_value_.data();
  const double* J = J_.data();
  const double* Pn = compensation_P().data();
  const double* Vn = compensation_V().data();
  double* mu = rhs_.col(0).data();
  double* lambda = rhs_.col(1).data();
  const double* f = f_.data();
  const double* acc = acc_.data();
  const double* d = d_.data();
  const bool identity = row_value_.empty();
  if (with_mu) {
    if (identity) {
      RowPass<true, true, true>(0, nc_, first, col, value, J, f, y, acc, d, Pn, Vn, inverse_h,
                                mu, lambda);
      RowPass<true, false, true>(nc_, nk_, first, col, value, J, f, y, acc, d, Pn, Vn,
                                 inverse_h, mu, lambda);
    } else {
      RowPass<false, true, true>(0, nc_, first, col, value, J, f, y, acc, d, Pn, Vn, inverse_h,
                                 mu, lambda);
      RowPass<false, false, true>(nc_, nk_, first, col, value, J, f, y, acc, d, Pn, Vn,
                                  inverse_h, mu, lambda);
    }
    std::fill(mu + nc_, mu + nk_, 0.0);  // velocity-level rows have no μ
  } else if (identity) {
    RowPass<true, false, false>(0, nk_, first, col, value, J, f, y, acc, d, Pn, Vn, 0.0, mu,
                                lambda);
  } else {
    RowPass<false, false, false>(0, nk_, first, col, value, J, f, y, acc, d, Pn, Vn, 0.0, mu,
                                 lambda);
  }
}

namespace {

// For the columns of block k (b of them) of J in CSC: g = Jᵀ z₁ and, with kMu, gμ = Cᵀ z₀
// (holonomic rows only); then ẏ = f − Y g, ẋ = y − X gμ (ẋ = y without kMu), with Y, X the
// inverse mass block or the identity. Returns the sum of v − v over the values written (NaN
// when one of them is not finite).
template <bool kMu, int kB, bool kYMass, bool kXMass>
DLM_SHORT_LOOPS double ColumnPass(int blocks, int runtime_b, const std::int32_t* first, const std::int32_t* holonomic_end,
                  const std::int32_t* row, const std::int32_t* value, const double* J,
                  const double* z_lambda, const double* z_mu, const double* inverse,
                  const double* f, const double* y, double* x_dot, double* y_dot) {
  const int b = kB > 0 ? kB : runtime_b;
  double check = 0.0;
  double g[BlockDiagonalMass::kMaxBlockSize], gm[BlockDiagonalMass::kMaxBlockSize];
  for (int k = 0; k < blocks; ++k) {
    const int c0 = k * b;
    for (int i = 0; i < b; ++i) {
      const int c = c0 + i;
      // The holonomic rows feed both sums, the velocity-level rows λ's alone.
      double sum = 0.0, sum_mu = 0.0;
      std::int64_t p = first[c];
      if (kMu) {
        for (; p < holonomic_end[c]; ++p) {
          const double j = J[value[p]];
          sum += j * z_lambda[row[p]];
          sum_mu += j * z_mu[row[p]];
        }
      }
      for (; p < first[c + 1]; ++p) sum += J[value[p]] * z_lambda[row[p]];
      g[i] = sum;
      gm[i] = sum_mu;
    }
    const double* inv = inverse + static_cast<std::int64_t>(k) * b * b;
    for (int i = 0; i < b; ++i) {
      const int c = c0 + i;
      double u = g[i], um = gm[i];
      if (kB == 1) {
        if (kYMass) u *= inv[0];
        if (kMu && kXMass) um *= inv[0];
      } else {
        if (kYMass) {
          u = 0.0;
          for (int j = 0; j < b; ++j) u += inv[j * b + i] * g[j];
        }
        if (kMu && kXMass) {
          um = 0.0;
          for (int j = 0; j < b; ++j) um += inv[j * b + i] * gm[j];
        }
      }
      const double yd = f[c] - u;
      const double xd = kMu ? y[c] - um : y[c];
      y_dot[c] = yd;
      x_dot[c] = xd;
      check += (yd - yd) + (xd - xd);
    }
  }
  return check;
}

}  // namespace

namespace {

// ColumnPass with the formulation, block size and weights fixed at compile time (block sizes 1
// and 2 unrolled; others at run time).
template <bool kMu, int kB>
double ColumnPassFor(bool y_mass, bool x_mass, int blocks, int b, const std::int32_t* first,
                     const std::int32_t* holonomic_end, const std::int32_t* row,
                     const std::int32_t* value, const double* J, const double* z_lambda,
                     const double* z_mu, const double* inverse, const double* f, const double* y,
                     double* x_dot, double* y_dot) {
  auto pass = y_mass ? (x_mass ? &ColumnPass<kMu, kB, true, true> : &ColumnPass<kMu, kB, true, false>)
                     : (x_mass ? &ColumnPass<kMu, kB, false, true> : &ColumnPass<kMu, kB, false, false>);
  return pass(blocks, b, first, holonomic_end, row, value, J, z_lambda, z_mu, inverse, f, y,
              x_dot, y_dot);
}

}  // namespace

bool SparseMechanicalRhs::ApplyCorrections(const double* x_free, double* x_dot, double* y_dot,
                                           bool with_mu) const {
  const int b = mass_.block_size();
  const bool y_mass = IsMass(options_.y_weight), x_mass = IsMass(options_.x_weight);
  auto pass = with_mu ? (b == 1 ? &ColumnPassFor<true, 1> : b == 2 ? &ColumnPassFor<true, 2>
                                                                   : &ColumnPassFor<true, 0>)
                      : (b == 1 ? &ColumnPassFor<false, 1> : b == 2 ? &ColumnPassFor<false, 2>
                                                                    : &ColumnPassFor<false, 0>);
  const double check = pass(y_mass, x_mass, nq_ / b, b, col_first_.data(),
                            col_holonomic_end_.data(), col_row_.data(), col_value_.data(),
                            J_.data(), rhs_.col(1).data(), rhs_.col(0).data(),
                            mass_.inverse_blocks(), f_.data(), x_free, x_dot, y_dot);
  return check == 0.0;
}

void SparseMechanicalRhs::Violations(double t, const double* state, VectorRef P, VectorRef V) {
  Eigen::Map<const Vector> x(state, nq_);
  if (nk_ == 0) return;
  if (nc_ > 0) system_.Constraint(t, x, P);
  system_.JacobianValues(t, x, J_.data());
  MultiplyJ(state + nq_, V.data(), nk_);
  if (nc_ > 0) {
    system_.ConstraintTimeTerm(t, x, d_);
    V.head(nc_) -= d_;
  }
  if (nv_ > 0) {
    system_.VelocityConstraintRhs(t, x, b_);
    V.tail(nv_) -= b_;
  }
}

void SparseMechanicalRhs::EvaluateForOutput(double t, const double* state) {
  Compute(t, state, scratch_dot_.data(), /*count=*/false);
}

void SparseMechanicalRhs::AccelerationTerms(double t, const double* state, VectorRef acc) {
  Eigen::Map<const Vector> x(state, nq_), y(state + nq_, nq_);
  if (nc_ > 0) system_.AccelerationTerm(t, x, y, acc.head(nc_));
  if (nv_ > 0) system_.VelocityAccelerationTerm(t, x, y, acc.tail(nv_));
}

void SparseMechanicalRhs::ReportSweepPivot(double t) {
  // The banded back end refuses the same S by the same rule and says why (rank, size).
  plan_y_->Evaluate(J_.data(), mass_.inverse_blocks());
  Factorize(*solver_y_, plan_y_->S(), "J Y Jᵀ", t, /*count=*/false);
  std::ostringstream os;
  os << "at t = " << t << ": J Y Jᵀ (" << nk_ << "×" << nk_
     << ", fused tridiagonal sweeps): the pivot d = " << sweeps_->pivot()
     << " at elimination step " << sweeps_->pivot_step() + 1 << " of " << nk_ << " (row "
     << sweeps_->pivot_row() << ", from 0) is not above the floor " << sweeps_->pivot_floor()
     << " = relative_pivot · max |S_jj|. Check for redundant constraints, a degenerate "
        "configuration or a start value far from the constraint manifold";
  throw Error(ReturnCode::kSingularMatrix, os.str());
}

bool SparseMechanicalRhs::ComputeBySweeps(double t, const double* state, double* state_dot,
                                          bool count, bool with_mu) {
  Eigen::Map<const Vector> x(state, nq_), y(state + nq_, nq_);
  if (!system_.HasConstantMass()) FactorizeMass(t, x, count);
  const bool y_mass = IsMass(options_.y_weight);
  if (has_free_motion()) {
    // The sweeps write state_dot: keep the free ẋ aside. W = M⁻¹ takes B + F = M · (M⁻¹ (B + F))
    // (the sweeps run on a diagonal mass only).
    EvaluateFreeMotion(t, state, state_dot);
    std::copy(state_dot, state_dot + nq_, free_x_dot_.data());
    for (int i = 0; i < nq_; ++i) {
      f_[i] = y_mass ? mass_blocks_[i] * state_dot[nq_ + i] : state_dot[nq_ + i];
    }
  } else {
    system_.Forces(t, x, y, f_);
    if (!y_mass) mass_.SolveInPlace(f_.data());  // W = I: the sweeps take M⁻¹ (B + F)
  }
  system_.JacobianValues(t, x, J_.data());
  if (nc_ > 0) system_.AccelerationTerm(t, x, y, acc_);
  if (with_mu) system_.ConstraintTimeTerm(t, x, d_);
  if (count) ++mutable_counters().factorizations;
  TridiagonalSweeps::Inputs in{J_.data(),  mass_.inverse_blocks(), f_.data(),
                               y.data(),   acc_.data(),            d_.data(),
                               compensation_P().data(), compensation_V().data(), inverse_step()};
  TridiagonalSweeps::Outputs out{state_dot, state_dot + nq_, lambda_.data(), mu_.data()};
  switch (sweeps_->Run(in, out, with_mu)) {
    case TridiagonalSweeps::Status::kOk:
      if (has_free_motion()) {  // ẋ = ẋ_free + X Cᵀ μ: the sweeps started from y
        for (int i = 0; i < nq_; ++i) state_dot[i] += free_x_dot_[i] - y[i];
      }
      return true;
    case TridiagonalSweeps::Status::kPivot:
      if (options_.rank_deficient == RankDeficient::kLeastSquares) return false;
      ReportSweepPivot(t);
      return true;
    case TridiagonalSweeps::Status::kNonFinite:  // throws unless it was a false alarm
      internal::CheckFinite(t, state_dot, 2 * nq_, nq_);
      return true;
  }
  return true;
}

void SparseMechanicalRhs::Compute(double t, const double* state, double* state_dot, bool count) {
  const bool discrete = options_.formulation == Formulation::kDiscrete;
  const bool with_mu = discrete && nc_ > 0;
  if (sweeps_ && ComputeBySweeps(t, state, state_dot, count, with_mu)) return;
  Eigen::Map<const Vector> x(state, nq_), y(state + nq_, nq_);
  if (!system_.HasConstantMass()) FactorizeMass(t, x, count);
  const double* x_free = state + nq_;  // ẋ before the corrections: y, or the free motion's ẋ
  if (has_free_motion()) {
    EvaluateFreeMotion(t, state, state_dot);  // (ẋ, M⁻¹ (B + F))
    std::copy(state_dot + nq_, state_dot + 2 * nq_, f_.data());
    x_free = state_dot;  // ApplyCorrections reads each component before it writes it
  } else {
    system_.Forces(t, x, y, f_);
    mass_.SolveInPlace(f_.data());  // f_ = M⁻¹ (B + F)
  }
  if (nk_ > 0) {
    system_.JacobianValues(t, x, J_.data());
    if (nc_ > 0) system_.AccelerationTerm(t, x, y, acc_.head(nc_));
    if (nv_ > 0) system_.VelocityAccelerationTerm(t, x, y, acc_.tail(nv_));
    if (with_mu) system_.ConstraintTimeTerm(t, x, d_);
    plan_y_->Evaluate(J_.data(), mass_.inverse_blocks());
    const bool deficient = Factorize(*solver_y_, plan_y_->S(), "J Y Jᵀ", t, count);
    BuildRightHandSides(state + nq_, inverse_step(), with_mu);
    if (options_.formulation == Formulation::kBaumgarte) {
      Violations(t, state, P_, V_);
      rhs_.col(1) += (2.0 * options_.alpha) * V_;
      rhs_.col(1).head(nc_) += (options_.beta * options_.beta) * P_;
    }
    if (with_mu && shared_) {
      // One factorisation, one two-column solve.
      if (deficient) {
        SolveLeastSquares(0, rhs_, 0, state + nq_, "J Y Jᵀ", "the multipliers (mu, lambda)", t);
      } else {
        solver_y_->Solve(rhs_);
      }
    } else {
      if (deficient) {
        SolveLeastSquares(0, rhs_.rightCols(1), 1, state + nq_, "J Y Jᵀ", "the multiplier lambda",
                          t);
      } else {
        solver_y_->Solve(rhs_.rightCols(1));
      }
      if (with_mu) {
        plan_x_->Evaluate(J_.data(), mass_.inverse_blocks());
        if (Factorize(*solver_x_, plan_x_->S(), "C X Cᵀ", t, count, 1)) {
          SolveLeastSquares(1, rhs_.topLeftCorner(nc_, 1), 0, state + nq_, "C X Cᵀ",
                            "the multiplier mu", t);
        } else {
          solver_x_->Solve(rhs_.topLeftCorner(nc_, 1));
        }
      }
    }
    lambda_ = -rhs_.col(1);
    if (with_mu) mu_ = -rhs_.col(0).head(nc_);
  }
  // ẋ = y + X Cᵀ μ,  ẏ = M⁻¹ f + Y Jᵀ λ  (λ = −z₁, μ = −z₀)
  if (!ApplyCorrections(x_free, state_dot, state_dot + nq_, with_mu)) {
    internal::CheckFinite(t, state_dot, 2 * nq_, nq_);
  }
}

}  // namespace dlm

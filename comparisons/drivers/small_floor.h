// SPDX-License-Identifier: BSD-3-Clause
// The lower bound of `dlm bench rhs` for a small dense model (Andrews, the car axis, the
// pendulum): the right-hand side of MechanicalRhs with the discrete multiplier and
// X = Y = M⁻¹ (docs/method.md §3), written out for compile-time sizes N = nq, K = nc:
//
//   one pass over the model (Model::Evaluate, called non-virtually: M, B + F, C, d, Ċy − ḋ),
//   M = L Lᵀ (unless constant), f = M⁻¹ (B + F), W = M⁻¹ Cᵀ, S = C W = L_S L_Sᵀ,
//   [z_μ z_λ] = S⁻¹ [C y − d + P_n/h,  C f + Ċy − ḋ + V_n/h]   (one two-column solve),
//   ẋ = y − W z_μ,  ẏ = f − W z_λ
//
// with fixed-size Eigen matrices (and SolveColumnsInPlace, as dlm's kernel) and nothing else: no
// dispatch, no virtual calls into a kernel, no pivot or finiteness checks, no counters. What dlm
// adds over the model's own arithmetic is what `dlm bench rhs` measures against it.
#ifndef DLM_COMPARISONS_DRIVERS_SMALL_FLOOR_H_
#define DLM_COMPARISONS_DRIVERS_SMALL_FLOOR_H_

#include <Eigen/Cholesky>

#include "dlm/internal/dense_multiplier_kernel.h"
#include "dlm/mechanical_system.h"
#include "dlm/stepped_rhs.h"

namespace dlm {

template <class Model, int N, int K>
class SmallFloorRhs : public SteppedRhs {
 public:
  // The model must have nq() == N and nc() == K and outlive this object.
  explicit SmallFloorRhs(const Model& model) : model_(model) {
    InitStepStart(K, K);
    if (model_.HasConstantMass()) {
      model_.Mass(0.0, Vector::Zero(N), M_);
      llt_M_.compute(M_);
    }
  }

  int state_size() const override { return 2 * N; }
  int num_position_residuals() const override { return K; }
  int num_velocity_residuals() const override { return K; }
  int num_lambda() const override { return K; }

  void Violations(double t, const double* state, VectorRef P, VectorRef V) override {
    const Eigen::Map<const VecN> x(state), y(state + N);
    EvaluationOutputs out;
    out.P = P.data(), out.C = C_.data(), out.d = d_.data();
    model_.Model::Evaluate(t, x, y, out);
    V = C_ * y - d_;
  }
  void EvaluateForOutput(double t, const double* state) override {
    Compute(t, state, scratch_.data(), false);
  }
  const Vector& lambda() const override { return lambda_; }
  const Vector& mu() const override { return mu_; }

 private:
  using VecN = Eigen::Matrix<double, N, 1>;

  void Compute(double t, const double* state, double* state_dot, bool) override {
    const Eigen::Map<const VecN> x(state), y(state + N);
    Eigen::Map<VecN> x_dot(state_dot), y_dot(state_dot + N);
    const bool constant_mass = model_.HasConstantMass();
    EvaluationOutputs out;
    out.M = constant_mass ? nullptr : M_.data();
    out.f = f_.data(), out.C = C_.data(), out.d = d_.data(), out.acc = acc_.data();
    model_.Model::Evaluate(t, x, y, out);
    if (!constant_mass) llt_M_.compute(M_);
    llt_M_.solveInPlace(f_);
    W_ = C_.transpose();
    SolveColumnsInPlace(llt_M_, W_);
    S_.noalias() = C_ * W_;
    llt_S_.compute(S_);
    const double ih = inverse_step();
    R_.col(0).noalias() = C_ * y;
    R_.col(0) += ih * step_start().P - d_;
    R_.col(1).noalias() = C_ * f_;
    R_.col(1) += acc_ + ih * step_start().V;
    SolveColumnsInPlace(llt_S_, R_);
    x_dot = y;
    x_dot.noalias() -= W_ * R_.col(0);
    y_dot = f_;
    y_dot.noalias() -= W_ * R_.col(1);
    mu_ = -R_.col(0);
    lambda_ = -R_.col(1);
  }

  const Model& model_;
  Eigen::Matrix<double, N, N> M_;
  Eigen::LLT<Eigen::Matrix<double, N, N>> llt_M_;
  VecN f_;
  Eigen::Matrix<double, K, N> C_;
  Eigen::Matrix<double, N, K> W_;
  Eigen::Matrix<double, K, K> S_;
  Eigen::LLT<Eigen::Matrix<double, K, K>> llt_S_;
  Eigen::Matrix<double, K, 1> d_, acc_;
  Eigen::Matrix<double, K, 2> R_;
  Vector lambda_ = Vector::Zero(K), mu_ = Vector::Zero(K), scratch_ = Vector::Zero(2 * N);
};

}  // namespace dlm

#endif  // DLM_COMPARISONS_DRIVERS_SMALL_FLOOR_H_

// The right-hand side of a constrained mechanical system with its multipliers solved in every
// evaluation (method.md §3): the discrete multiplier (formulation B, the method) or the classical
// one (formulation A). This is the core of dlm; the adapters call it from SUNDIALS callbacks.
#ifndef DLM_CONSTRAINED_RHS_H_
#define DLM_CONSTRAINED_RHS_H_

#include <string>

#include "dlm/dense_cholesky.h"
#include "dlm/formulation.h"
#include "dlm/mechanical_system.h"
#include "dlm/step_start.h"

namespace dlm {

struct ConstrainedRhsOptions {
  // Which multiplier: discrete (method.md §3, formulation B) or classical (formulation A).
  Formulation formulation = Formulation::kDiscrete;
  // X in ẋ = y + X Cᵀ μ. Inverse mass (= Y) lets one factorisation serve μ and λ.
  Weighting x_weight = Weighting::kInverseMass;

  // True when the options are usable; otherwise *why says which field is wrong.
  bool IsValid(std::string* why) const;
};

// What the evaluations have done so far in a run. Each counter counts exactly what it names.
struct RhsCounters {
  long rhs_evals = 0;       // calls of Evaluate (diagnostic calls excluded)
  long factorizations = 0;  // Cholesky factorisations (of M, C M⁻¹ Cᵀ, C Cᵀ) in Evaluate
  long step_starts = 0;     // calls of BeginStep
  double max_abs_P = 0.0;   // max over step starts of ‖P_n‖∞
  double max_abs_V = 0.0;   // max over step starts of ‖V_n‖∞
};

// Evaluates, at (t, x, y) with the compensation terms of the current step start,
//
//   discrete:  μ = −(C X Cᵀ)⁻¹ (C y − d + P_n/h)
//              λ = −(C M⁻¹ Cᵀ)⁻¹ (C M⁻¹ f + Ċy − ḋ + V_n/h)
//   classical: μ = 0,   λ = −(C M⁻¹ Cᵀ)⁻¹ (C M⁻¹ f + Ċy − ḋ)
//
//   ẋ = y + X Cᵀ μ,   ẏ = M⁻¹ (f + Cᵀ λ)          (f = B + F, Y = M⁻¹)
//
// All storage is sized in the constructor; BeginStep and Evaluate allocate nothing. The model
// must outlive this object.
class ConstrainedRhs {
 public:
  // Throws Error(kIllInput) when the options are invalid.
  ConstrainedRhs(const MechanicalSystem& system, const ConstrainedRhsOptions& options);

  const MechanicalSystem& system() const { return system_; }
  const ConstrainedRhsOptions& options() const { return options_; }
  int nq() const { return nq_; }
  int nc() const { return nc_; }
  // Length of the state vector (x, y): 2 nq.
  int state_size() const { return 2 * nq_; }

  // Freezes the step start (t_n, x_n, y_n) for a step of size h > 0: computes P_n and V_n
  // (for both formulations, so that the violation is monitored alike) and updates the counters.
  void BeginStep(double t_n, const double* state_n, double h);
  // Changes h of the current step start, keeping t_n, P_n, V_n (a step size chosen after the
  // start was recorded). h > 0.
  void SetStepSize(double h);
  const StepStart& step_start() const { return start_; }

  // state_dot = (ẋ, ẏ) at (t, state) for the current step start. Throws Error(kSingularMatrix)
  // when C M⁻¹ Cᵀ, C Cᵀ or M is refused, Error(kNonFinite) when the result holds NaN or Inf.
  void Evaluate(double t, const double* state, double* state_dot);
  // As Evaluate, into internal scratch storage, without touching the counters: for reporting
  // the multipliers at an output time.
  void EvaluateForOutput(double t, const double* state);

  // λ and μ of the last evaluation, in method.md's signs (m each).
  const Vector& lambda() const { return lambda_; }
  const Vector& mu() const { return mu_; }

  // P(x,t) and V = C y − d at (t, state) (m each).
  void Violations(double t, const double* state, VectorRef P, VectorRef V);

  const RhsCounters& counters() const { return counters_; }
  void ResetCounters() { counters_ = RhsCounters(); }

 private:
  void Compute(double t, const double* state, double* state_dot, bool count);
  void FactorizeMass(double t, ConstVectorRef x, bool count);
  void FactorizeOrThrow(DenseCholesky& chol, const Matrix& A, const char* name, double t,
                        bool count);

  const MechanicalSystem& system_;
  const ConstrainedRhsOptions options_;
  const int nq_;
  const int nc_;
  StepStart start_;
  RhsCounters counters_;

  // Workspace, sized once.
  Matrix M_;            // n×n mass matrix
  DenseCholesky chol_M_;
  Matrix C_;            // m×n constraint Jacobian
  Matrix W_;            // n×m, M⁻¹ Cᵀ
  Matrix S_;            // m×m, C M⁻¹ Cᵀ (= C Y Cᵀ, and C X Cᵀ when X = M⁻¹)
  DenseCholesky chol_S_;
  Matrix S_x_;          // m×m, C Cᵀ (X = I only)
  DenseCholesky chol_S_x_;
  Matrix rhs_;          // m×2: column 0 for μ, column 1 for λ
  Vector f_;            // n, B + F, then M⁻¹ (B + F)
  Vector acc_;          // m, Ċy − ḋ
  Vector d_;            // m
  Vector lambda_;       // m
  Vector mu_;           // m
  Vector scratch_dot_;  // 2n, for EvaluateForOutput
};

}  // namespace dlm

#endif  // DLM_CONSTRAINED_RHS_H_

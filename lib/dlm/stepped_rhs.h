// SPDX-License-Identifier: BSD-3-Clause
// clang-format off
/// \file
/// The seam between the multiplier formulations and the SUNDIALS adapters: a right-hand side
/// that serves one step at a time (docs/method.md §3). For a step [t_n, t_n + h] the adapter calls
/// BeginStep(t_n, state_n, h), which freezes the compensation terms P_n and V_n; every RHS
/// evaluation of that step's stages then uses them. MakeConstrainedRhs (constrained_rhs.h) makes
/// one for a model: dense, sparse, or first-order (x state; the others x, y). One forward Euler
/// step by hand (state and state_dot hold state_size() doubles):
/// \code
///   rhs->BeginStep(t, state, h);         // freezes P_n, V_n
///   rhs->Evaluate(t, state, state_dot);  // the constrained motion
///   for (int i = 0; i < rhs->state_size(); ++i) state[i] += h * state_dot[i];
/// \endcode
// clang-format on
#ifndef DLM_STEPPED_RHS_H_
#define DLM_STEPPED_RHS_H_

#include <functional>
#include <limits>
#include <string>

#include "dlm/core_export.h"
#include "dlm/mechanical_system.h"
#include "dlm/step_start.h"

namespace dlm {

/// What the evaluations have done so far in a run. Each counter counts exactly what it names.
struct DLM_CORE_EXPORT RhsCounters {
  long rhs_evals = 0;       ///< calls of Evaluate (EvaluateForOutput excluded)
  long factorizations = 0;  ///< matrix factorisations made by Evaluate (M or G, C Z Cᵀ, …)
  long step_starts = 0;     ///< calls of BeginStep and RecordState
  double max_abs_P = 0.0;   ///< max over step starts (and recorded states) of ‖P_n‖∞
  double max_abs_V = 0.0;   ///< max over step starts (and recorded states) of ‖V_n‖∞
  /// Evaluations whose J Z Jᵀ was rank-deficient (solved by least squares,
  /// MultiplierOptions::rank_deficient).
  long rank_deficient_evals = 0;
  /// Smallest numerical rank of J Z Jᵀ met by Evaluate; −1 while every factorisation had full
  /// rank.
  long min_rank = -1;
  /// t of the first evaluation that met min_rank (NaN while min_rank is −1).
  double min_rank_t = std::numeric_limits<double>::quiet_NaN();
};

/// The FREE motion of a model at (t, state), written into state_dot (the state's length): for a
/// mechanical state (x, y) the pair (ẋ, M⁻¹ (B + F)) — ẋ = y for an ordinary model —, for a
/// first-order state G⁻¹ (B + F): an existing code's RHS for the unconstrained dynamics, as the
/// plugins take it. Returns 0 on success, > 0 for a recoverable failure (the integrator may retry
/// with a smaller step), < 0 for an unrecoverable one.
using FreeMotionFn = std::function<int(double t, const double* state, double* state_dot)>;

/// A right-hand side that serves one step at a time (see the top of this file).
class DLM_CORE_EXPORT SteppedRhs {
 public:
  virtual ~SteppedRhs() = default;

  /// Length of the SUNDIALS state vector.
  virtual int state_size() const = 0;
  /// Number of position residuals P (holonomic constraints).
  virtual int num_position_residuals() const = 0;
  /// Number of velocity residuals V (C y − d, then A y − b); 0 for first-order systems.
  virtual int num_velocity_residuals() const = 0;
  /// Number of multipliers λ (and of μ: num_position_residuals()).
  virtual int num_lambda() const = 0;

  /// The residuals P(x,t) and V at (t, state); sizes as above.
  virtual void Violations(double t, const double* state, VectorRef P, VectorRef V) = 0;

  /// Freezes the step start (t_n, state_n) for a step of size h > 0: P_n, V_n for the
  /// compensation terms, and the counters' max violations. Throws Error(kIllInput) for h ≤ 0.
  void BeginStep(double t_n, const double* state_n, double h);
  /// Changes h of the current step start, keeping t_n, P_n, V_n. h > 0.
  void SetStepSize(double h);
  /// Evaluations until the next BeginStep or SetStepSize use no compensation terms (P_n/h and
  /// V_n/h count as zero): for auxiliary calls that serve no step, such as a multistep
  /// integrator's initial calls, where no step size exists yet.
  void SuspendCompensation();
  /// The current step start (t_n, h, P_n, V_n).
  const StepStart& step_start() const { return start_; }
  /// 1/h of the current step start, 1/γ at a corrector, or 0 while compensation is suspended.
  double inverse_step() const { return inverse_h_; }

  /// The corrector of an implicit method, state = a + γ f(t, state) (CVODE's BDF; docs/method.md
  /// "At an implicit corrector"): until the next BeginStep, SetStepSize or SuspendCompensation,
  /// every evaluation at (t, state = (x, y)) imposes the constraints at the corrector's solution,
  ///     C ẋ = (C (x − a_x) − P(x, t)) / γ,    J ẏ = (J (y − a_y) − V(x, y, t)) / γ,
  /// linearised about the evaluated point, so that P = V = 0 where the corrector converges. It
  /// does so through per-evaluation compensation terms (CorrectorTerms) with 1/γ in place of
  /// 1/h. `a` has state_size() values (copied); γ > 0 and finite, else Error(kIllInput).
  void SetCorrector(double gamma, const double* a);
  /// Whether SetCorrector is in force.
  bool at_corrector() const { return at_corrector_; }
  /// With `on`, corrector evaluations also carry the term −∂V/∂x·(a_x + γ ẋ − x)/γ in J ẏ
  /// (zero where the corrector converges; it removes the O(1/γ) part of the RHS's Jacobian, so
  /// that Newton converges with a Jacobian of the free motion or one reused across γ). From two
  /// AccelerationTerms and one more evaluation of the formulation per call. Off by default.
  void set_corrector_coupling(bool on) { corrector_coupling_ = on; }
  /// A state the integrator produced outside BeginStep (the corrected state of each step of
  /// CVODE's BDF): its violations enter counters().max_abs_P and max_abs_V, and it counts as a
  /// step start.
  void RecordState(double t, const double* state);
  /// out = w projected onto the tangent space of the constraints at (t, state) in the metric
  /// of the weightings (X, Y; Z for first order): out_x = w_x − X Cᵀ (C X Cᵀ)⁻¹ C w_x,
  /// out_y = w_y − Y Jᵀ (J Y Jᵀ)⁻¹ J w_y (the coupling ∂V/∂x·w_x is left out). One evaluation of
  /// the formulation with w as the free motion (the discrete formulation only; counts its
  /// factorisations, not an RHS evaluation). For CVODE's error estimate.
  virtual void ProjectOntoTangent(double t, const double* state, const double* w, double* out);
  /// The terms the formulations add as P_n and V_n: the step start's, or at a corrector those
  /// of the last evaluation (CorrectorTerms).
  const Vector& compensation_P() const { return at_corrector_ ? corrector_P_ : start_.P; }
  /// See compensation_P.
  const Vector& compensation_V() const { return at_corrector_ ? corrector_V_ : start_.V; }

  /// state_dot = f(t, state) for the current step start (or corrector); counts one evaluation.
  /// Throws Error(kSingularMatrix) or Error(kNonFinite) with a message naming the time.
  void Evaluate(double t, const double* state, double* state_dot) {
    ++counters_.rhs_evals;
    if (at_corrector_) {
      EvaluateAtCorrector(t, state, state_dot);
      return;
    }
    Compute(t, state, state_dot, /*count=*/true);
  }
  /// As Evaluate into internal scratch storage, counting nothing: for reporting the multipliers
  /// at an output time.
  virtual void EvaluateForOutput(double t, const double* state) = 0;

  /// λ of the last evaluation, in docs/method.md's signs.
  virtual const Vector& lambda() const = 0;
  /// μ of the last evaluation, in docs/method.md's signs.
  virtual const Vector& mu() const = 0;

  /// Replaces the model's forces and mass solve by `free_motion` (see FreeMotionFn): every
  /// evaluation then takes the unconstrained ẋ and M⁻¹ (B + F) (or G⁻¹ (B + F)) from it and adds
  /// the multipliers' corrections; the model's Forces is not called, its Mass (or G) still
  /// defines the weights M⁻¹. An empty function restores the model's Forces and Mass. A nonzero
  /// return makes Evaluate throw Error(kRecoverable) (> 0) or Error(kCallbackFailed) (< 0),
  /// naming the time and the value. Calling it allocates nothing beyond what `free_motion` does.
  virtual void set_free_motion(FreeMotionFn free_motion) { free_motion_ = std::move(free_motion); }
  /// Whether a free-motion function is set (or ProjectOntoTangent runs).
  bool has_free_motion() const {
    return static_cast<bool>(free_motion_) || projection_input_ != nullptr;
  }

  /// The compensation terms that make Compute impose SetCorrector's conditions at (t, state)
  /// with 1/γ (compensated_rhs.h: ρ_μ = C y − d + P_eff/γ, ρ_λ = J M⁻¹ f + acc + V_eff/γ):
  ///     P_eff = P(x) − C (x − a_x) + γ d,    V_eff = J a_y − [d; b] − γ [Ċy − ḋ; Ȧy − ḃ].
  /// The default is for a mechanical state (x, y) (Violations and AccelerationTerms); a
  /// first-order one overrides it (P_eff = P − C (x − a) + γ d).
  virtual void CorrectorTerms(double t, const double* state, const double* a, double gamma,
                              VectorRef P_eff, VectorRef V_eff);

  /// Which linear-algebra back end solves C Z Cᵀ, and why it was chosen (for --stats).
  virtual std::string LinearSolverDescription() const { return "dense"; }

  /// What the evaluations have done since construction or the last ResetCounters().
  const RhsCounters& counters() const { return counters_; }
  /// Sets every counter to zero.
  void ResetCounters() { counters_ = RhsCounters(); }

 protected:
  /// Sizes the step-start storage; call from the derived constructor.
  void InitStepStart(int num_P, int num_V);
  /// The formulation's evaluation; increments counters().factorizations when `count`.
  virtual void Compute(double t, const double* state, double* state_dot, bool count) = 0;
  /// The counters, for the derived classes' evaluations.
  RhsCounters& mutable_counters() { return counters_; }
  /// Calls the free-motion function (has_free_motion() must hold); throws as set_free_motion
  /// says for a nonzero return.
  void EvaluateFreeMotion(double t, const double* state, double* state_dot) const;
  /// Throws Error(kNonFinite) naming the first non-finite component of the free motion's output.
  [[noreturn]] void ThrowNonFiniteFreeMotion(double t, const double* state_dot) const;
  /// acc = [Ċy − ḋ; Ȧy − ḃ] at (t, state), as Compute takes it (num_velocity_residuals()
  /// values); for CorrectorTerms. The default throws Error(kIllInput) (no velocity rows).
  virtual void AccelerationTerms(double t, const double* state, VectorRef acc);
  /// Compute at `compute_state` with w as the free motion, compensation_P()/_V() as set in
  /// corrector_P_/V_ by the caller (ProjectionTerms) and 1/h = 1; restores the mode after.
  void ComputeProjection(double t, const double* compute_state, const double* w, double* out);
  /// For ProjectOntoTangent overrides: the corrector's storage.
  Vector& projection_P() { return corrector_P_; }
  /// See projection_P.
  Vector& projection_V() { return corrector_V_; }
  /// Sizes the corrector's scratch storage (once).
  void SizeCorrectorStorage();
  /// Counts a rank-deficient evaluation at t with numerical rank `rank` (min_rank, min_rank_t).
  void RecordRankDeficiency(double t, long rank) {
    ++counters_.rank_deficient_evals;
    if (counters_.min_rank < 0 || rank < counters_.min_rank) {
      counters_.min_rank = rank;
      counters_.min_rank_t = t;
    }
  }

 private:
  /// Evaluate at a corrector: the terms of CorrectorTerms, then Compute (twice with the
  /// coupling term).
  void EvaluateAtCorrector(double t, const double* state, double* state_dot);

  StepStart start_;
  const double* projection_input_ = nullptr;  ///< w while ProjectOntoTangent runs
  double inverse_h_ = 0.0;
  bool at_corrector_ = false;
  bool corrector_coupling_ = false;
  double gamma_ = 0.0;
  Vector corrector_a_;         ///< a of SetCorrector (state size)
  Vector corrector_P_;         ///< P_eff of the last corrector evaluation
  Vector corrector_V_;         ///< V_eff of the last corrector evaluation
  Vector corrector_state_;     ///< scratch (state size)
  Vector corrector_scratch_;   ///< scratch (num_velocity_residuals() values)
  Vector corrector_V2_;        ///< scratch (num_velocity_residuals() values)
  Vector corrector_Pscratch_;  ///< scratch (num_position_residuals() values)
  RhsCounters counters_;
  FreeMotionFn free_motion_;  ///< empty: the model's Forces and Mass give the free motion
};

}  // namespace dlm

#endif  // DLM_STEPPED_RHS_H_

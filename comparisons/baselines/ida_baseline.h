// SPDX-License-Identifier: BSD-3-Clause
// IdaBaseline, the IDA baselines of docs/method.md §6: the constrained mechanical system as a DAE
// for SUNDIALS IDA (variable-order, variable-step BDF), its residual and Jacobian generated from
// the MechanicalSystem that dlm integrates, as dlm evaluates it (the dense residual is one
// MechanicalSystem::Evaluate pass; d only for IsRheonomic models; the Jacobian analytic from the
// model's tangents where it has them). With J = [C; A], f = B + F, V = [C y − d; A y − b]:
//
//   ida-index3:  ẋ − y = 0,          M ẏ − f − Jᵀλ = 0,   [P; A y − b] = 0      u = (x, y, λ)
//   ida-index2:  ẋ − y = 0,          M ẏ − f − Jᵀλ = 0,   V = 0                 u = (x, y, λ)
//   ida-ggl:     ẋ − y − Cᵀμ = 0,    M ẏ − f − Jᵀλ = 0,   V = 0,   P = 0       u = (x, y, λ, μ)
//
// λ has m + nv entries, μ m (μ = 0 analytically); docs/method.md §3's signs (the pendulum at rest
// has λ = −m g/(2l)); the residual rows are ordered like u. The start values are consistent by
// construction (StartValues; IDACalcIC is not called), after an inconsistent start has been
// projected (ConsistentStart). Why each option is set as it is, how the Jacobian and its pattern
// are generated, where each formulation fails: docs/notes/ida_baseline.md.
#ifndef DLM_COMPARISONS_BASELINES_IDA_BASELINE_H_
#define DLM_COMPARISONS_BASELINES_IDA_BASELINE_H_

#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nvector.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dlm/internal/callback_guard.h"
#include "dlm/mechanical_system.h"
#include "dlm/run_summary.h"

namespace dlm {

// Which DAE IDA integrates (see the top of this file).
enum class IdaFormulation {
  kIndex3,  // "ida-index3": 0 = P (and A y − b); u = (x, y, λ).
  kIndex2,  // "ida-index2": 0 = C y − d (and A y − b); u = (x, y, λ); P drifts.
  kGgl,     // "ida-ggl": stabilised index 2, ẋ = y + Cᵀμ, 0 = P and 0 = V; u = (x, y, λ, μ).
};

const char* ToString(IdaFormulation formulation);
// Parses "ida-index3"/"ida-index2"/"ida-ggl"; false on an unknown name.
bool FromString(const std::string& name, IdaFormulation* formulation);
std::vector<std::string> IdaFormulationNames();

struct IdaOptions {
  // The DAE that IDA integrates.
  IdaFormulation formulation = IdaFormulation::kGgl;
  // Relative tolerance of IDA's local error test (all components), > 0.
  double rtol = 1e-8;
  // Absolute tolerance of the positions and velocities, > 0.
  double atol = 1e-10;
  // Absolute tolerance of the multipliers λ, μ (IDASVtolerances), > 0; 0 means atol. It also
  // sets their weight in the Newton convergence test, which IDA never suppresses.
  double multiplier_atol = 0.0;
  // Absolute tolerance of μ (GGL), > 0; 0 means multiplier_atol. μ vanishes along the solution:
  // a large value leaves it out of the Newton convergence test, as experts set it.
  double mu_atol = 0.0;
  // Leave the multipliers (IDASetId 0) out of the local error test (IDASetSuppressAlg).
  bool suppress_alg = true;
  // Index 3 only: leave the velocities out of the local error test too (needs suppress_alg).
  bool exclude_index3_velocities = true;
  // Multiply the weights of the higher-index variables by powers of the step size h (in the
  // Newton convergence test, and in the error test where they are not left out): index 3
  // y × h, λ × h²; index 2 and GGL λ × h, μ × h (IDAWFtolerances; docs/notes/ida_baseline.md §4).
  bool scale_by_step = true;
  // Highest BDF order IDA may use, 1 … 5.
  int max_order = 5;
  // Budget of accepted steps for one Run, > 0.
  long max_steps = 500000;
  // Output times between t0 and t_end from IDA's interpolating polynomial (IDAGetDky)
  // instead of stop times (IDASetStopTime, which shortens the step that reaches each one).
  bool interpolate_outputs = true;
  // IDA keeps h unchanged while its tentative ratio h_new/h lies in [1, fixed_step_max) and
  // grows it only beyond (IDASetEtaFixedStepBounds(1, fixed_step_max); IDA's default 2, the
  // DASSL rule), > 1.
  double fixed_step_max = 2.0;
  // First step size, ≥ 0 (0: IDA's own estimate).
  double initial_step = 0.0;
  // Largest step size, ≥ 0 (0: unlimited).
  double max_step = 0.0;
  // "dense" (SUNLinSol_Dense, IDA's difference-quotient Jacobian) or "klu" (SUNLinSol_KLU with
  // the generated sparse Jacobian).
  std::string linear_solver = "dense";
  // With "dense": the generated Jacobian of "klu" (exact blocks and grouped difference
  // quotients; docs/notes/ida_baseline.md §4) scattered into the dense matrix; false: IDA's own
  // difference-quotient Jacobian, one residual per column (for comparison).
  bool generated_jacobian = true;
  // The generated Jacobian entirely analytic where the model gives its second-order terms
  // (MechanicalSystem::HasTangents; dense path, no velocity-level constraints): no difference
  // quotients. false: the x, y columns by grouped difference quotients (for tests).
  bool analytic_jacobian = true;
  // Project an inconsistent start onto the constraints before the start values are computed
  // (CvodeProjection::ProjectState, metric M⁻¹): x₀, y₀ move by the smallest correction in the
  // mass metric, after which λ₀ and ẏ₀ are exact. false: the start is used as given.
  bool project_start = true;
  // Use the structure the model declares (MechanicalSystem::HasSparseJacobian and a
  // block-diagonal mass, MassBlockSize() > 0) for the residual, the violations, the start values
  // and the "klu" Jacobian: O(nnz) per evaluation instead of the dense M and J. Models that
  // declare no structure always take the dense path; false forces it (for tests).
  bool use_declared_sparsity = true;

  // True when usable; otherwise *why names the field and the valid values.
  bool IsValid(std::string* why) const;
};

// What one Run did beyond RunSummary. Each counter counts exactly what it names.
struct IdaStats {
  int state_size = 0;                // length of u: 2n + m + nv (+ m for GGL)
  long error_test_failures = 0;      // IDAGetNumErrTestFails
  long convergence_failures = 0;     // IDAGetNumNonlinSolvConvFails
  long newton_iterations = 0;        // IDAGetNumNonlinSolvIters
  long jacobian_evals = 0;           // IDAGetNumJacEvals (Jacobian evaluations, DQ or user)
  long linear_setups = 0;            // IDAGetNumLinSolvSetups (each one a new factorisation)
  long residual_evals_ida = 0;       // IDAGetNumResEvals (residual calls by IDA's integrator)
  long residual_evals_jacobian = 0;  // residual calls for difference-quotient Jacobians
  int last_order = 0;                // BDF order of the last step
  int max_order_used = 0;            // highest BDF order of an accepted step
  double min_step = 0.0;             // smallest accepted step
  double max_step = 0.0;             // largest accepted step
  double initial_residual = 0.0;     // ‖F(t₀, u₀, u̇₀)‖∞ at the generated start values
  long jacobian_nonzeros = 0;        // entries of the fixed CSC pattern ("klu" only)
  int jacobian_groups = 0;           // column groups of the x, y difference quotients ("klu")
  long pattern_misses = 0;           // nonzeros of M, C, A found outside the pattern ("klu")
  bool generated_jacobian = false;   // the generated Jacobian was given to IDA (IDASetJacFn)
  double start_violation = 0.0;      // max(‖P‖∞, ‖V‖∞) at the given start
  double start_correction = 0.0;     // ‖Δx, Δy‖∞ of the start projection (0: not projected)
};

class IdaBaseline {
 public:
  // Called at the output times with the state and the multipliers there, in docs/method.md's
  // signs; mu has m entries and is identically 0 except for GGL.
  using OutputFn = std::function<void(double t, ConstVectorRef x, ConstVectorRef y,
                                      ConstVectorRef lambda, ConstVectorRef mu)>;

  // `system` must outlive this object. Throws Error(kIllInput) for invalid options or model
  // sizes.
  IdaBaseline(const MechanicalSystem& system, const IdaOptions& options);
  ~IdaBaseline();
  IdaBaseline(const IdaBaseline&) = delete;
  IdaBaseline& operator=(const IdaBaseline&) = delete;

  // Integrates from (t0, x0, y0) — projected onto the constraints first when it violates them
  // (IdaOptions::project_start, ConsistentStart) — to t_end > t0, calling
  // `output` at t0, at t0 + k·output_every (k = 1, 2, …) and at t_end, or after every accepted
  // step when output_every = 0. t_end is a stop time (IDASetStopTime); the output times in
  // between are read from IDA's interpolant (IDAGetDky) or, with interpolate_outputs = false,
  // are stop times too. RunSummary: steps (accepted), rejected_steps (error-test plus Newton
  // convergence failures), rhs_evals (every residual evaluation, those of difference-quotient
  // Jacobians included), factorizations (IDAGetNumLinSolvSetups), max_abs_P and max_abs_V
  // (‖P‖∞ and ‖[C y − d; A y − b]‖∞ over t0, every accepted step end and the output times). A
  // solver failure is reported in the summary (status kIntegratorFailure, or the callback's
  // code, and a message with IDA's flag name and message), never thrown; bad arguments throw
  // Error(kIllInput).
  RunSummary Run(double t0, ConstVectorRef x0, ConstVectorRef y0, double t_end, double output_every,
                 const OutputFn& output);

  // The figures of the last Run.
  const IdaStats& stats() const { return stats_; }
  // Length of the IDA state u.
  int state_size() const { return nu_; }
  // True when the residual and Jacobian use the model's declared sparsity (O(nnz)).
  bool uses_declared_sparsity() const { return sparse_; }
  // True when the Jacobian is analytic (IdaOptions::analytic_jacobian and the model's tangents).
  bool uses_analytic_jacobian() const { return analytic_; }

  // The residual F(t, u, u̇) of the formulation (see the top of this file), written into F;
  // all three arrays have state_size() entries. Throws Error(kNonFinite) for a non-finite
  // component. Public for tests.
  void Residual(double t, const double* u, const double* u_dot, double* F);

  // The consistent start values of the top of this file: u₀ = (x₀, y₀, λ₀[, 0]) and
  // u̇₀ = (y₀, M⁻¹(f + Jᵀλ₀), 0[, 0]), λ₀ the classical multiplier at (t0, x0, y0). u0 and
  // u_dot0 have state_size() entries.
  void StartValues(double t0, ConstVectorRef x0, ConstVectorRef y0, VectorRef u0,
                   VectorRef u_dot0) const;
  // For tests: the "klu" Jacobian J = ∂F/∂u + c_j ∂F/∂u̇ at (t, u, u̇) as a dense matrix, with
  // the pattern probed at that point and the increments of IDA's first step (h = 0). Entries
  // outside the pattern are 0.
  Matrix GeneratedJacobian(double t, double cj, ConstVectorRef u, ConstVectorRef u_dot);
  // The same with the pattern probed at (t_pattern, u_pattern, u̇_pattern), as a run probes it at
  // its start, and the values at (t, u, u̇): entries the probe missed are 0.
  Matrix GeneratedJacobian(double t_pattern, ConstVectorRef u_pattern,
                           ConstVectorRef u_dot_pattern, double t, double cj, ConstVectorRef u,
                           ConstVectorRef u_dot);

  // A start whose violation max(‖P‖∞, ‖V‖∞) exceeds this times max(1, ‖x₀‖∞, ‖y₀‖∞) is
  // projected (IdaOptions::project_start).
  static constexpr double kConsistentStart = 1e-13;
  // The largest nq whose start is projected (the projection is dense: n² storage).
  static constexpr int kMaxStartProjectionSize = 4000;

  // Projects an inconsistent (x, y) onto the constraints at t0 when project_start (see
  // IdaOptions::project_start), recording IdaStats::start_violation and start_correction.
  // Throws Error(kIllInput) for an inconsistent start of more than kMaxStartProjectionSize
  // positions. Public for tests.
  void ConsistentStart(double t0, VectorRef x, VectorRef y);

  // IDAResFn, IDALsJacFn and IDAEwtFn trampolines; user_data is the IdaBaseline.
  static int ResidualFn(double t, N_Vector u, N_Vector u_dot, N_Vector F, void* user_data);
  static int JacobianFn(double t, double cj, N_Vector u, N_Vector u_dot, N_Vector F, SUNMatrix J,
                        void* user_data, N_Vector tmp1, N_Vector tmp2, N_Vector tmp3);
  static int WeightFn(N_Vector u, N_Vector weights, void* user_data);

 private:
  struct Workspace;
  struct SparsePattern;

  // Fills the sparsity pattern and the column groups at (t0, u0, u̇0): DeclaredPattern for a
  // model with declared structure (uses_declared_sparsity()), else probed from dense evaluations.
  void ProbePattern(double t0, const double* u0, const double* u_dot0);
  // The pattern from the declared J pattern and mass blocks (docs/notes/ida_baseline.md §4), with
  // the dependence of the forces (and of a non-constant mass) on x and y probed.
  void DeclaredPattern(double t0, const double* u0, const double* u_dot0);
  // Greedy column grouping of the x, y difference quotients (Curtis–Powell–Reed).
  void GroupColumns();
  // The first row of the P rows in the residual (index 3: 2n, GGL: 2n + nk), −1 for index 2.
  int DensePRow0() const;
  // The Newton matrix and its linear solver (ida_baseline.cc).
  struct LinearSolverParts;
  // Everything IDA is told before the first step (docs/notes/ida_baseline.md §4): tolerances or the
  // weight function and IDA's own first step for it, the id mask and suppress_alg, the order,
  // the step bounds. uu, up hold u₀, u̇₀; id the differential mask; atol the absolute tolerances.
  void SetUpIda(void* mem, double t0, double t_stop, N_Vector uu, N_Vector up, N_Vector id,
                N_Vector atol);
  // Creates the Newton matrix and solver of options.linear_solver ("klu", or "dense" with the
  // generated Jacobian unless generated_jacobian is false) and attaches them to IDA; probes the
  // pattern at (t0, uu, up) when the Jacobian is generated.
  void AttachLinearSolver(void* mem, SUNContext ctx, N_Vector uu, N_Vector up, double t0,
                          LinearSolverParts* parts);
  // IDA's counters after a run into stats_ and *summary.
  void ReadCounters(void* mem, RunSummary* summary);
  // Dense path: ONE MechanicalSystem::Evaluate at (t, x, y) into the workspace — M (unless
  // constant and held), C (the top rows of J), f when `forces`, P when the formulation has P
  // rows, d only for rheonomic constraints — then A for velocity-level constraints.
  void EvaluateModel(double t, ConstVectorRef x, ConstVectorRef y, bool forces);
  // Dense path: M and J at (t, x), from the last pass when it was there (the residual IDA has
  // just evaluated), else from a new one.
  void EnsureEvaluatedAt(double t, ConstVectorRef x);
  // V ← V − [d; b] (the time terms of C y − d and A y − b): d from the workspace (zero for
  // scleronomic constraints), b from VelocityConstraintRhs.
  void SubtractTimeTerms(double t, ConstVectorRef x);
  // The constraint rows of the residual from the workspace's P and V: index 3 [P; A y − b],
  // index 2 V, GGL [V; P] (the formulations at the top of this file). Shared by both residuals.
  void ConstraintRows(VectorRef rows);
  // Residual of a model with declared structure (same formula as Residual), O(nnz).
  void SparseResidual(double t, const double* u, const double* u_dot, double* F);
  // The values of the "klu" Jacobian at (t, u, u̇), F = F(t, u, u̇), into the pattern.
  void Jacobian(double t, double cj, const double* u, const double* u_dot, const double* F);
  // The analytic Newton matrix at (t, u, u̇) into the zeroed column-major nu × nu array J:
  // the exact blocks from the pass at (t, x) and the model's tangents (uses_analytic_jacobian).
  void AnalyticJacobian(double t, double cj, const double* u, const double* u_dot, double* J);
  // IDA's error weights 1/(rtol |u_i| + atol_i), scaled by h-powers for kScaleByStep.
  void Weights(const double* u, double* weights);
  // ‖P‖∞ and ‖V‖∞ at (t, x, y).
  void Violations(double t, const double* u, double* max_P, double* max_V);

  const MechanicalSystem& system_;
  const IdaOptions options_;
  const int nq_, nc_, nv_, nk_;  // nk = nc + nv
  const int nu_;                 // 2 nq + nk (+ nc for GGL)
  const bool sparse_;            // declared structure in use (options and model)
  const bool rheonomic_;         // the model's IsRheonomic(): d = −P_t is evaluated
  const bool analytic_;          // the analytic Jacobian in use (options and model)
  std::unique_ptr<Workspace> work_;
  std::unique_ptr<SparsePattern> pattern_;
  IdaStats stats_;
  CallbackError error_;
  long residual_evals_ = 0;        // every call of Residual during a run
  double first_step_guess_ = 0.0;  // h for the weights of the first step (scale_by_step)
  void* ida_mem_ = nullptr;        // valid during Run only
};

}  // namespace dlm

#endif  // DLM_COMPARISONS_BASELINES_IDA_BASELINE_H_

// SPDX-License-Identifier: BSD-3-Clause
// The projection onto the constraint manifold {P(x,t) = 0, C y − d = 0, A y − b = 0} that the
// projection baselines apply after every step (cvode-projection's CVodeSetProjFn,
// erk-projection's post-process-step function), orthogonal in a metric W (ProjectionMetric):
//
//   positions   Gauss–Newton  x ← x − W Cᵀ (C W Cᵀ)⁻¹ P(x,t),  C = C(x,t), until GaussNewtonStop
//   velocities  one exact step at the new positions x⁺ (the constraint is linear in y):
//               y ← y − W Jᵀ (J W Jᵀ)⁻¹ (J y − [d; b]),   J = [C; A](x⁺, t)
//   error       (dense only; CVODE's error projection) the derivative of this projection at the
//               projected point applied to an error estimate (cvode_projection.h has the formula)
//
// The model is evaluated by MechanicalSystem::Evaluate passes (P, C, d and M in one), the linear
// algebra is the multipliers' own: DenseMultiplierKernel (compile-time sizes for small models), or
// for models that declare their structure ProductPlan and an SpdSolver back end, as in
// SparseMechanicalRhs. Storage is sized at construction; projections allocate nothing.
#ifndef DLM_COMPARISONS_BASELINES_MANIFOLD_PROJECTION_H_
#define DLM_COMPARISONS_BASELINES_MANIFOLD_PROJECTION_H_

#include <memory>
#include <string>

#include "dlm/linear_solver.h"
#include "dlm/mechanical_system.h"

namespace dlm {

// The metric W of the projection.
enum class ProjectionMetric {
  kInverseMass,   // W = M⁻¹(x, t): mass-orthogonal projection (an impulse, M Δy = Jᵀ ν).
  kIdentity,      // W = I: Euclidean projection.
  kErrorWeights,  // W = diag(1/ewt²): orthogonal in an integrator's WRMS norm (dense only).
};

// "inverse-mass", "identity", "error-weights".
const char* ToString(ProjectionMetric metric);

// When Gauss–Newton on the positions stops. Either test may be switched off (null weights,
// zero tolerance); at least one must be on.
struct GaussNewtonStop {
  // Update test (CVODE's): stop once an update Δx has sqrt(Σᵢ (Δxᵢ wᵢ)² / update_count) ≤
  // update_tolerance, the update applied. w = update_weights (n values, e.g. CVODE's error
  // weights of the positions; update_count = 2n counts its zero velocity slots).
  const double* update_weights = nullptr;
  int update_count = 0;
  double update_tolerance = 0.0;
  // While the updates stay at or below this (in the norm above) the chord iteration keeps C and
  // the factor of C W Cᵀ of the first iterate; a larger update refreshes them.
  double chord_limit = 1.0;
  // Residual test (erk-projection's constraint tolerance): stop once ‖P(x)‖∞ ≤ this, checked
  // before every update (so a state already on the manifold is not moved); each iterate then
  // gets a fresh C (full Gauss–Newton). 0: off.
  double residual_tolerance = 0.0;
  // Updates allowed before the projection fails (Error(kRecoverable)), ≥ 1.
  int max_iterations = 10;
};

// What the projections have done; each counter counts exactly what it names.
struct ProjectionCounters {
  long position_projections = 0;  // ProjectPositions calls
  long velocity_projections = 0;  // ProjectVelocities calls
  long updates = 0;               // Gauss–Newton updates applied
  long factorizations = 0;        // factorisations of C W Cᵀ, J W Jᵀ and M
  long evaluations = 0;           // model evaluation passes (P, C, d, M, A, b)
  int max_updates = 0;            // most updates in one ProjectPositions
};

class ManifoldProjection {
 public:
  virtual ~ManifoldProjection() = default;

  // Gauss–Newton on P(·, t) = 0 from x (n values, updated in place; y only passes through to
  // the model's Evaluate). Returns the number of updates applied. Throws Error(kRecoverable)
  // when `stop` is not met within stop.max_iterations updates or the iterate is not finite,
  // Error(kSingularMatrix) when C W Cᵀ (or M) is refused.
  virtual int ProjectPositions(double t, double* x, const double* y,
                               const GaussNewtonStop& stop) = 0;
  // y ← y − W Jᵀ (J W Jᵀ)⁻¹ (J y − [d; b]) at (t, x); W at the positions the last
  // ProjectPositions started from, when it was called at the same t (else at x). Reuses J from
  // the last ProjectPositions when that ended with an evaluation at exactly x (residual test).
  virtual void ProjectVelocities(double t, const double* x, double* y) = 0;
  // After ProjectVelocities at (t, x, y): e ← Π'(e) for an error estimate e = (e_x, e_y), the
  // linearised "positions first, then velocities" projection (cvode_projection.h). The dense
  // projection implements it; the sparse one throws Error(kIllInput).
  virtual void ProjectError(double t, const double* x, const double* y, double* e_x, double* e_y);
  // kErrorWeights: W = diag(1/ewt²) from the 2n error weights ewt (positions, then velocities).
  virtual void SetErrorWeights(const double* ewt);

  // P(x, t) (nc values) and V = [C y − d; A y − b] (nc + nv values) at the state (t, x, y) of
  // the last ProjectVelocities, from its own evaluation pass: the violations the projection
  // leaves, known without another evaluation.
  virtual const double* position_residual() const = 0;
  virtual const double* velocity_residual() const = 0;
  // The back end that factorises C W Cᵀ and J W Jᵀ, e.g. "dense (compile-time sizes)".
  virtual std::string Description() const = 0;
  const ProjectionCounters& counters() const { return counters_; }
  void ResetCounters() { counters_ = ProjectionCounters(); }

 protected:
  ProjectionCounters counters_;
};

// The dense projection (DenseMultiplierKernel) for any model and metric.
std::unique_ptr<ManifoldProjection> MakeDenseProjection(const MechanicalSystem& system,
                                                        ProjectionMetric metric);
// The sparse projection (ProductPlan, SpdSolver of `linear_solver`) for a model that declares its
// Jacobian pattern and a block-diagonal mass, metric kInverseMass or kIdentity; throws
// Error(kIllInput) otherwise.
std::unique_ptr<ManifoldProjection> MakeSparseProjection(const MechanicalSystem& system,
                                                         ProjectionMetric metric,
                                                         const LinearSolverOptions& linear_solver);

// The projection for the model's structure: sparse (ProductPlan and the SpdSolver of
// `linear_solver`, kAuto choosing from the pattern) when it declares its Jacobian pattern and a
// block-diagonal mass and the metric is kInverseMass or kIdentity; dense otherwise.
std::unique_ptr<ManifoldProjection> MakeProjection(const MechanicalSystem& system,
                                                   ProjectionMetric metric,
                                                   const LinearSolverOptions& linear_solver);

}  // namespace dlm

#endif  // DLM_COMPARISONS_BASELINES_MANIFOLD_PROJECTION_H_

// SPDX-License-Identifier: BSD-3-Clause
// The one place where the baselines get their settings: every caller (`dlm run --solver`,
// `dlm compare`, `dlm bench scaling`, `dlm ensemble`, the stepper adapter) turns a model, its
// tolerances and a linear-solver choice into IdaOptions or CvodeProjectionOptions through the
// functions below, so that a baseline is the same wherever it runs. What each setting is and
// why an expert sets it so is in comparisons/README.md ("How the baselines are set up").
#ifndef DLM_COMPARISONS_BASELINES_BASELINE_SETUP_H_
#define DLM_COMPARISONS_BASELINES_BASELINE_SETUP_H_

#include <string>
#include <vector>

#include "baselines/cvode_projection.h"
#include "baselines/ida_baseline.h"
#include "dlm/mechanical_system.h"

namespace dlm {

// The linear solver of a baseline's Newton matrix (`--baseline-linear-solver`).
enum class BaselineLinearSolver {
  kAuto,   // "auto": KLU when the model declares its sparsity, dense otherwise
  kDense,  // "dense": SUNDIALS' dense LU (refused when the matrix would not fit)
  kKlu,    // "klu": SuiteSparse KLU with the generated sparse Jacobian
};

// "auto", "dense", "klu".
const char* ToString(BaselineLinearSolver choice);
// Parses "auto"/"dense"/"klu"; false on any other name.
bool FromString(const std::string& name, BaselineLinearSolver* choice);
// The names FromString accepts.
std::vector<std::string> BaselineLinearSolverNames();

// The largest dense Newton matrix a baseline is given, in bytes: 2³⁰ (1 GiB, 11 585² doubles).
// Larger ones are refused up front (ChooseLinearSolver) instead of failing inside SUNDIALS.
constexpr double kMaxDenseNewtonBytes = 1073741824.0;

// What a caller knows about the accuracy it wants and the magnitudes of the solution.
struct BaselineTolerances {
  double rtol = 1e-8;             // relative tolerance of every component, > 0
  double atol = 1e-8;             // absolute tolerance of the positions, > 0
  double velocity_scale = 1.0;    // typical |y|: the velocities' atol is atol · velocity_scale
  double multiplier_scale = 1.0;  // typical |λ|: the multipliers' atol is atol · this
};

// The magnitudes of BaselineTolerances from the start alone (what `dlm run` knows): |y₀|∞ and
// the classical multiplier |λ₀|∞ at (t0, x0, y0), each at least 1.
BaselineTolerances StartScaledTolerances(const MechanicalSystem& system, double rtol, double atol,
                                         double t0, ConstVectorRef x0, ConstVectorRef y0);

// "klu" or "dense" for a Newton matrix of `size` rows of the baseline `solver_name`: kAuto is KLU
// exactly when the model declares its sparsity (HasSparseJacobian() and MassBlockSize() > 0),
// else dense. A dense matrix of more than kMaxDenseNewtonBytes throws Error(kIllInput) naming its
// size, the memory it needs and `--baseline-linear-solver klu` (or the model's missing
// declaration when KLU cannot be generated from it either).
std::string ChooseLinearSolver(const MechanicalSystem& system, long size,
                               BaselineLinearSolver choice, const std::string& solver_name);

// The error weights an expert tries with IDA, each a row of `dlm compare` under its method name;
// the ratio tables take the fastest at each error (comparisons/README.md).
enum class IdaWeights {
  kDefault,          // "bdf": IDA's own, one atol for every component (IDASStolerances), the
                     // multipliers' too: 1/(rtol |u_i| + atol)
  kScaledAlgebraic,  // "bdf-scaled-algebraic": the multipliers' atol atol · multiplier_scale
                     // (their typical size), the rest as kDefault
  kLooseAlgebraic,   // "bdf-loose-algebraic": the atol of one algebraic variable
                     // kLooseAlgebraicAtol · multiplier_scale: μ for GGL (zero along the
                     // solution), λ for index 2 and 3
  kStepScaled,       // "bdf-h-scaled": kScaledAlgebraic with the weights of the higher-index
                     // variables times h, h² (IdaOptions::scale_by_step, IDAWFtolerances)
};
// The loose atol of kLooseAlgebraic in units of the multipliers' scale, as the experts' GGL
// programs (comparisons/experts/) set μ's: large enough to leave the variable out of the Newton
// test (on Andrews IDA-GGL fails at t = 0 with μ's atol below 1e-3 and runs alike from 1 to 1e6).
constexpr double kLooseAlgebraicAtol = 1e3;
// "default", "scaled-algebraic", "loose-algebraic", "h-scaled" (`dlm run --ida-weights`).
const char* ToString(IdaWeights weights);
// Parses those names; false on any other.
bool FromString(const std::string& name, IdaWeights* weights);
// The names FromString accepts, IDA's defaults first.
std::vector<std::string> IdaWeightsNames();
// `dlm compare`'s method name of a variant: "bdf" (IDA's defaults), "bdf-" + ToString for the
// others; FromMethodName parses them.
std::string MethodName(IdaWeights weights);
bool FromMethodName(const std::string& method, IdaWeights* weights);
// Every variant, IDA's defaults first.
std::vector<IdaWeights> AllIdaWeights();
// The variant used unless one is asked for (`dlm run --ida-weights auto`): IDA's defaults, for
// GGL kLooseAlgebraic (μ's atol large, as the experts' GGL programs set it), without which
// IDA-GGL fails at t = 0 on Andrews and from perturbed starts.
IdaWeights DefaultIdaWeights(IdaFormulation formulation);

// IDA as an expert sets it up for `formulation` (comparisons/README.md): tolerances from
// `tolerances` (multipliers out of the error test, their atol for the Newton test only), the
// error weights of `weights`, BDF up to order 5, interpolated outputs, the generated Jacobian
// (analytic where the model gives its tangents, else exact blocks and grouped difference
// quotients) into the linear solver of ChooseLinearSolver, and the start projected onto the
// constraints in the metric of M.
IdaOptions ExpertIdaOptions(const MechanicalSystem& system, IdaFormulation formulation,
                            const BaselineTolerances& tolerances, BaselineLinearSolver choice,
                            IdaWeights weights);
// The same with DefaultIdaWeights(formulation).
IdaOptions ExpertIdaOptions(const MechanicalSystem& system, IdaFormulation formulation,
                            const BaselineTolerances& tolerances, BaselineLinearSolver choice);

// CVODE-projection as an expert sets it up: BDF (CVodeSetProjFn accepts BDF only) with
// `iteration` (fixed point for non-stiff problems, Newton with the dense difference-quotient
// Jacobian otherwise), the mass-orthogonal projection with its factorisations reused, the error
// estimate projected, and the classical RHS of the model's own structure (sparse where declared).
// The projection is dense: a model whose 2n × 2n matrix exceeds kMaxDenseNewtonBytes is refused
// with Error(kIllInput) naming its size and the IDA baselines with KLU.
CvodeProjectionOptions ExpertCvodeProjectionOptions(const MechanicalSystem& system,
                                                    const BaselineTolerances& tolerances,
                                                    CvodeIteration iteration);

}  // namespace dlm

#endif  // DLM_COMPARISONS_BASELINES_BASELINE_SETUP_H_

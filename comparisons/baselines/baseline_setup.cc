// SPDX-License-Identifier: BSD-3-Clause
// The baselines' expert settings (baseline_setup.h; the reasons in comparisons/README.md).
#include "baselines/baseline_setup.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "dlm/constrained_rhs.h"
#include "dlm/error.h"
#include "dlm/multiplier_options.h"

namespace dlm {

const char* ToString(BaselineLinearSolver choice) {
  switch (choice) {
    case BaselineLinearSolver::kAuto:
      return "auto";
    case BaselineLinearSolver::kDense:
      return "dense";
    case BaselineLinearSolver::kKlu:
      return "klu";
  }
  return "unknown";
}

bool FromString(const std::string& name, BaselineLinearSolver* choice) {
  for (BaselineLinearSolver c :
       {BaselineLinearSolver::kAuto, BaselineLinearSolver::kDense, BaselineLinearSolver::kKlu}) {
    if (name == ToString(c)) {
      *choice = c;
      return true;
    }
  }
  return false;
}

std::vector<std::string> BaselineLinearSolverNames() { return {"auto", "dense", "klu"}; }

BaselineTolerances StartScaledTolerances(const MechanicalSystem& system, double rtol, double atol,
                                         double t0, ConstVectorRef x0, ConstVectorRef y0) {
  BaselineTolerances tol;
  tol.rtol = rtol;
  tol.atol = atol;
  tol.velocity_scale = std::max(1.0, y0.size() ? y0.cwiseAbs().maxCoeff() : 0.0);
  if (system.nc() + system.nv() > 0) {
    MultiplierOptions classical;
    classical.formulation = Formulation::kClassical;
    std::unique_ptr<SteppedRhs> rhs = MakeConstrainedRhs(system, classical);
    Vector state(2 * system.nq());
    state << x0, y0;
    rhs->EvaluateForOutput(t0, state.data());
    const double lambda = rhs->lambda().cwiseAbs().maxCoeff();
    if (std::isfinite(lambda)) tol.multiplier_scale = std::max(1.0, lambda);
  }
  return tol;
}

std::string ChooseLinearSolver(const MechanicalSystem& system, long size,
                               BaselineLinearSolver choice, const std::string& solver_name) {
  const bool declared = system.HasSparseJacobian() && system.MassBlockSize() > 0;
  if (choice == BaselineLinearSolver::kKlu) return "klu";
  if (choice == BaselineLinearSolver::kAuto && declared) return "klu";
  const double bytes = 8.0 * static_cast<double>(size) * static_cast<double>(size);
  if (bytes > kMaxDenseNewtonBytes) {
    std::ostringstream os;
    os.precision(3);
    os << solver_name << ": the dense Newton matrix would be " << size << " x " << size << " ("
       << bytes / 1073741824.0 << " GiB, more than the " << kMaxDenseNewtonBytes / 1073741824.0
       << " GiB allowed); use --baseline-linear-solver klu";
    if (!declared) {
      os << " (the model declares no sparsity, HasSparseJacobian() and MassBlockSize() > 0, so "
            "its pattern is probed column by column)";
    }
    throw Error(ReturnCode::kIllInput, os.str());
  }
  return "dense";
}

const char* ToString(IdaWeights weights) {
  switch (weights) {
    case IdaWeights::kDefault:
      return "default";
    case IdaWeights::kScaledAlgebraic:
      return "scaled-algebraic";
    case IdaWeights::kLooseAlgebraic:
      return "loose-algebraic";
    case IdaWeights::kStepScaled:
      return "h-scaled";
  }
  return "unknown";
}

bool FromString(const std::string& name, IdaWeights* weights) {
  for (IdaWeights w : AllIdaWeights()) {
    if (name == ToString(w)) {
      *weights = w;
      return true;
    }
  }
  return false;
}

std::vector<std::string> IdaWeightsNames() {
  std::vector<std::string> names;
  for (IdaWeights w : AllIdaWeights()) names.emplace_back(ToString(w));
  return names;
}

std::string MethodName(IdaWeights weights) {
  return weights == IdaWeights::kDefault ? "bdf" : std::string("bdf-") + ToString(weights);
}

bool FromMethodName(const std::string& method, IdaWeights* weights) {
  for (IdaWeights w : AllIdaWeights()) {
    if (method == MethodName(w)) {
      *weights = w;
      return true;
    }
  }
  return false;
}

std::vector<IdaWeights> AllIdaWeights() {
  return {IdaWeights::kDefault, IdaWeights::kScaledAlgebraic, IdaWeights::kLooseAlgebraic,
          IdaWeights::kStepScaled};
}

IdaWeights DefaultIdaWeights(IdaFormulation formulation) {
  return formulation == IdaFormulation::kGgl ? IdaWeights::kLooseAlgebraic : IdaWeights::kDefault;
}

IdaOptions ExpertIdaOptions(const MechanicalSystem& system, IdaFormulation formulation,
                            const BaselineTolerances& tolerances, BaselineLinearSolver choice) {
  return ExpertIdaOptions(system, formulation, tolerances, choice, DefaultIdaWeights(formulation));
}

IdaOptions ExpertIdaOptions(const MechanicalSystem& system, IdaFormulation formulation,
                            const BaselineTolerances& tolerances, BaselineLinearSolver choice,
                            IdaWeights weights) {
  IdaOptions o;
  o.formulation = formulation;
  o.rtol = tolerances.rtol;
  o.atol = tolerances.atol;
  o.multiplier_atol = tolerances.atol;  // IDA's defaults: the same atol for every component
  if (weights != IdaWeights::kDefault) o.multiplier_atol *= tolerances.multiplier_scale;
  if (weights == IdaWeights::kLooseAlgebraic) {
    const double loose = kLooseAlgebraicAtol * tolerances.multiplier_scale;
    (formulation == IdaFormulation::kGgl ? o.mu_atol : o.multiplier_atol) = loose;
  }
  o.suppress_alg = true;               // the multipliers are index-2/3 variables
  o.exclude_index3_velocities = true;  // index 3: so are the velocities
  o.scale_by_step = weights == IdaWeights::kStepScaled;
  o.max_order = 5;
  o.interpolate_outputs = true;  // output times never shorten a step
  o.generated_jacobian = true;
  o.project_start = true;
  o.use_declared_sparsity = true;
  const long size = 2L * system.nq() + system.nc() + system.nv() +
                    (formulation == IdaFormulation::kGgl ? system.nc() : 0);
  o.linear_solver = ChooseLinearSolver(system, size, choice, ToString(formulation));
  return o;
}

CvodeProjectionOptions ExpertCvodeProjectionOptions(const MechanicalSystem& system,
                                                    const BaselineTolerances& tolerances,
                                                    CvodeIteration iteration) {
  CvodeProjectionOptions o;
  o.rtol = tolerances.rtol;
  o.atol = tolerances.atol;
  o.atol_velocity = tolerances.atol * tolerances.velocity_scale;
  o.max_order = 5;
  o.metric = ProjectionMetric::kInverseMass;
  o.projection_tolerance = 0.1;  // CVODE's default eps_proj
  o.project_error = true;        // CVODE's default, as in cvPendulum_dns
  o.iteration = iteration;
  // The projection works with dense n × n and n × m matrices, Newton with a dense 2n × 2n one.
  const long n = 2L * system.nq();
  const double bytes = 8.0 * static_cast<double>(n) * static_cast<double>(n);
  if (bytes > kMaxDenseNewtonBytes) {
    std::ostringstream os;
    os.precision(3);
    os << "cvode-projection is dense (its projection, and Newton's " << n << " x " << n
       << " matrix): " << bytes / 1073741824.0 << " GiB for " << system.nq()
       << " positions, more than the " << kMaxDenseNewtonBytes / 1073741824.0
       << " GiB allowed; use --solver ida-ggl (or ida-index2), which takes "
          "--baseline-linear-solver klu";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  return o;
}

}  // namespace dlm

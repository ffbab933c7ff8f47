// SPDX-License-Identifier: BSD-3-Clause
// The simulation flags shared by `dlm run` and `dlm ensemble`.
#include "apps/dlm/simulation_flags.h"

#include <cmath>
#include <cstdlib>

#include "apps/cli/param_parse.h"
#include "baselines/baseline_setup.h"
#include "dlm/internal/butcher_tables.h"
#include "dlm/error.h"
#include "problems/problem_registry.h"

namespace dlm {

void AddSimulationFlags(CLI::App* cmd, SimulationFlags* flags) {
  std::vector<std::string> methods = MethodNames();
  methods.push_back(kCvodeAdamsMethod);
  std::vector<std::string> problem_names;
  for (const ProblemSpec& p : Problems()) problem_names.push_back(p.name);
  cmd->add_option("--problem", flags->problem, "Problem to integrate (see dlm run --list-problems)")
      ->check(CLI::IsMember(problem_names))
      ->capture_default_str();
  cmd->add_option("--param", flags->params, "Problem parameter NAME=VALUE (repeatable)");
  cmd->add_option("--x0", flags->x0, "Start positions v,v,... (default: the problem's)")
      ->delimiter(',');
  cmd->add_option("--y0", flags->y0, "Start velocities v,v,... (default: the problem's)")
      ->delimiter(',');
  cmd->add_option("--formulation", flags->formulation,
                  "Multiplier: discrete (the method), classical (formulation A) or baumgarte "
                  "(classical with P'' + 2 alpha P' + beta^2 P = 0)")
      ->check(CLI::IsMember(FormulationNames()))
      ->capture_default_str();
  cmd->add_option("--x-weight", flags->x_weight, "Weighting X of the position multiplier mu")
      ->check(CLI::IsMember(WeightingNames()))
      ->capture_default_str();
  cmd->add_option("--y-weight", flags->y_weight, "Weighting Y of the velocity multiplier lambda")
      ->check(CLI::IsMember(WeightingNames()))
      ->capture_default_str();
  cmd->add_option("--z-weight", flags->z_weight,
                  "Weighting Z of a first-order system (inverse-mass means G^-1)")
      ->check(CLI::IsMember(WeightingNames()))
      ->capture_default_str();
  cmd->add_option("--linear-solver", flags->linear_solver,
                  "Back end for C Z Cᵀ of models that declare their sparsity (dense, klu, "
                  "cholesky, banded, auto); --stats says which one auto picked and why")
      ->check(CLI::IsMember(LinearSolverNames()))
      ->capture_default_str();
  cmd->add_option("--rank-deficient", flags->rank_deficient,
                  "When C Z Cᵀ is rank-deficient (redundant constraints, a singular "
                  "configuration): error (stop, the default) or least-squares (minimum-norm "
                  "multipliers; an inconsistent set is still reported)")
      ->check(CLI::IsMember(RankDeficientNames()))
      ->capture_default_str();
  cmd->add_option("--inconsistency-tolerance", flags->inconsistency_tolerance,
                  "With --rank-deficient least-squares: a redundant set is reported as "
                  "inconsistent when its least-squares residual, relative to the size of the "
                  "right-hand side, exceeds this (default 1e-3; docs/notes/rank_deficient.md)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--alpha", flags->alpha, "Baumgarte damping A >= 0 (--formulation baumgarte)");
  cmd->add_option("--beta", flags->beta, "Baumgarte stiffness B >= 0 (--formulation baumgarte)");
  cmd->add_option("--method", flags->method,
                  "Explicit Runge-Kutta method: euler, heun, rk4, merson or an ARKODE ERK "
                  "table name such as ARKODE_DORMAND_PRINCE_7_4_5, or cvode-adams (CVODE's "
                  "Adams method, with --rtol/--atol)")
      ->check(CLI::IsMember(methods))
      ->capture_default_str();
  cmd->add_option("--step", flags->step, "Fixed step size H (> 0)");
  cmd->add_option("--rtol", flags->rtol,
                  "Relative tolerance R: adaptive steps with error control (instead of --step)");
  cmd->add_option("--atol", flags->atol, "Absolute tolerance A of the adaptive steps");
  cmd->add_option("--t-end", flags->t_end, "End time T, a whole multiple of --step");
  cmd->add_option("--simbody-integrator", flags->simbody_integrator,
                  "Integrator of --solver simbody-cartesian, simbody-pin (Simbody's particles "
                  "with rods, its pin-joint tree; built with Simbody, pendulum and chain only, "
                  "--rtol only): merson (RungeKuttaMersonIntegrator) or cpodes (CPodesIntegrator, "
                  "BDF with Newton)")
      ->check(CLI::IsMember(SimbodyIntegratorNames()))
      ->capture_default_str();
  cmd->add_option("--solver", flags->solver,
                  "dlm (the discrete multiplier, default) or a baseline: ida-index3, ida-index2, "
                  "ida-ggl, cvode-projection (these take --rtol/--atol), erk-projection "
                  "(ERKStep, classical multiplier, projection after every step: --method with "
                  "--step or --rtol/--atol)")
      ->check(CLI::IsMember(SolverNames()))
      ->capture_default_str();
  cmd->add_option("--baseline-linear-solver", flags->baseline_linear_solver,
                  "Linear solver of a baseline's Newton matrix: auto (KLU when the model declares "
                  "its sparsity, else dense), dense or klu")
      ->check(CLI::IsMember(BaselineLinearSolverNames()))
      ->capture_default_str();
  cmd->add_option("--ida-weights", flags->ida_weights,
                  "Error weights of the IDA baselines: auto (default, for ida-ggl "
                  "loose-algebraic), default (IDA's own: one atol for every "
                  "component), scaled-algebraic (the multipliers' atol times their size), "
                  "loose-algebraic (a large atol on mu for ida-ggl, on lambda otherwise) or "
                  "h-scaled (scaled-algebraic, the multipliers' weights times the step size); "
                  "dlm compare runs all four")
      ->check(CLI::IsMember([] {
        std::vector<std::string> names = IdaWeightsNames();
        names.insert(names.begin(), "auto");  // DefaultIdaWeights of the formulation
        return names;
      }()))
      ->capture_default_str();
}

SimulationRequest BuildSimulationRequest(const SimulationFlags& flags, const CLI::App& cmd) {
  SimulationRequest request;
  request.solver = flags.solver;
  if (flags.solver != "dlm") {
    std::string given;
    // erk-projection takes dlm's stepping flags (an ERK table, fixed steps) and back end.
    const bool erk = flags.solver == "erk-projection";
    for (const char* name : {"--formulation", "--method", "--step", "--x-weight", "--y-weight",
                             "--z-weight", "--alpha", "--beta", "--linear-solver",
                             "--rank-deficient"}) {
      const std::string n = name;
      if (erk && (n == "--method" || n == "--step" || n == "--linear-solver")) continue;
      if (cmd.count(name) > 0) given += (given.empty() ? "" : ", ") + n;
    }
    if (!given.empty()) {
      throw Error(ReturnCode::kIllInput,
                  given + ": belong(s) to --solver dlm; the baseline '" + flags.solver +
                      "' takes --rtol and --atol (and the problem, start and output flags)");
    }
  }
  if (IsSimbodySolver(flags.solver) && cmd.count("--baseline-linear-solver") > 0) {
    throw Error(ReturnCode::kIllInput,
                "--baseline-linear-solver belongs to the IDA and CVODE baselines; Simbody "
                "chooses its own");
  }
  if (!IsSimbodySolver(flags.solver) && cmd.count("--simbody-integrator") > 0) {
    throw Error(ReturnCode::kIllInput,
                "--simbody-integrator belongs to --solver simbody-cartesian and simbody-pin; "
                "the solver is '" +
                    flags.solver + "'");
  }
  request.simbody_integrator = flags.simbody_integrator;
  request.problem = flags.problem;
  FindProblem(request.problem);  // an unknown name fails here, listing the valid ones
  for (const std::string& p : flags.params) request.parameters.insert(ParseParam(p));
  if (!flags.x0.empty()) request.x0 = Eigen::Map<const Vector>(flags.x0.data(), flags.x0.size());
  if (!flags.y0.empty()) request.y0 = Eigen::Map<const Vector>(flags.y0.data(), flags.y0.size());
  MultiplierOptions& m = request.multipliers;
  FromString(flags.formulation, &m.formulation);
  FromString(flags.x_weight, &m.x_weight);
  FromString(flags.y_weight, &m.y_weight);
  FromString(flags.z_weight, &m.z_weight);
  FromString(flags.linear_solver, &m.linear_solver.kind);
  FromString(flags.rank_deficient, &m.rank_deficient);
  if (flags.inconsistency_tolerance) m.inconsistency_tolerance = *flags.inconsistency_tolerance;
  for (const auto& [flag, weight] : {std::pair<const char*, Weighting>{"--x-weight", m.x_weight},
                                     {"--y-weight", m.y_weight},
                                     {"--z-weight", m.z_weight}}) {
    if (weight == Weighting::kUser) {
      throw Error(ReturnCode::kIllInput, std::string(flag) +
                                             " user: a user-supplied weighting matrix is set "
                                             "through the C++ API (MultiplierOptions); on the "
                                             "command line choose identity or inverse-mass");
    }
  }
  if (m.formulation == Formulation::kBaumgarte) {
    if (!flags.alpha || !flags.beta) {
      throw Error(ReturnCode::kIllInput,
                  "--formulation baumgarte needs both gains: --alpha A --beta B (>= 0), for "
                  "P'' + 2 A P' + B^2 P = 0");
    }
    m.alpha = *flags.alpha;
    m.beta = *flags.beta;
    std::string why;
    if (!m.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
  } else if (flags.alpha || flags.beta) {
    throw Error(ReturnCode::kIllInput,
                "--alpha and --beta are the gains of --formulation baumgarte; the formulation "
                "is '" +
                    flags.formulation + "'");
  }
  request.stepping.method = flags.method;
  if (flags.step < 0.0) throw Error(ReturnCode::kIllInput, "--step H must be positive");
  if (!(flags.t_end > 0.0)) {
    throw Error(ReturnCode::kIllInput, "--t-end T is required: a positive end time");
  }
  request.stepping.h = flags.step;
  request.rtol = flags.rtol;
  request.atol = flags.atol;
  request.t_end = flags.t_end;
  if (flags.solver == "dlm" && cmd.count("--baseline-linear-solver") > 0) {
    throw Error(ReturnCode::kIllInput,
                "--baseline-linear-solver belongs to the baselines (--solver ida-*, "
                "cvode-projection); dlm's own back end is --linear-solver");
  }
  request.baseline_linear_solver = flags.baseline_linear_solver;
  if (flags.solver.rfind("ida-", 0) != 0 && cmd.count("--ida-weights") > 0) {
    throw Error(ReturnCode::kIllInput,
                "--ida-weights belongs to the IDA baselines (--solver ida-index3, ida-index2, "
                "ida-ggl)");
  }
  request.ida_weights = flags.ida_weights;
  return request;
}

}  // namespace dlm

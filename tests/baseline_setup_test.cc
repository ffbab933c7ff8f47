// SPDX-License-Identifier: BSD-3-Clause
// The baselines as baseline_setup.h sets them up: the Jacobian given to IDA equals a
// difference-quotient one; a perturbed start is projected onto the constraints to round-off and
// then integrates; the linear solver follows the model's declared sparsity; a dense Newton
// matrix that would not fit is refused with its size and the flag; and through the program,
// `dlm run --solver ida-ggl` on a 10⁴-link chain runs with KLU.
#include "baselines/baseline_setup.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>

#include "dlm/constrained_rhs.h"
#include "dlm/error.h"
#include "problems/problem_registry.h"
#include "support/ida_central_difference.h"

namespace dlm {
namespace {

const IdaFormulation kFormulations[] = {IdaFormulation::kIndex3, IdaFormulation::kIndex2,
                                        IdaFormulation::kGgl};

ProblemInstance Make(const std::string& name, ParameterValues params = {}) {
  return MakeProblem(FindProblem(name), params);
}

// IDA as baseline_setup.h sets it up, at rtol = atol = 1e-8.
std::unique_ptr<IdaBaseline> ExpertIda(const MechanicalSystem& system, IdaFormulation f) {
  BaselineTolerances tol;
  tol.rtol = tol.atol = 1e-8;
  return std::make_unique<IdaBaseline>(
      system, ExpertIdaOptions(system, f, tol, BaselineLinearSolver::kAuto));
}

// The Newton matrix IDA is given (exact blocks, grouped forward differences with IDA's own
// increments) against central differences of the residual, J = ∂F/∂u + c_j ∂F/∂u̇, at the
// consistent start of each problem: equal to 1e-6 of max |J| (forward differences err by
// O(√u) relative; central ones by O(δ²)).
TEST(BaselineSetupTest, JacobianGivenToIdaMatchesDifferenceQuotients) {
  for (const char* name : {"pendulum", "andrews", "caraxis", "chain"}) {
    const ProblemInstance problem =
        std::string(name) == "chain" ? Make(name, {{"links", 6}}) : Make(name);
    const MechanicalSystem& system = *problem.mechanical;
    for (IdaFormulation f : kFormulations) {
      const std::unique_ptr<IdaBaseline> expert = ExpertIda(system, f);
      IdaBaseline& ida = *expert;
      const int nu = ida.state_size();
      Vector u(nu), u_dot(nu);
      ida.StartValues(0.0, problem.x0, problem.y0, u, u_dot);
      // A point off the start (every component moved, so that no block vanishes at rest).
      for (int i = 0; i < nu; ++i) {
        u[i] += 1e-3 * std::sin(1.0 + i);
        u_dot[i] += 1e-3 * std::cos(2.0 + i);
      }
      const double cj = 1e3;
      const Matrix J = ida.GeneratedJacobian(0.0, cj, u, u_dot);
      const Matrix J_ref = testing_support::IdaCentralDifferenceJacobian(ida, 0.0, cj, u, u_dot);
      const double scale = J_ref.cwiseAbs().maxCoeff();
      const double error = (J - J_ref).cwiseAbs().maxCoeff();
      std::printf(
          "%-9s %-10s nu = %3d: max |J - J_cd| / max |J| = %.2e, column groups %d, "
          "pattern misses %ld, sparse %d\n",
          name, ToString(f), nu, error / scale, ida.stats().jacobian_groups,
          ida.stats().pattern_misses, ida.uses_declared_sparsity() ? 1 : 0);
      EXPECT_LE(error, 1e-6 * scale) << name << " " << ToString(f);
      EXPECT_EQ(ida.stats().pattern_misses, 0) << name << " " << ToString(f);
      // At most one residual per x, y column, none for the exactly known λ, μ columns: fewer
      // than the nu residuals of IDA's own difference quotients.
      EXPECT_LE(ida.stats().jacobian_groups, 2 * system.nq()) << name;
      EXPECT_LT(ida.stats().jacobian_groups, nu) << name;
    }
  }
}

// The pattern is probed once, at the start of a run; the Jacobian must stay right later on.
// The car axis's road excitation vanishes at t = 0 (its time factor is sin ω t), so a probe at
// t0 alone missed entries (IDA-GGL then took 2.8× the steps on caraxis eps = 0.001); the probes
// are at nearby times too. Checked at t = 0.37 against central differences, ≤ 1e-6.
TEST(BaselineSetupTest, JacobianStaysRightAwayFromTheProbedStart) {
  for (const char* name : {"caraxis", "andrews", "pendulum"}) {
    const ProblemInstance problem = Make(name);
    const MechanicalSystem& system = *problem.mechanical;
    for (IdaFormulation f : kFormulations) {
      const std::unique_ptr<IdaBaseline> expert = ExpertIda(system, f);
      IdaBaseline& ida = *expert;
      const int nu = ida.state_size();
      Vector u0(nu), u_dot0(nu);
      ida.StartValues(0.0, problem.x0, problem.y0, u0, u_dot0);
      Vector u = u0, u_dot = u_dot0;
      for (int i = 0; i < nu; ++i) {
        u[i] += 0.05 * std::sin(3.0 + i);
        u_dot[i] += 0.05 * std::cos(1.0 + 2 * i);
      }
      const double t = 0.37, cj = 1e3;
      const Matrix J = ida.GeneratedJacobian(0.0, u0, u_dot0, t, cj, u, u_dot);
      const Matrix J_ref = testing_support::IdaCentralDifferenceJacobian(ida, t, cj, u, u_dot);
      const double scale = J_ref.cwiseAbs().maxCoeff();
      const double error = (J - J_ref).cwiseAbs().maxCoeff();
      std::printf("%-9s %-10s at t = %.2f, pattern from t = 0: max |J - J_cd| / max |J| = %.2e\n",
                  name, ToString(f), t, error / scale);
      EXPECT_LE(error, 1e-6 * scale) << name << " " << ToString(f);
    }
  }
}

// A start perturbed by 1e-3 in every position and velocity is projected onto P = 0, V = 0 to
// round-off (≤ 1e-13 relative), and IDA then integrates from it.
TEST(BaselineSetupTest, ConsistentStartFromPerturbedValues) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1e-3);
  for (const char* name : {"pendulum", "andrews", "caraxis"}) {
    const ProblemInstance problem = Make(name);
    const MechanicalSystem& system = *problem.mechanical;
    Vector x = problem.x0, y = problem.y0;
    for (int i = 0; i < x.size(); ++i) x[i] += noise(rng), y[i] += noise(rng);
    BaselineTolerances tol;
    tol.rtol = tol.atol = 1e-8;
    IdaBaseline ida(
        system, ExpertIdaOptions(system, IdaFormulation::kGgl, tol, BaselineLinearSolver::kAuto));
    const Vector x_given = x, y_given = y;
    ida.ConsistentStart(0.0, x, y);
    MultiplierOptions classical;
    classical.formulation = Formulation::kClassical;
    std::unique_ptr<SteppedRhs> rhs = MakeConstrainedRhs(system, classical);
    Vector state(2 * system.nq()), P(rhs->num_position_residuals()),
        V(rhs->num_velocity_residuals());
    state << x, y;
    rhs->Violations(0.0, state.data(), P, V);
    const double scale = std::max(1.0, state.cwiseAbs().maxCoeff());
    const double violation = std::max(P.size() ? P.cwiseAbs().maxCoeff() : 0.0,
                                      V.size() ? V.cwiseAbs().maxCoeff() : 0.0);
    std::printf("%-9s start violation %.2e, correction %.2e, after projection %.2e\n", name,
                ida.stats().start_violation, ida.stats().start_correction, violation);
    EXPECT_GT(ida.stats().start_violation, 1e-6) << name;  // the perturbation was real
    EXPECT_LE(violation, 1e-13 * scale) << name;
    const double t_end = std::string(name) == "andrews" ? 1e-3 : 0.1;
    const RunSummary run = ida.Run(0.0, x_given, y_given, t_end, 0.0, nullptr);
    EXPECT_TRUE(run.ok()) << name << ": " << run.message;
  }
}

TEST(BaselineSetupTest, LinearSolverFollowsDeclaredSparsity) {
  const ProblemInstance pendulum = Make("pendulum");
  const ProblemInstance chain = Make("chain", {{"links", 20}});
  BaselineTolerances tol;
  EXPECT_EQ(
      ExpertIdaOptions(*pendulum.mechanical, IdaFormulation::kGgl, tol, BaselineLinearSolver::kAuto)
          .linear_solver,
      "dense");
  EXPECT_EQ(
      ExpertIdaOptions(*chain.mechanical, IdaFormulation::kGgl, tol, BaselineLinearSolver::kAuto)
          .linear_solver,
      "klu");
  EXPECT_EQ(
      ExpertIdaOptions(*chain.mechanical, IdaFormulation::kGgl, tol, BaselineLinearSolver::kDense)
          .linear_solver,
      "dense");
  EXPECT_EQ(ExpertIdaOptions(*pendulum.mechanical, IdaFormulation::kIndex2, tol,
                             BaselineLinearSolver::kKlu)
                .linear_solver,
            "klu");
}

// 10⁴ links, GGL: u has 6·10⁴ components; the dense matrix (26.8 GiB) is refused up front.
TEST(BaselineSetupTest, TooLargeDenseMatrixIsRefusedWithSizeAndFlag) {
  const ProblemInstance chain = Make("chain", {{"links", 10000}});
  BaselineTolerances tol;
  try {
    ExpertIdaOptions(*chain.mechanical, IdaFormulation::kGgl, tol, BaselineLinearSolver::kDense);
    FAIL() << "a 60000 x 60000 dense matrix was accepted";
  } catch (const Error& e) {
    const std::string what = e.what();
    std::printf("%s\n", what.c_str());
    EXPECT_EQ(e.code(), ReturnCode::kIllInput);
    EXPECT_NE(what.find("60000 x 60000"), std::string::npos) << what;
    EXPECT_NE(what.find("--baseline-linear-solver klu"), std::string::npos) << what;
  }
}

std::string RunDlm(const std::string& args, int* status) {
  const std::string out = ::testing::TempDir() + "/baseline_setup_test.out";
  const std::string command = std::string(DLM_EXECUTABLE) + " " + args + " >" + out + " 2>&1";
  *status = std::system(command.c_str());
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The large-chain reproduction: a 10⁴-link chain through `dlm run --solver ida-ggl` (auto: KLU
// from the declared sparsity), a short interval so that the test stays fast.
TEST(BaselineSetupTest, DlmRunIdaGglOnTenThousandLinksUsesKlu) {
  int status = 0;
  const std::string text = RunDlm(
      "run --problem chain --param links=10000 --solver ida-ggl --rtol 1e-6 --atol 1e-6 "
      "--t-end 0.002 --stats --csv /dev/null",
      &status);
  std::printf("%s", text.c_str());
  EXPECT_EQ(status, 0) << text;
  EXPECT_NE(text.find("linear_solver    klu"), std::string::npos) << text;
  EXPECT_NE(text.find("status           success"), std::string::npos) << text;
  const std::string refused = RunDlm(
      "run --problem chain --param links=10000 --solver ida-ggl --rtol 1e-6 --atol 1e-6 "
      "--t-end 0.002 --baseline-linear-solver dense --csv /dev/null",
      &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(refused.find("60000 x 60000"), std::string::npos) << refused;
  EXPECT_NE(refused.find("--baseline-linear-solver klu"), std::string::npos) << refused;
}

}  // namespace
}  // namespace dlm

// SPDX-License-Identifier: BSD-3-Clause
// The CVODE plugin in a user's CVODE program (support/plugin_programs.h) at CVODE's default
// nonlinear-solver settings: BDF (Newton with CVODE's difference-quotient Jacobian or the
// program's Jacobian of its unconstrained f, or fixed point) ends every step on the constraints
// to the nonlinear solver's tolerance, on the pendulum, Andrews' squeezer and a chain; Adams runs
// the set-ups that stopped with "CVodeGetDky failed" (SUNDIALS' cvPendulum_dns problem).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>

#include "problems/pendulum.h"
#include "problems/problem_registry.h"
#include "support/plugin_programs.h"

namespace dlm {
namespace testing {
namespace {

struct BdfSetup {
  const char* name;
  bool newton;
  bool user_jacobian;
  bool coupling;
};

const BdfSetup kBdfSetups[] = {
    {"bdf-newton-dq", true, false, false},
    {"bdf-newton-dq-coupled", true, false, true},
    {"bdf-newton-own-jacobian", true, true, false},
    {"bdf-newton-own-jacobian-coupled", true, true, true},
    {"bdf-fixed-point", false, false, false},
    {"bdf-fixed-point-coupled", false, false, true},
};

// The largest violation after any accepted step (outputs after every step).
struct Peak {
  const MechanicalSystem* model;
  double max_P = 0.0, max_V = 0.0;
  void operator()(long, double t, const double* state) {
    const int n = model->nq();
    Eigen::Map<const Vector> x(state, n), y(state + n, n);
    Vector Pv(model->nc()), V(model->nc() + model->nv()), d(model->nc()), b(model->nv());
    Matrix J(model->nc() + model->nv(), n);
    model->Constraint(t, x, Pv);
    VelocityResiduals(*model, t, x, y, J, d, b, V);
    if (Pv.size()) max_P = std::max(max_P, Pv.cwiseAbs().maxCoeff());
    if (V.size()) max_V = std::max(max_V, V.cwiseAbs().maxCoeff());
  }
};

TEST(CvodePluginBdf, EveryStepEndsOnTheConstraintsAtTheNonlinearSolversTolerance) {
  struct Problem {
    const char* name;
    double t_end;
  };
  const Problem problems[] = {{"pendulum", 5.0}, {"andrews", 0.03}, {"chain", 2.0}};
  for (const Problem& p : problems) {
    ProblemInstance instance = MakeProblem(FindProblem(p.name), {});
    const Vector y0 = instance.StartState(instance.x0, instance.y0);
    for (const BdfSetup& setup : kBdfSetups) {
      for (double rtol : {1e-4, 1e-7}) {
        ProgramOptions o;
        o.cvode_bdf = true;
        o.cvode_newton = setup.newton;
        o.cvode_user_jacobian = setup.user_jacobian;
        o.cvode_plugin.corrector_coupling = setup.coupling;
        o.rtol = rtol;
        o.atol = rtol * 1e-2;
        auto program = MakeCvodeProgram(*instance.mechanical, o);
        Peak peak{instance.mechanical.get()};
        const RunSummary s = program->Run(0.0, y0, p.t_end, 0.0, std::ref(peak));
        const CvodeProgramCounts& c = CvodeCounts(*program);
        std::cout << p.name << " " << setup.name << " rtol " << rtol << ": " << c.steps
                  << " steps, " << c.error_test_failures << " error-test and "
                  << c.convergence_failures << " convergence failures, "
                  << double(c.nonlinear_iters) / std::max(1L, c.steps)
                  << " iterations per step; max |P| " << peak.max_P << " (" << peak.max_P / rtol
                  << " rtol), max |V| " << peak.max_V << " (" << peak.max_V / rtol << " rtol)\n";
        EXPECT_TRUE(s.ok()) << p.name << " " << setup.name << ": " << s.message;
        EXPECT_TRUE(c.plugin.bdf);
        EXPECT_LE(peak.max_P, 10.0 * rtol) << p.name << " " << setup.name;
        EXPECT_LE(peak.max_V, 10.0 * rtol) << p.name << " " << setup.name;
      }
    }
  }
}

// SUNDIALS' cvPendulum_dns problem (m = 1, l = 1, g = 13.75…, period 2), to t = 30 with one
// CV_NORMAL output, as the ported example ran it.
TEST(CvodePluginAdams, RunsTheToleranceSetUpsThatStoppedAtTheStepStartRecovery) {
  Pendulum pendulum(1.0, 1.0, 13.750371636040745654980191559621114395801712);
  Vector y0(4);
  y0 << 1.0, 0.0, 0.0, 0.0;
  const double tolerances[][2] = {{1e-3, 1e-3}, {1e-5, 1e-5}, {1e-6, 1e-9}, {1e-8, 1e-8}};
  for (const auto& tol : tolerances) {
    for (bool newton : {false, true}) {
      ProgramOptions o;
      o.rtol = tol[0];
      o.atol = tol[1];
      o.cvode_newton = newton;
      auto program = MakeCvodeProgram(pendulum, o);
      const RunSummary s = program->Run(0.0, y0, 30.0, 30.0, nullptr);
      const CvodeProgramCounts& c = CvodeCounts(*program);
      std::cout << "adams " << (newton ? "newton" : "fixed point") << " rtol " << tol[0]
                << " atol " << tol[1] << ": " << c.steps << " steps, max order "
                << c.plugin.max_order_used << ", max |P_n| " << s.max_abs_P << "\n";
      ASSERT_TRUE(s.ok()) << s.message;
      EXPECT_FALSE(c.plugin.bdf);
      EXPECT_EQ(c.plugin.new_steps, c.steps - 1);
      EXPECT_LE(s.max_abs_P, 100.0 * tol[0]);
    }
  }
}

}  // namespace
}  // namespace testing
}  // namespace dlm

// SPDX-License-Identifier: BSD-3-Clause
// The CVODE plugin in a user's CVODE program (support/plugin_programs.h) at CVODE's default
// nonlinear-solver settings: BDF (Newton with CVODE's difference-quotient Jacobian or the
// program's Jacobian of its unconstrained f, or fixed point) ends every step on the constraints
// to the nonlinear solver's tolerance, on the pendulum, Andrews' squeezer and a chain; Adams runs
// the set-ups that stopped with "CVodeGetDky failed" (SUNDIALS' cvPendulum_dns problem).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <string>

#include "problems/pendulum.h"
#include "problems/pendulum_exact.h"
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

// The plugin's default (the coupling term on) with each corrector, then without the term.
const BdfSetup kBdfSetups[] = {
    {"bdf-newton-dq", true, false, true},
    {"bdf-newton-own-jacobian", true, true, true},
    {"bdf-fixed-point", false, false, true},
    {"bdf-newton-dq-uncoupled", true, false, false},
    {"bdf-newton-own-jacobian-uncoupled", true, true, false},
    {"bdf-fixed-point-uncoupled", false, false, false},
};

// The largest violation after any accepted step (outputs after every step), and the largest
// position error against `exact` where one is given.
struct Peak {
  const MechanicalSystem* model;
  const PendulumExact* exact = nullptr;
  double max_P = 0.0, max_V = 0.0, max_x_error = 0.0;
  void operator()(long, double t, const double* state) {
    const int n = model->nq();
    Eigen::Map<const Vector> x(state, n), y(state + n, n);
    Vector Pv(model->nc()), V(model->nc() + model->nv()), d(model->nc()), b(model->nv());
    Matrix J(model->nc() + model->nv(), n);
    model->Constraint(t, x, Pv);
    VelocityResiduals(*model, t, x, y, J, d, b, V);
    if (Pv.size()) max_P = std::max(max_P, Pv.cwiseAbs().maxCoeff());
    if (V.size()) max_V = std::max(max_V, V.cwiseAbs().maxCoeff());
    if (exact != nullptr) {
      max_x_error = std::max(max_x_error, (x - exact->At(t).x).cwiseAbs().maxCoeff());
    }
  }
};

ProgramOptions BdfOptions(const BdfSetup& setup, double rtol, double atol) {
  ProgramOptions o;
  o.cvode_bdf = true;
  o.cvode_newton = setup.newton;
  o.cvode_user_jacobian = setup.user_jacobian;
  o.cvode_plugin.corrector_coupling = setup.coupling;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

// The violation after every accepted step is the nonlinear solver's: CVODE stops Newton when the
// weighted RMS norm of the last correction is below 0.1 of the local error test's, so the
// constraints, linear in that correction, hold to a few rtol (the velocities' weights are
// rtol·|y|, larger than 1 on Andrews and the chain); fixed point makes each sweep a Gauss–Newton
// step in the constraints' normal directions, so P is at round-off. Without the coupling term
// Newton's V is up to two orders above rtol (printed, asserted only loosely).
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
        auto program = MakeCvodeProgram(*instance.mechanical, BdfOptions(setup, rtol, 1e-2 * rtol));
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
        const double bound = (setup.coupling ? 100.0 : 1000.0) * rtol;
        EXPECT_LE(peak.max_P, bound) << p.name << " " << setup.name;
        EXPECT_LE(peak.max_V, bound) << p.name << " " << setup.name;
        if (!setup.newton) {
          EXPECT_LE(peak.max_P, 1e-3 * rtol) << p.name << " " << setup.name;
        }
      }
    }
  }
}

// The motion keeps BDF's accuracy: on the pendulum (g = 9.8, released from the horizontal) the
// largest position error over [0, 5] against the closed form falls with the tolerance as CVODE's
// error control makes it (tolerance proportionality: a factor of at least 10^3 over rtol =
// 1e-4 … 1e-8, a slope of at least 0.75), and stays within 1000 rtol (the global error over
// five swings; the local error is what CVODE controls).
TEST(CvodePluginBdf, ThePositionErrorFollowsTheTolerance) {
  Pendulum pendulum(1.0, 1.0, 9.8);
  Vector y0(4);
  y0 << 1.0, 0.0, 0.0, 0.0;
  const PendulumExact exact(9.8, 1.0, y0.head<2>(), y0.tail<2>());
  for (const BdfSetup& setup : {kBdfSetups[0], kBdfSetups[2]}) {
    double first = 0.0, last = 0.0;
    for (double rtol : {1e-4, 1e-6, 1e-8}) {
      auto program = MakeCvodeProgram(pendulum, BdfOptions(setup, rtol, rtol));
      Peak peak{&pendulum, &exact};
      const RunSummary s = program->Run(0.0, y0, 5.0, 0.0, std::ref(peak));
      ASSERT_TRUE(s.ok()) << setup.name << ": " << s.message;
      std::cout << setup.name << " rtol = atol = " << rtol << ": " << CvodeCounts(*program).steps
                << " steps, max |x - x_exact| " << peak.max_x_error << " ("
                << peak.max_x_error / rtol << " rtol)\n";
      EXPECT_LE(peak.max_x_error, 1000.0 * rtol) << setup.name;
      if (first == 0.0) first = peak.max_x_error;
      last = peak.max_x_error;
    }
    std::cout << setup.name << ": error ratio over rtol 1e-4 … 1e-8: " << first / last << "\n";
    EXPECT_GE(first / last, 1e3) << setup.name;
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

// SPDX-License-Identifier: BSD-3-Clause
// The CVODE plugin's violations, steps and errors against CVODE with the program's own projection
// (docs/notes/cvode_plugin_levels.md): for the pendulum, Andrews' squeezer and a chain, every
// CVODE set-up of a user program (BDF Newton with CVODE's difference-quotient Jacobian or the
// program's Jacobian of its unconstrained f, BDF fixed point, Adams fixed point and Newton), with
// and without the corrector's coupling term and the projected error estimate, at rtol 1e-3 …
// 1e-10 (atol = 1e-2 rtol): the largest |P| and |V| after any accepted step (CV_ONE_STEP, every
// step an output), CVODE's steps, error-test and convergence failures, nonlinear iterations, and
// the position error at t_end against a reference (dlm's ERK adaptive driver at rtol 1e-12).
//
//   cvode_plugin_levels [problem ...]      (default: pendulum andrews chain)
//
// No wall times: this measures violations and counts, not speed.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "baselines/cvode_projection.h"
#include "dlm/constrained_rhs.h"
#include "dlm/stepper.h"
#include "problems/problem_registry.h"
#include "support/plugin_programs.h"

namespace dlm {
namespace {

struct Config {
  const char* name;
  bool bdf, newton, user_jacobian, coupling, project_error;
};

const Config kConfigs[] = {
    {"bdf newton dq", true, true, false, false, false},
    {"bdf newton dq +c", true, true, false, true, false},
    {"bdf newton dq +e", true, true, false, false, true},
    {"bdf newton dq +c+e", true, true, false, true, true},
    {"bdf newton ownJ", true, true, true, false, false},
    {"bdf newton ownJ +c+e", true, true, true, true, true},
    {"bdf fixedpt", true, false, false, false, false},
    {"bdf fixedpt +c", true, false, false, true, false},
    {"bdf fixedpt +c+e", true, false, false, true, true},
    {"adams fixedpt", false, false, false, false, false},
    {"adams newton dq", false, true, false, false, false},
};

double TEnd(const std::string& problem) {
  if (problem == "andrews") return 0.03;
  if (problem == "pendulum") return 10.0;
  return 5.0;
}

struct Violations {
  const MechanicalSystem* model;
  double P = 0.0, V = 0.0;
  void operator()(long, double t, const double* state) {
    const int n = model->nq();
    Eigen::Map<const Vector> x(state, n), y(state + n, n);
    Vector Pv(model->nc()), Vv(model->nc() + model->nv()), d(model->nc()), b(model->nv());
    Matrix J(model->nc() + model->nv(), n);
    model->Constraint(t, x, Pv);
    VelocityResiduals(*model, t, x, y, J, d, b, Vv);
    if (Pv.size()) P = std::max(P, Pv.cwiseAbs().maxCoeff());
    if (Vv.size()) V = std::max(V, Vv.cwiseAbs().maxCoeff());
  }
};

void RunProblem(const std::string& name) {
  ProblemInstance instance = MakeProblem(FindProblem(name), {});
  const MechanicalSystem& model = *instance.mechanical;
  const Vector y0 = instance.StartState(instance.x0, instance.y0);
  const int nq = model.nq();
  const double t_end = TEnd(name);
  // Reference: dlm's adaptive ERK (merson) at rtol 1e-12.
  Vector reference = y0;
  {
    auto rhs = MakeConstrainedRhs(model, MultiplierOptions());
    StepperOptions o;
    o.kind = StepperKind::kErkAdaptive;
    o.method = "merson";
    o.rtol = 1e-12;
    o.atol = 1e-14;
    auto stepper = MakeStepper(rhs.get(), o);
    const RunSummary s = stepper->Run(0.0, y0, t_end, t_end, [&](long, double, const double* st) {
      reference = Eigen::Map<const Vector>(st, y0.size());
    });
    if (!s.ok()) std::printf("reference failed: %s\n", s.message.c_str());
  }
  std::printf("\n## %s (nq = %d, nc = %d, t_end = %g)\n\n", name.c_str(), nq, model.nc(), t_end);
  std::printf("| set-up | rtol | steps | etf | ncf | nni/step | max P/rtol | max V/rtol | "
              "pos err |\n|---|---|---|---|---|---|---|---|---|\n");
  for (double rtol = 1e-3; rtol >= 1e-10 * 0.99; rtol /= 10.0) {
    for (const Config& c : kConfigs) {
      testing::ProgramOptions o;
      o.rtol = rtol;
      o.atol = 1e-2 * rtol;
      o.cvode_stop_at_outputs = true;  // the last step ends at t_end
      o.cvode_bdf = c.bdf;
      o.cvode_newton = c.newton;
      o.cvode_user_jacobian = c.user_jacobian;
      o.cvode_plugin.corrector_coupling = c.coupling;
      o.cvode_plugin.project_error_estimate = c.project_error;
      auto program = testing::MakeCvodeProgram(model, o);
      Violations v{&model};
      Vector last = y0;
      const RunSummary s = program->Run(0.0, y0, t_end, 0.0, [&](long k, double t, const double* st) {
        v(k, t, st);
        last = Eigen::Map<const Vector>(st, y0.size());
      });
      const testing::CvodeProgramCounts& k = testing::CvodeCounts(*program);
      if (!s.ok()) {
        std::printf("| %s | %.0e | failed: %s |\n", c.name, rtol, s.message.c_str());
        continue;
      }
      const double err = (last.head(nq) - reference.head(nq)).lpNorm<Eigen::Infinity>();
      std::printf("| %s | %.0e | %ld | %ld | %ld | %.2f | %.2g | %.2g | %.2e |\n", c.name, rtol,
                  k.steps, k.error_test_failures, k.convergence_failures,
                  double(k.nonlinear_iters) / std::max(1L, k.steps), v.P / rtol, v.V / rtol, err);
    }
    // CVODE with the program's own projection (the comparisons' cvode-projection baseline).
    for (bool newton : {true, false}) {
      CvodeProjectionOptions po;
      po.rtol = rtol;
      po.atol = 1e-2 * rtol;
      po.atol_velocity = 1e-2 * rtol;
      po.iteration = newton ? CvodeIteration::kNewton : CvodeIteration::kFixedPoint;
      CvodeProjection projection(model, po);
      Vector last = y0;
      const RunSummary s = projection.Run(
          0.0, instance.x0, instance.y0, t_end, 0.0,
          [&](double, ConstVectorRef x, ConstVectorRef y, ConstVectorRef) {
            last.head(nq) = x;
            last.tail(nq) = y;
          });
      if (!s.ok()) {
        std::printf("| projection %s | %.0e | failed: %s |\n", newton ? "newton" : "fixedpt", rtol,
                    s.message.c_str());
        continue;
      }
      const double err = (last.head(nq) - reference.head(nq)).lpNorm<Eigen::Infinity>();
      std::printf("| projection %s | %.0e | %ld | %ld | %ld | | %.2g | %.2g | %.2e |\n",
                  newton ? "newton" : "fixedpt", rtol, s.steps,
                  projection.stats().error_test_failures, projection.stats().convergence_failures,
                  s.max_abs_P / rtol, s.max_abs_V / rtol, err);
    }
  }
}

}  // namespace
}  // namespace dlm

int main(int argc, char** argv) {
  std::vector<std::string> problems;
  for (int i = 1; i < argc; ++i) problems.emplace_back(argv[i]);
  if (problems.empty()) problems = {"pendulum", "andrews", "chain"};
  for (const std::string& p : problems) dlm::RunProblem(p);
  return 0;
}

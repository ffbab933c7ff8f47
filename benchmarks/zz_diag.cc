#include <cstdio>
#include <cstdlib>
#include "problems/problem_registry.h"
#include "support/plugin_programs.h"
using namespace dlm;
int main(int argc, char** argv) {
  ProblemInstance inst = MakeProblem(FindProblem(argv[1]), {});
  const Vector y0 = inst.StartState(inst.x0, inst.y0);
  testing::ProgramOptions o;
  o.rtol = atof(argv[2]); o.atol = 1e-2 * o.rtol;
  o.cvode_bdf = true; o.cvode_newton = true; o.cvode_stop_at_outputs = true;
  o.cvode_user_jacobian = atoi(argv[3]);
  o.cvode_plugin.corrector_coupling = atoi(argv[4]);
  o.cvode_plugin.project_error_estimate = atoi(argv[5]);
  o.cvode_jac_eval_frequency = atoi(argv[6]);
  auto p = testing::MakeCvodeProgram(*inst.mechanical, o);
  RunSummary s = p->Run(0.0, y0, atof(argv[7]), 0.0, nullptr);
  auto& c = testing::CvodeCounts(*p);
  printf("ok %d steps %ld etf %ld ncf %ld nni %ld nje %ld rhs %ld | plugin corr %ld jac %ld init %ld restart %ld | %s\n", s.ok(), c.steps, c.error_test_failures, c.convergence_failures, c.nonlinear_iters, c.jacobian_evals, c.rhs_calls, c.plugin.corrector_calls, c.plugin.jacobian_calls, c.plugin.initial_calls, c.plugin.restart_calls, s.message.c_str());
}

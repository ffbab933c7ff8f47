// SPDX-License-Identifier: BSD-3-Clause
// Test-side "user programs" for the plugins: each creates the user's own integrator (ERKStep,
// ARKStep explicit, CVODE Adams with fixed-point iteration) with its own free-motion RHS for a
// MechanicalSystem, attaches the plugin as a user would, and runs the program's ordinary loop.
// They expose the stepper-seam Run signature so that the conformance suite can register each
// with one line.
#ifndef DLM_TESTS_SUPPORT_PLUGIN_PROGRAMS_H_
#define DLM_TESTS_SUPPORT_PLUGIN_PROGRAMS_H_

#include <functional>
#include <memory>
#include <string>

#include "dlm/cvode_plugin.h"
#include "dlm/mechanical_system.h"
#include "dlm/multiplier_options.h"
#include "dlm/run_summary.h"
#include "dlm/internal/step_hook.h"

namespace dlm {
namespace testing {

// Called at the start (step 0) and at every output time with the program's state there.
using ProgramOutputFn = std::function<void(long step, double t, const double* state)>;

// What a user program is set up with.
struct ProgramOptions {
  std::string method = "merson";  // ERKStep/ARKStep table (butcher_tables.h)
  double h = 0.01;                // > 0 fixed steps; 0 adaptive (ERK/ARK); CVODE ignores it
  double rtol = 1e-8;             // adaptive and CVODE
  double atol = 1e-10;
  bool own_rhs = true;  // false: f = NULL, dlm computes the free motion
  MultiplierOptions multiplier;
  // CVODE: the method and its corrector, as the program sets them up.
  bool cvode_bdf = false;     // CV_BDF (else CV_ADAMS)
  bool cvode_newton = false;  // Newton with a linear solver (else SUNNonlinSol_FixedPoint)
  std::string cvode_linear_solver = "dense";  // Newton: "dense", "band" (full width), "spgmr"
  // Newton, dense or band: the program's own Jacobian of its UNCONSTRAINED f (CVodeSetJacFn),
  // else CVODE's difference quotients.
  bool cvode_user_jacobian = false;
  long cvode_jac_eval_frequency = 0;  // > 0: CVodeSetJacEvalFrequency (diagnostics)
  bool cvode_stop_at_outputs = false;  // CVodeSetStopTime at every output time (or t_end)
  CvodePluginOptions cvode_plugin;  // the plugin's options
};

// A user's program with a plugin attached.
class PluginProgram {
 public:
  virtual ~PluginProgram() = default;
  // The program's loop from (t0, state0) to t_end with outputs every output_every (fixed steps:
  // a whole number of steps; 0: after every step). Failures are in the summary.
  virtual RunSummary Run(double t0, ConstVectorRef state0, double t_end, double output_every,
                         const ProgramOutputFn& output) = 0;
  // Receives every RHS evaluation with its step start.
  virtual void set_observer(StageObserver* observer) = 0;
};

// The three programs on `model` (which must outlive the program).
std::unique_ptr<PluginProgram> MakeErkStepProgram(const MechanicalSystem& model,
                                                  const ProgramOptions& options);
std::unique_ptr<PluginProgram> MakeArkStepProgram(const MechanicalSystem& model,
                                                  const ProgramOptions& options);
std::unique_ptr<PluginProgram> MakeCvodeProgram(const MechanicalSystem& model,
                                                const ProgramOptions& options);

// The CVODE program's counts of its last run (CVODE's getters and the plugin's).
struct CvodeProgramCounts {
  long steps = 0, error_test_failures = 0, convergence_failures = 0, nonlinear_iters = 0;
  long rhs_calls = 0, jacobian_evals = 0;
  CvodePluginStats plugin;
};
// The counts of a program made by MakeCvodeProgram.
const CvodeProgramCounts& CvodeCounts(const PluginProgram& program);

}  // namespace testing
}  // namespace dlm

#endif  // DLM_TESTS_SUPPORT_PLUGIN_PROGRAMS_H_

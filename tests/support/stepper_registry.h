// SPDX-License-Identifier: BSD-3-Clause
// Every stepper behind dlm's seam (adapters/dlm/stepper.h), as the conformance suite
// (stepper_conformance_test.cc) runs them: one entry per stepper, registered in
// stepper_registry.cc with ONE line each. Adding a stepper (a CVODE or ARKStep plugin, say)
// means adding its line there; the suite then checks every promise it declares.
#ifndef DLM_TESTS_SUPPORT_STEPPER_REGISTRY_H_
#define DLM_TESTS_SUPPORT_STEPPER_REGISTRY_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dlm/mechanical_system.h"
#include "dlm/multiplier_options.h"
#include "dlm/stepped_rhs.h"
#include "dlm/stepper.h"

namespace dlm {
namespace testing {

// A stepper set up on a model, with what it evaluates.
struct StepperSetup {
  std::unique_ptr<SteppedRhs> rhs;  // the RHS the stepper evaluates, when it does not own one
  std::unique_ptr<Stepper> stepper;
};

// Sets a stepper up on `model` (which outlives it) with the multipliers `options`; `h` is the
// step size of fixed-step steppers (the others use their own tolerances).
using StepperFactory = std::function<StepperSetup(const MechanicalSystem& model,
                                                  const MultiplierOptions& options, double h)>;

struct StepperEntry {
  std::string name;  // a test-name fragment: letters, digits and underscores
  StepperFactory make;
};

// The registered steppers, in registration order.
const std::vector<StepperEntry>& RegisteredSteppers();

// The factory of a dlm stepper of MakeStepper with `options` (kErkFixed: h replaced by the
// factory's h) on MakeConstrainedRhs(model, multipliers).
StepperFactory DlmStepper(const StepperOptions& options);

// The factory of the ErkPlugin attached to a small ERKStep program of the test's own (fixed
// steps of h with `method`): an ordinary user program whose RHS is the free motion.
StepperFactory ErkPluginProgram(const std::string& method);

// The factories of the ARKStep plugin (fixed steps of h with `method`) and of the CVODE plugin
// (Adams, fixed-point iteration, rtol 1e-8, atol 1e-10), each attached to a user program of
// plugin_programs.h with f = NULL.
StepperFactory ArkStepPluginProgram(const std::string& method);
StepperFactory CvodePluginProgram();
// The CVODE BDF program of plugin_programs.h (Newton with CVODE's dense difference-quotient
// Jacobian, or fixed point) with the promises of cvode_plugin.h.
StepperFactory CvodeBdfPluginProgram(bool newton);

// The factory of a baseline (baseline_stepper.h) by name, with rtol = 1e-8, atol = 1e-10.
StepperFactory Baseline(const std::string& solver);

}  // namespace testing
}  // namespace dlm

#endif  // DLM_TESTS_SUPPORT_STEPPER_REGISTRY_H_

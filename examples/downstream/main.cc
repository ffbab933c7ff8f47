// SPDX-License-Identifier: BSD-3-Clause
// A program outside the dlm source tree that uses the INSTALLED package: the planar pendulum
// (unit mass on a rod of length 1, gravity g) integrated with the discrete multiplier on ARKODE
// ERKStep, fixed steps of Merson's method, through the public API only (constrained_rhs.h,
// stepper.h). Exits non-zero when the run fails or the rod
// constraint P = |x|² − 1 is not held to 1e-8 at the outputs over 10 s.
#include <cmath>
#include <cstdio>

#include "dlm/constrained_rhs.h"
#include "dlm/stepper.h"
#include "dlm/version.h"
#include "pendulum.h"

int main() {
  Pendulum pendulum;
  // The discrete multiplier (the default formulation) on ERKStep with fixed Merson steps.
  const auto rhs = dlm::MakeConstrainedRhs(pendulum, dlm::MultiplierOptions{});
  dlm::StepperOptions options;
  options.kind = dlm::StepperKind::kErkFixed;
  options.method = "merson";
  options.h = 0.01;
  const auto stepper = dlm::MakeStepper(rhs.get(), options);

  dlm::Vector start(4);
  start << 1.0, 0.0, 0.0, 0.0;  // (x, y): horizontal rod at rest
  double max_abs_P = 0.0, x_end[2] = {0.0, 0.0};
  const dlm::RunSummary summary =
      stepper->Run(0.0, start, 10.0, 0.1, [&](long, double, const double* s) {
        max_abs_P = std::fmax(max_abs_P, std::fabs(s[0] * s[0] + s[1] * s[1] - 1.0));
        x_end[0] = s[0];
        x_end[1] = s[1];
      });
  std::printf("dlm %s: t = %g, %ld steps, x = (%.10f, %.10f), max |P| at outputs = %.3e\n",
              DLM_VERSION_STRING, summary.t_final, summary.steps, x_end[0], x_end[1], max_abs_P);
  if (!summary.ok()) {
    std::fprintf(stderr, "run failed: %s\n", summary.message.c_str());
    return 1;
  }
  return max_abs_P < 1e-8 ? 0 : 1;
}

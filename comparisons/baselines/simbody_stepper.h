// SPDX-License-Identifier: BSD-3-Clause
// Simbody 3.7 as a multibody peer behind dlm's stepper seam (adapters/dlm/stepper.h): the
// pendulum and the planar chain built in Simbody (simbody_model.h) in two forms — "simbody-
// cartesian", free particles held by Constraint::Rod (the Cartesian DAE dlm integrates), and
// "simbody-pin", a tree of MobilizedBody::Pin (Simbody's own formulation) — and integrated by
// RungeKuttaMersonIntegrator or CPodesIntegrator. The state is dlm's (x, y): the bobs' positions
// and velocities. Outputs at the output times are Simbody's (interpolated and projected, its
// defaults); max_abs_P and max_abs_V are measured at every internal step end. wall_seconds:
// RunClock around the stepping (after Integrator::initialize), the outputs and the violation
// measurements left out. Built only with -DDLM_WITH_SIMBODY=ON (docs/notes/simbody.md); without
// it SimbodySolverNames() is empty and MakeSimbodyStepper throws.
#ifndef DLM_COMPARISONS_BASELINES_SIMBODY_STEPPER_H_
#define DLM_COMPARISONS_BASELINES_SIMBODY_STEPPER_H_

#include <memory>
#include <string>
#include <vector>

#include "dlm/mechanical_system.h"
#include "dlm/stepper.h"

namespace dlm {

struct SimbodyOptions {
  std::string solver = "simbody-pin";  // one of SimbodySolverNames()
  std::string integrator = "merson";   // one of SimbodyIntegratorNames()
  // Integrator::setAccuracy, in (0, 1] (from --rtol).
  double accuracy = 1e-6;
  // Integrator::setConstraintTolerance, in (0, 1]; 0: the accuracy (Simbody's own default would
  // be accuracy / 10). The pin form has no constraints.
  double constraint_tolerance = 0.0;

  // True when usable; otherwise *why names the field and the valid values.
  bool IsValid(std::string* why) const;
};

// "simbody-cartesian", "simbody-pin" when dlm is built with Simbody; empty otherwise.
std::vector<std::string> SimbodySolverNames();
// "merson" (RungeKuttaMersonIntegrator), "cpodes" (CPodesIntegrator, BDF with Newton).
std::vector<std::string> SimbodyIntegratorNames();
// True when `solver` is one of SimbodySolverNames().
bool IsSimbodySolver(const std::string& solver);
// "Simbody 3.7 (optimised build: -O3 -DNDEBUG, /opt/dlm/simbody-3.7)" or "none".
std::string SimbodyBuildInfo();

// The stepper for a Pendulum or a Chain (comparisons/problems/); `system` must outlive it.
// Throws Error(kIllInput) for another model, invalid options, or a build without Simbody.
std::unique_ptr<Stepper> MakeSimbodyStepper(const MechanicalSystem& system,
                                            const SimbodyOptions& options);

}  // namespace dlm

#endif  // DLM_COMPARISONS_BASELINES_SIMBODY_STEPPER_H_

// SPDX-License-Identifier: BSD-3-Clause
// simbody_stepper.h without Simbody (-DDLM_WITH_SIMBODY=OFF): no Simbody solvers.
#include "baselines/simbody_stepper.h"
#include "dlm/error.h"

namespace dlm {

bool SimbodyOptions::IsValid(std::string* why) const {
  if (why) *why = "dlm was built without Simbody (docs/notes/simbody.md)";
  return false;
}

std::vector<std::string> SimbodySolverNames() { return {}; }

std::vector<std::string> SimbodyIntegratorNames() { return {"merson", "cpodes"}; }

bool IsSimbodySolver(const std::string&) { return false; }

std::string SimbodyBuildInfo() { return "none (built with DLM_WITH_SIMBODY=OFF)"; }

std::unique_ptr<Stepper> MakeSimbodyStepper(const MechanicalSystem&, const SimbodyOptions&) {
  throw Error(ReturnCode::kIllInput,
              "dlm was built without Simbody: build it with scripts/build_simbody.sh and "
              "configure with -DDLM_WITH_SIMBODY=ON (docs/notes/simbody.md)");
}

}  // namespace dlm

// Names of formulations and weightings.
#include "dlm/formulation.h"

namespace dlm {

const char* ToString(Formulation formulation) {
  return formulation == Formulation::kDiscrete ? "discrete" : "classical";
}

const char* ToString(Weighting weighting) {
  return weighting == Weighting::kIdentity ? "identity" : "inverse-mass";
}

bool FromString(const std::string& name, Formulation* formulation) {
  for (Formulation f : {Formulation::kDiscrete, Formulation::kClassical}) {
    if (name == ToString(f)) {
      *formulation = f;
      return true;
    }
  }
  return false;
}

bool FromString(const std::string& name, Weighting* weighting) {
  for (Weighting w : {Weighting::kIdentity, Weighting::kInverseMass}) {
    if (name == ToString(w)) {
      *weighting = w;
      return true;
    }
  }
  return false;
}

std::vector<std::string> FormulationNames() {
  return {ToString(Formulation::kDiscrete), ToString(Formulation::kClassical)};
}

std::vector<std::string> WeightingNames() {
  return {ToString(Weighting::kIdentity), ToString(Weighting::kInverseMass)};
}

}  // namespace dlm

// SPDX-License-Identifier: BSD-3-Clause
// Names of formulations and weightings.
#include "dlm/formulation.h"

namespace dlm {
namespace {

constexpr Formulation kFormulations[] = {Formulation::kDiscrete, Formulation::kClassical,
                                         Formulation::kBaumgarte};
constexpr Weighting kWeightings[] = {Weighting::kIdentity, Weighting::kInverseMass,
                                     Weighting::kUser};

template <typename Enum, size_t N>
bool ParseName(const std::string& name, const Enum (&all)[N], Enum* out) {
  for (Enum e : all) {
    if (name == ToString(e)) {
      *out = e;
      return true;
    }
  }
  return false;
}

template <typename Enum, size_t N>
std::vector<std::string> AllNames(const Enum (&all)[N]) {
  std::vector<std::string> names;
  for (Enum e : all) names.emplace_back(ToString(e));
  return names;
}

}  // namespace

const char* ToString(Formulation formulation) {
  switch (formulation) {
    case Formulation::kDiscrete: return "discrete";
    case Formulation::kClassical: return "classical";
    case Formulation::kBaumgarte: return "baumgarte";
  }
  return "unknown";
}

const char* ToString(Weighting weighting) {
  switch (weighting) {
    case Weighting::kIdentity: return "identity";
    case Weighting::kInverseMass: return "inverse-mass";
    case Weighting::kUser: return "user";
  }
  return "unknown";
}

bool FromString(const std::string& name, Formulation* f) { return ParseName(name, kFormulations, f); }
bool FromString(const std::string& name, Weighting* w) { return ParseName(name, kWeightings, w); }
std::vector<std::string> FormulationNames() { return AllNames(kFormulations); }
std::vector<std::string> WeightingNames() { return AllNames(kWeightings); }

}  // namespace dlm

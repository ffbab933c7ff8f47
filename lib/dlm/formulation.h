// The choices that define how the multipliers are formed (method.md §2–§3): the formulation
// (discrete multiplier B, classical multiplier A) and the weighting matrix X of the position
// multiplier μ. The velocity weighting is Y = M⁻¹ throughout, so that M Y Cᵀ λ = Cᵀ λ is the
// physical constraint force.
#ifndef DLM_FORMULATION_H_
#define DLM_FORMULATION_H_

#include <string>
#include <vector>

namespace dlm {

enum class Formulation {
  // Formulation B, the method: constraints demanded at the END of each step, with the
  // compensation terms P_n/h and V_n/h frozen at the step start (method.md §3).
  kDiscrete,
  // Formulation A: λ from P̈ = 0, μ = 0; drifts (the baseline).
  kClassical,
};

// Weighting matrix X of ẋ = y + X Cᵀ μ.
enum class Weighting {
  kIdentity,     // X = I: μ needs its own factorisation of C Cᵀ.
  kInverseMass,  // X = M⁻¹ = Y: one factorisation of C M⁻¹ Cᵀ serves μ and λ.
};

const char* ToString(Formulation formulation);
const char* ToString(Weighting weighting);
// Parse "discrete"/"classical" and "identity"/"inverse-mass"; false on an unknown name.
bool FromString(const std::string& name, Formulation* formulation);
bool FromString(const std::string& name, Weighting* weighting);
std::vector<std::string> FormulationNames();
std::vector<std::string> WeightingNames();

}  // namespace dlm

#endif  // DLM_FORMULATION_H_

// SPDX-License-Identifier: BSD-3-Clause
// clang-format off
/// \file
/// The choices that define how the multipliers are formed (docs/method.md §2–§3, §7.8): the
/// formulation (discrete multiplier B, classical multiplier A, classical with Baumgarte
/// stabilisation) and the weighting matrices X, Y (mechanical) and Z (first-order).
/// \code
///   dlm::MultiplierOptions options;
///   if (!dlm::FromString("baumgarte", &options.formulation))  // the names: FormulationNames()
///     std::fprintf(stderr, "unknown formulation\n");
///   options.alpha = options.beta = 10.0;                       // the Baumgarte gains
/// \endcode
// clang-format on
#ifndef DLM_FORMULATION_H_
#define DLM_FORMULATION_H_

#include <string>
#include <vector>

#include "dlm/core_export.h"

namespace dlm {

/// Which multiplier the RHS forms.
enum class Formulation {
  /// Formulation B, the method: constraints demanded at the END of each step, with the
  /// compensation terms P_n/h and V_n/h frozen at the step start (docs/method.md §3).
  kDiscrete,
  /// Formulation A: λ from P̈ = 0 (first-order: Ṗ = 0), μ = 0; drifts (the baseline).
  kClassical,
  /// Formulation A with Baumgarte stabilisation: λ from P̈ + 2α Ṗ + β² P = 0 (docs/method.md §7.8);
  /// velocity-level constraints V̇ + 2α V = 0; first-order systems Ṗ + α P = 0.
  kBaumgarte,
};

/// A weighting matrix: X of ẋ = y + X Cᵀ μ, Y of M ẏ = B + F + M Y Cᵀ λ, Z of the first-order
/// G ẋ = B + F + G Z Cᵀ λ.
enum class Weighting {
  kIdentity,     ///< I.
  kInverseMass,  ///< M⁻¹ (G⁻¹ for a first-order system). X = Y = M⁻¹ share one factorisation.
  kUser,         ///< A symmetric positive definite matrix supplied by a callback.
};

/// "discrete", "classical" or "baumgarte".
DLM_CORE_EXPORT const char* ToString(Formulation formulation);
/// "identity", "inverse-mass" or "user".
DLM_CORE_EXPORT const char* ToString(Weighting weighting);
/// Parse "discrete"/"classical"/"baumgarte" and "identity"/"inverse-mass"/"user"; false on an
/// unknown name.
DLM_CORE_EXPORT bool FromString(const std::string& name, Formulation* formulation);
/// As above, for a Weighting.
DLM_CORE_EXPORT bool FromString(const std::string& name, Weighting* weighting);
/// The names FromString accepts for a Formulation, for messages and help texts.
DLM_CORE_EXPORT std::vector<std::string> FormulationNames();
/// The names FromString accepts for a Weighting.
DLM_CORE_EXPORT std::vector<std::string> WeightingNames();

}  // namespace dlm

#endif  // DLM_FORMULATION_H_

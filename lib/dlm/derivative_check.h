// SPDX-License-Identifier: BSD-3-Clause
// clang-format off
/// \file
/// A check of a model's hand-written constraint derivatives against finite differences of its own
/// constraint function, for users who code C, d and Ċy − ḋ by hand (AutoDiffMechanicalSystem gets
/// them exactly and needs no check). At one point (t, x, y) it compares, entry by entry,
///     C = P_x, d = −P_t  with central differences of P in each x_j and in t
///     Ċy − ḋ             with the second central difference of φ(s) = P(x + s y, t + s) at s = 0
///     Ȧy − ḃ  (nv > 0)   with the central difference of ψ(s) = A(x_s, t + s) y − b(x_s, t + s),
///                        x_s = x + s y
/// every difference improved by one Richardson extrapolation (step h and h/2), so that about
/// 1e−10 relative error remains for smooth models. Usage (model: a dlm::MechanicalSystem):
/// \code
///   dlm::DerivativeReport report = dlm::CheckDerivatives(model, t, x, y);
///   if (!report.ok(1e-6)) std::fprintf(stderr, "%s\n", report.ToString().c_str());
/// \endcode
// clang-format on
#ifndef DLM_DERIVATIVE_CHECK_H_
#define DLM_DERIVATIVE_CHECK_H_

#include <string>
#include <vector>

#include "dlm/core_export.h"
#include "dlm/first_order_system.h"
#include "dlm/mechanical_system.h"

namespace dlm {

/// Steps and scales of the finite differences of CheckDerivatives.
struct DLM_CORE_EXPORT DerivativeCheckOptions {
  /// Relative step of the first differences: h = first_step · max(1, |x_j|) in x_j and
  /// h = first_step · time_scale in t.
  double first_step = 1e-3;
  /// Relative step of the second difference for Ċy − ḋ (and of the first difference for Ȧy − ḃ)
  /// along (y, 1): s = step · min(time_scale, max(1, ‖x‖∞) / ‖y‖∞), so that neither the position
  /// shift s·y nor the time shift s exceeds its scale.
  double second_step = 5e-3;
  /// The time over which the model's constraints change appreciably [s] (1/Ω for a wire rotating
  /// at Ω); sets the step in t.
  double time_scale = 1.0;
  /// Magnitudes below this count as zero in relative errors (see DerivativeCheck).
  double scale_floor = 1e-12;

  /// True when every step and scale is finite and positive; otherwise says why in *why.
  bool IsValid(std::string* why) const;
};

/// The comparison of one quantity (a matrix, or a vector with cols = 1). For entry (i,j) with model
/// value a and finite-difference value b, the absolute error is |a − b| and the relative error is
///
///     |a − b| / max(|a|, |b|, s, scale_floor),   s = the largest |a| or |b| over the quantity,
///
/// so that an entry that is zero up to difference noise beside O(1) entries does not count as
/// wrong, while an error in any entry that matters does. NaN in either counts as infinite error.
struct DLM_CORE_EXPORT DerivativeCheck {
  std::string quantity;  ///< "C", "d", "Cdot*y-ddot" or "Adot*y-bdot"
  /// Number of rows of the quantity.
  int rows = 0;
  /// Number of columns of the quantity (1 for a vector).
  int cols = 0;
  /// Largest absolute error |a − b| over the entries.
  double max_abs_error = 0.0;
  /// Largest relative error over the entries (definition above).
  double max_rel_error = 0.0;
  /// The entry with the largest relative error; −1 when the quantity has no entries.
  int worst_row = -1;
  /// Column of that entry (0 for a vector).
  int worst_col = -1;
  /// The model's value of that entry.
  double worst_model = 0.0;
  /// The finite-difference value of that entry.
  double worst_finite_difference = 0.0;
  /// The worst entry in words: "C(0,1): model 3, finite difference 2 (relative error 3.3e-01)";
  /// vectors are indexed "d(0)". Empty when the quantity has no entries.
  std::string worst;
};

/// The outcome of CheckDerivatives: one DerivativeCheck per quantity, in the order C, d,
/// Cdot*y-ddot, Adot*y-bdot (the last only when nv > 0; first-order systems: C, d).
struct DLM_CORE_EXPORT DerivativeReport {
  /// The checks, one per quantity, in the order above.
  std::vector<DerivativeCheck> checks;

  /// True when every quantity's largest relative error is at most tol (1e-6 is a good choice).
  bool ok(double tol) const;
  /// The check with the largest relative error, or nullptr when there are no checks.
  const DerivativeCheck* Worst() const;
  /// One line per quantity: its errors and its worst entry.
  std::string ToString() const;
};

/// Checks the model's C, d, Ċy − ḋ and (nv > 0) Ȧy − ḃ at (t, x, y) against finite differences of
/// its Constraint (and VelocityConstraintMatrix/Rhs). A and b themselves are, like P, the model's
/// definition and have nothing to be checked against. Throws Error(kIllInput) for x or y of the
/// wrong size or non-finite, or invalid options.
DLM_CORE_EXPORT DerivativeReport CheckDerivatives(const MechanicalSystem& system, double t, ConstVectorRef x,
                                  ConstVectorRef y, const DerivativeCheckOptions& options = {});

/// Checks the first-order model's C and d at (t, x) against finite differences of its Constraint.
DLM_CORE_EXPORT DerivativeReport CheckDerivatives(const FirstOrderSystem& system, double t, ConstVectorRef x,
                                  const DerivativeCheckOptions& options = {});

}  // namespace dlm

#endif  // DLM_DERIVATIVE_CHECK_H_

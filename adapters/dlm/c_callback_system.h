/// \file
/// The mechanical model of the C API (dlm_c.h): a MechanicalSystem whose mass, forces and
/// constraint functions are the C callbacks a program set with DLMSetXxx. A callback's nonzero
/// return becomes Error(kRecoverable) (> 0) or Error(kCallbackFailed) (< 0) with a message naming
/// the callback and t; the callback guard of the plugin turns that back into SUNDIALS' integer,
/// so no exception reaches C. Matrices are exchanged column-major and contiguous; when Eigen hands
/// over a block with another stride, the values go through scratch storage sized once.
#ifndef DLM_C_CALLBACK_SYSTEM_H_
#define DLM_C_CALLBACK_SYSTEM_H_

#include <string>

#include "dlm/dlm_c.h"
#include "dlm/mechanical_system.h"

namespace dlm {
namespace internal {

/// The callbacks of one C model and the pointer they receive.
struct CCallbacks {
  DLMMassFn mass = nullptr;  ///< null: M = I
  bool constant_mass = true;
  DLMForcesFn forces = nullptr;
  DLMConstraintFn constraint = nullptr;
  DLMJacobianFn jacobian = nullptr;
  DLMConstraintTimeFn time_term = nullptr;  ///< null: d = 0
  DLMAccelerationTermFn acceleration = nullptr;
  DLMEvaluateFn evaluate = nullptr;  ///< null: one callback per quantity
  void* user_data = nullptr;
};

class CCallbackSystem : public MechanicalSystem {
 public:
  /// nq > 0 positions, nc >= 0 constraints; `callbacks` must outlive this object (the C memory
  /// owns both) and may change user_data between calls.
  CCallbackSystem(int nq, int nc, const CCallbacks* callbacks);

  /// Empty when the callbacks suffice for an attachment (with `free_motion_given`: the program
  /// supplies ẋ, M⁻¹ (B + F) itself); otherwise which DLMSetXxx is missing.
  std::string Missing(bool free_motion_given) const;

  int nq() const override { return nq_; }
  int nc() const override { return nc_; }
  void Mass(double t, ConstVectorRef x, MatrixRef M) const override;
  bool HasConstantMass() const override;
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override;
  void Constraint(double t, ConstVectorRef x, VectorRef P) const override;
  void ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const override;
  void ConstraintTimeTerm(double t, ConstVectorRef x, VectorRef d) const override;
  void AccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y,
                        VectorRef a) const override;
  /// The program's DLMEvaluateFn when set, else one callback per quantity.
  void Evaluate(double t, ConstVectorRef x, ConstVectorRef y,
                const EvaluationOutputs& out) const override;

 private:
  /// Writes the matrix of `fill` (a callback filling rows×cols column-major values) into out.
  template <typename Fill>
  void FillMatrix(MatrixRef out, Fill&& fill) const;

  const int nq_, nc_;
  const CCallbacks* callbacks_;
  mutable Matrix scratch_;  ///< nq×nq: for a matrix block that is not contiguous
};

/// Throws Error(kRecoverable) for flag > 0 and Error(kCallbackFailed) for flag < 0, naming the
/// callback `name` (as "the constraint function P (DLMSetConstraintFn)") and t.
void CheckCallbackFlag(int flag, const char* name, double t);

}  // namespace internal
}  // namespace dlm

#endif  // DLM_C_CALLBACK_SYSTEM_H_

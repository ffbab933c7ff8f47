// The C callbacks behind a MechanicalSystem.
#include "dlm/c_callback_system.h"

#include <sstream>

#include "dlm/error.h"

namespace dlm {
namespace internal {

void CheckCallbackFlag(int flag, const char* name, double t) {
  if (flag == 0) return;
  std::ostringstream os;
  os << "at t = " << t << ": " << name << " returned " << flag
     << (flag > 0 ? " (recoverable: the integrator may retry with a smaller step)"
                  : " (fatal: the integration stops)");
  throw Error(flag > 0 ? ReturnCode::kRecoverable : ReturnCode::kCallbackFailed, os.str());
}

CCallbackSystem::CCallbackSystem(int nq, int nc, const CCallbacks* callbacks)
    : nq_(nq), nc_(nc), callbacks_(callbacks), scratch_(Matrix::Zero(nq, nq)) {}

std::string CCallbackSystem::Missing(bool free_motion_given) const {
  std::string missing;
  auto need = [&](bool present, const char* what) {
    if (present) return;
    missing += missing.empty() ? "" : ", ";
    missing += what;
  };
  if (nc_ > 0) {
    need(callbacks_->constraint != nullptr, "DLMSetConstraintFn (P)");
    need(callbacks_->jacobian != nullptr, "DLMSetJacobianFn (C)");
    need(callbacks_->acceleration != nullptr, "DLMSetAccelerationTermFn (Ċy − ḋ)");
  }
  if (!free_motion_given) need(callbacks_->forces != nullptr, "DLMSetForcesFn (B + F)");
  return missing;
}

template <typename Fill>
void CCallbackSystem::FillMatrix(MatrixRef out, Fill&& fill) const {
  if (out.outerStride() == out.rows()) {
    fill(out.data());
    return;
  }
  // A block of a larger matrix (the top rows of [C; A]): fill contiguous storage, then copy.
  double* values = scratch_.data();
  fill(values);
  out = Eigen::Map<const Matrix>(values, out.rows(), out.cols());
}

void CCallbackSystem::Mass(double t, ConstVectorRef x, MatrixRef M) const {
  if (callbacks_->mass == nullptr) {
    M.setIdentity();
    return;
  }
  FillMatrix(M, [&](double* values) {
    CheckCallbackFlag(callbacks_->mass(t, x.data(), values, callbacks_->user_data),
                      "the mass function M (DLMSetMassFn)", t);
  });
}

bool CCallbackSystem::HasConstantMass() const {
  return callbacks_->mass == nullptr || callbacks_->constant_mass;
}

void CCallbackSystem::Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const {
  CheckCallbackFlag(callbacks_->forces(t, x.data(), y.data(), f.data(), callbacks_->user_data),
                    "the forces function B + F (DLMSetForcesFn)", t);
}

void CCallbackSystem::Constraint(double t, ConstVectorRef x, VectorRef P) const {
  CheckCallbackFlag(callbacks_->constraint(t, x.data(), P.data(), callbacks_->user_data),
                    "the constraint function P (DLMSetConstraintFn)", t);
}

void CCallbackSystem::ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const {
  FillMatrix(C, [&](double* values) {
    CheckCallbackFlag(callbacks_->jacobian(t, x.data(), values, callbacks_->user_data),
                      "the Jacobian function C (DLMSetJacobianFn)", t);
  });
}

void CCallbackSystem::ConstraintTimeTerm(double t, ConstVectorRef x, VectorRef d) const {
  if (callbacks_->time_term == nullptr) {
    d.setZero();
    return;
  }
  CheckCallbackFlag(callbacks_->time_term(t, x.data(), d.data(), callbacks_->user_data),
                    "the constraint time term d (DLMSetConstraintTimeFn)", t);
}

void CCallbackSystem::AccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y,
                                       VectorRef a) const {
  CheckCallbackFlag(callbacks_->acceleration(t, x.data(), y.data(), a.data(),
                                             callbacks_->user_data),
                    "the acceleration term Ċy − ḋ (DLMSetAccelerationTermFn)", t);
}

void CCallbackSystem::Evaluate(double t, ConstVectorRef x, ConstVectorRef y,
                               const EvaluationOutputs& out) const {
  if (callbacks_->evaluate == nullptr) {
    MechanicalSystem::Evaluate(t, x, y, out);
    return;
  }
  const DLMEvaluation c_out{out.M, out.f, out.P, out.C, out.ld_C > 0 ? out.ld_C : nc_,
                            out.d, out.acc};
  CheckCallbackFlag(callbacks_->evaluate(t, x.data(), y.data(), &c_out, callbacks_->user_data),
                    "the one-pass evaluation (DLMSetEvaluateFn)", t);
}

}  // namespace internal
}  // namespace dlm

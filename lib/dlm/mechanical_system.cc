// SPDX-License-Identifier: BSD-3-Clause
// Defaults and checks shared by all mechanical models.
#include "dlm/mechanical_system.h"

#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

void MechanicalSystem::ConstraintTimeTerm(double, ConstVectorRef, VectorRef d) const {
  d.setZero();
}

void MechanicalSystem::Evaluate(double t, ConstVectorRef x, ConstVectorRef y,
                                const EvaluationOutputs& out) const {
  const int n = nq(), m = nc();
  using Strided = Eigen::Map<Matrix, 0, Eigen::OuterStride<>>;
  if (out.M) Mass(t, x, Eigen::Map<Matrix>(out.M, n, n));
  if (out.f) Forces(t, x, y, Eigen::Map<Vector>(out.f, n));
  if (m == 0) return;
  if (out.P) Constraint(t, x, Eigen::Map<Vector>(out.P, m));
  if (out.C) {
    ConstraintJacobian(t, x, Strided(out.C, m, n, Eigen::OuterStride<>(out.ld_C > 0 ? out.ld_C : m)));
  }
  if (out.d) ConstraintTimeTerm(t, x, Eigen::Map<Vector>(out.d, m));
  if (out.acc) AccelerationTerm(t, x, y, Eigen::Map<Vector>(out.acc, m));
}

// A model without velocity-level constraints (nv() == 0) is never asked for these.
void MechanicalSystem::VelocityConstraintMatrix(double, ConstVectorRef, MatrixRef) const {}
void MechanicalSystem::VelocityConstraintRhs(double, ConstVectorRef, VectorRef) const {}
void MechanicalSystem::VelocityAccelerationTerm(double, ConstVectorRef, ConstVectorRef,
                                                VectorRef) const {}

namespace {

[[noreturn]] void NotDeclared(const char* what) {
  throw Error(ReturnCode::kIllInput,
              std::string("the model does not declare ") + what +
                  "; use the dense path (MechanicalRhs, --linear-solver dense)");
}

}  // namespace

void MechanicalSystem::JacobianPattern(
    std::vector<std::pair<std::int64_t, std::int64_t>>*) const {
  NotDeclared("a sparse constraint Jacobian (JacobianPattern)");
}
void MechanicalSystem::JacobianValues(double, ConstVectorRef, double*) const {
  NotDeclared("a sparse constraint Jacobian (JacobianValues)");
}
void MechanicalSystem::EvaluateTangents(double, ConstVectorRef, ConstVectorRef,
                                        const TangentOutputs&) const {
  throw Error(ReturnCode::kIllInput,
              "the model does not declare its second-order terms (EvaluateTangents, "
              "HasTangents() is false); use difference quotients of Evaluate");
}
void MechanicalSystem::MassBlocks(double, ConstVectorRef, double*) const {
  NotDeclared("a block-diagonal mass matrix (MassBlocks)");
}
void MechanicalSystem::MassPattern(std::vector<std::pair<std::int64_t, std::int64_t>>*) const {
  NotDeclared("a sparse mass matrix (MassPattern)");
}
void MechanicalSystem::MassValues(double, ConstVectorRef, double*) const {
  NotDeclared("a sparse mass matrix (MassValues)");
}

namespace {

void CheckVectorImpl(ConstVectorRef v, int expected, const char* name, const char* what) {
  if (v.size() != expected) {
    std::ostringstream os;
    os << what << ": " << name << " has " << v.size() << " components, the model expects "
       << expected;
    throw Error(ReturnCode::kIllInput, os.str());
  }
  for (int i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      std::ostringstream os;
      os << what << ": " << name << "[" << i << "] is " << v[i] << "; every component must be "
         << "finite";
      throw Error(ReturnCode::kIllInput, os.str());
    }
  }
}

}  // namespace

void CheckState(const MechanicalSystem& system, ConstVectorRef x, ConstVectorRef y,
                const char* what) {
  CheckVectorImpl(x, system.nq(), "x", what);
  CheckVectorImpl(y, system.nq(), "y", what);
}

void VelocityResiduals(const MechanicalSystem& system, double t, ConstVectorRef x,
                       ConstVectorRef y, MatrixRef J, VectorRef d, VectorRef b, VectorRef V) {
  const int nc = system.nc(), nv = system.nv();
  if (nc > 0) system.ConstraintJacobian(t, x, J.topRows(nc));
  if (nv > 0) system.VelocityConstraintMatrix(t, x, J.bottomRows(nv));
  V.noalias() = J * y;
  if (nc > 0) {
    system.ConstraintTimeTerm(t, x, d);
    V.head(nc) -= d;
  }
  if (nv > 0) {
    system.VelocityConstraintRhs(t, x, b);
    V.tail(nv) -= b;
  }
}

void CheckState(int expected, ConstVectorRef v, const char* name, const char* what) {
  CheckVectorImpl(v, expected, name, what);
}

}  // namespace dlm

// SPDX-License-Identifier: BSD-3-Clause
// What the dense and sparse projections share (manifold_projection.h): the metric's names, the
// defaults of the optional members, and the choice between the two.
#include "baselines/manifold_projection.h"

#include "dlm/error.h"

namespace dlm {

const char* ToString(ProjectionMetric metric) {
  switch (metric) {
    case ProjectionMetric::kInverseMass:
      return "inverse-mass";
    case ProjectionMetric::kIdentity:
      return "identity";
    case ProjectionMetric::kErrorWeights:
      return "error-weights";
  }
  return "unknown";
}

void ManifoldProjection::ProjectError(double, const double*, const double*, double*, double*) {
  throw Error(
      ReturnCode::kIllInput,
      "the error projection is available on the dense projection only (" + Description() + ")");
}

void ManifoldProjection::SetErrorWeights(const double*) {}

std::unique_ptr<ManifoldProjection> MakeProjection(const MechanicalSystem& system,
                                                   ProjectionMetric metric,
                                                   const LinearSolverOptions& linear_solver) {
  const bool declared = system.HasSparseJacobian() && system.MassBlockSize() > 0;
  if (declared && metric != ProjectionMetric::kErrorWeights &&
      linear_solver.kind != LinearSolverKind::kDense) {
    return MakeSparseProjection(system, metric, linear_solver);
  }
  return MakeDenseProjection(system, metric);
}

}  // namespace dlm

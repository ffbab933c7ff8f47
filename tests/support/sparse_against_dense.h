// SPDX-License-Identifier: BSD-3-Clause
// Comparing the sparse path (SparseMechanicalRhs) with the dense one (MechanicalRhs) on the same
// equations: the models and states off their manifolds both comparisons use, and one evaluation
// of each from the same step start.
#ifndef DLM_TESTS_SUPPORT_SPARSE_AGAINST_DENSE_H_
#define DLM_TESTS_SUPPORT_SPARSE_AGAINST_DENSE_H_

#include <algorithm>
#include <vector>

#include "dlm/internal/mechanical_rhs.h"
#include "dlm/internal/sparse_mechanical_rhs.h"
#include "problems/double_pendulum.h"
#include "support/test_models.h"

namespace dlm {
namespace testing {

// The double pendulum (holonomic rows) and the tied knife edge (variable diagonal mass,
// rheonomic and velocity-level rows), each at a state off its manifold.
struct OffManifoldModels {
  struct Case {
    const MechanicalSystem* model;
    const Vector* state;
  };
  OffManifoldModels() : dp_state(8), ke_state(8) {
    dp_state << 0.9, -0.3, 1.4, -0.9, 0.2, 0.5, -0.4, 1.1;
    ke_state << 0.1, 0.2, 0.3, 0.05, 1.0, 0.5, 0.4, -0.2;
  }
  std::vector<Case> cases() const {
    return {{&double_pendulum, &dp_state}, {&knife_edge, &ke_state}};
  }

  DoublePendulum double_pendulum{1.0, 2.0, 1.0, 0.7, 9.81};
  TiedKnifeEdge knife_edge;
  Vector dp_state, ke_state;
};

// How far the sparse evaluation is from the dense one: max |Δ(ẋ, ẏ)| relative to
// max(1, max |(ẋ, ẏ)|), and max |Δλ|, max |Δμ| (0 without holonomic rows).
struct DenseSparseDifference {
  double dot, lambda, mu;
};

// Evaluates `dense` and `sparse` at `state`, t = 0.11, both from the step start 1.01 × state at
// t = 0.1 with h = 0.02 (so that the compensation terms are not zero), and compares them.
inline DenseSparseDifference EvaluateBoth(MechanicalRhs& dense, SparseMechanicalRhs& sparse,
                                          const Vector& state) {
  const int n = static_cast<int>(state.size());
  Vector dense_dot(n), sparse_dot(n);
  const Vector start = state * 1.01;
  dense.BeginStep(0.1, start.data(), 0.02);
  sparse.BeginStep(0.1, start.data(), 0.02);
  dense.Evaluate(0.11, state.data(), dense_dot.data());
  sparse.Evaluate(0.11, state.data(), sparse_dot.data());
  DenseSparseDifference d;
  d.dot = (dense_dot - sparse_dot).cwiseAbs().maxCoeff() /
          std::max(1.0, dense_dot.cwiseAbs().maxCoeff());
  d.lambda = (dense.lambda() - sparse.lambda()).cwiseAbs().maxCoeff();
  d.mu = dense.mu().size() > 0 ? (dense.mu() - sparse.mu()).cwiseAbs().maxCoeff() : 0.0;
  return d;
}

}  // namespace testing
}  // namespace dlm

#endif  // DLM_TESTS_SUPPORT_SPARSE_AGAINST_DENSE_H_

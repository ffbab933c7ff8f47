// SPDX-License-Identifier: BSD-3-Clause
// The sparse path against the dense one on the same equations: SparseMechanicalRhs with every
// back end must give the state derivative, λ and μ of MechanicalRhs (to round-off), for every
// formulation and weighting, with holonomic, rheonomic and velocity-level rows; one
// factorisation per evaluation when X = Y without velocity rows; no allocation.
#include "dlm/internal/sparse_mechanical_rhs.h"

#include <gtest/gtest.h>

#include <iostream>

#include "dlm/internal/mechanical_rhs.h"
#include "problems/double_pendulum.h"
#include "support/sparse_against_dense.h"
#include "support/test_models.h"

namespace dlm {
namespace {

class SparseAgainstDense : public ::testing::TestWithParam<LinearSolverKind> {};

TEST_P(SparseAgainstDense, SameDerivativeAndMultipliers) {
  const testing::OffManifoldModels models;  // the knife edge's variable mass stays diagonal
  for (const auto& c : models.cases()) {
    testing::DenseAsSparse sparse_model(*c.model);
    for (Formulation f : {Formulation::kDiscrete, Formulation::kClassical,
                          Formulation::kBaumgarte}) {
      for (Weighting w : {Weighting::kInverseMass, Weighting::kIdentity}) {
        MultiplierOptions o;
        o.formulation = f;
        o.x_weight = w;
        o.alpha = 2.0;
        o.beta = 3.0;
        o.linear_solver.kind = GetParam();
        MechanicalRhs dense(*c.model, o);
        SparseMechanicalRhs sparse(sparse_model, o);
        const auto [diff, dl, dm] = testing::EvaluateBoth(dense, sparse, *c.state);
        std::cout << ToString(GetParam()) << " (" << sparse.solver_name() << "), nv = "
                  << c.model->nv() << ", " << ToString(f) << ", X = " << ToString(w)
                  << ": |Δẋ,ẏ| " << diff << ", |Δλ| " << dl << ", |Δμ| " << dm << "\n";
        EXPECT_LT(diff, 1e-12);
        EXPECT_LT(dl, 1e-11);
        EXPECT_LT(dm, 1e-11);
        EXPECT_EQ(dense.step_start().P, sparse.step_start().P);
      }
    }
  }
}

TEST_P(SparseAgainstDense, OneFactorizationServesBothMultipliersWhenXEqualsY) {
  DoublePendulum double_pendulum(1.0, 2.0, 1.0, 0.7, 9.81);
  testing::DenseAsSparse model(double_pendulum);
  Vector s(8), s_dot(8);
  s << 0.9, -0.3, 1.4, -0.9, 0.2, 0.5, -0.4, 1.1;
  for (Weighting w : {Weighting::kInverseMass, Weighting::kIdentity}) {
    MultiplierOptions o;
    o.x_weight = w;
    o.linear_solver.kind = GetParam();
    SparseMechanicalRhs rhs(model, o);
    rhs.BeginStep(0.0, s.data(), 0.01);
    for (int i = 0; i < 6; ++i) rhs.Evaluate(0.0, s.data(), s_dot.data());
    const long expected = w == Weighting::kInverseMass ? 6 : 12;
    EXPECT_EQ(rhs.counters().factorizations, expected) << "X = " << ToString(w);
    EXPECT_EQ(rhs.solver_stats().analyses, 1);
  }
}

INSTANTIATE_TEST_SUITE_P(BackEnds, SparseAgainstDense,
                         ::testing::Values(LinearSolverKind::kDense, LinearSolverKind::kKlu,
                                           LinearSolverKind::kCholesky,
                                           LinearSolverKind::kBanded, LinearSolverKind::kAuto),
                         [](const ::testing::TestParamInfo<LinearSolverKind>& param_info) {
                           return std::string(ToString(param_info.param));
                         });

TEST(SparseMechanicalRhs, RefusesModelsWithoutStructure) {
  DoublePendulum dense_only(1.0, 1.0, 1.0, 1.0, 9.81);
  EXPECT_THROW(SparseMechanicalRhs(dense_only, MultiplierOptions()), Error);
}

}  // namespace
}  // namespace dlm

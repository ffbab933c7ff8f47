// SPDX-License-Identifier: BSD-3-Clause
// The index lists of SparseMechanicalRhs (J by rows and by columns, fixed with the pattern) for
// layouts the chain does not exercise: a Jacobian pattern given column by column (so that the
// row pass gathers J's values) and a mass of b×b blocks that are not diagonal (b = 2, unrolled,
// and b = 4, the general loop). Sparse and dense (MechanicalRhs) must agree to round-off for
// every formulation and weighting, with holonomic, rheonomic and velocity-level rows.
#include <gtest/gtest.h>

#include <iostream>

#include "support/sparse_against_dense.h"

namespace dlm {
namespace {

// `inner` with a block-diagonal mass M' of b×b blocks (M'_kk = M_kk + 0.5 on the diagonal, 0.3
// on the off-diagonals inside a block: SPD and not diagonal) and the dense Jacobian declared as a
// sparse pattern in column order.
class BlockedColumnOrder : public testing::DenseAsSparse {
 public:
  BlockedColumnOrder(const MechanicalSystem& inner, int b)
      : DenseAsSparse(inner, Order::kColumns), b_(b) {}
  void Mass(double t, ConstVectorRef x, MatrixRef M) const override {
    inner_.Mass(t, x, M);
    for (int i = 0; i < nq(); ++i) {
      for (int j = 0; j < nq(); ++j) {
        if (i / b_ == j / b_) M(i, j) += i == j ? 0.5 : 0.3;
      }
    }
  }
  int MassBlockSize() const override { return b_; }
  void MassBlocks(double t, ConstVectorRef x, double* blocks) const override {
    Mass(t, x, M_);
    for (int k = 0; k < nq() / b_; ++k) {
      for (int j = 0; j < b_; ++j) {
        for (int i = 0; i < b_; ++i) *blocks++ = M_(k * b_ + i, k * b_ + j);
      }
    }
  }

 private:
  const int b_;
};

TEST(SparseLayouts, ColumnOrderedPatternAndMassBlocksMatchDense) {
  const testing::OffManifoldModels models;
  for (const auto& c : models.cases()) {
    for (int b : {1, 2, 4}) {
      BlockedColumnOrder model(*c.model, b);
      for (Formulation f :
           {Formulation::kDiscrete, Formulation::kClassical, Formulation::kBaumgarte}) {
        for (Weighting x : {Weighting::kInverseMass, Weighting::kIdentity}) {
          for (Weighting y : {Weighting::kInverseMass, Weighting::kIdentity}) {
            MultiplierOptions o;
            o.formulation = f;
            o.x_weight = x;
            o.y_weight = y;
            o.alpha = 2.0;
            o.beta = 3.0;
            o.linear_solver.kind = LinearSolverKind::kKlu;
            MechanicalRhs dense(model, o);
            SparseMechanicalRhs sparse(model, o);
            const auto [diff, dl, dm] = testing::EvaluateBoth(dense, sparse, *c.state);
            std::cout << "nv = " << model.nv() << ", b = " << b << ", " << ToString(f)
                      << ", X = " << ToString(x) << ", Y = " << ToString(y) << ": |Δẋ,ẏ| "
                      << diff << ", |Δλ| " << dl << ", |Δμ| " << dm << "\n";
            EXPECT_LT(diff, 1e-12);
            EXPECT_LT(dl, 1e-11);
            EXPECT_LT(dm, 1e-11);
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace dlm

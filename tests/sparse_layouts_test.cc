// The index lists of SparseMechanicalRhs (J by rows and by columns, fixed with the pattern) for
// layouts the chain does not exercise: a Jacobian pattern given column by column (so that the
// row pass gathers J's values) and a mass of b×b blocks that are not diagonal (b = 2, unrolled,
// and b = 4, the general loop). Sparse and dense (MechanicalRhs) must agree to round-off for
// every formulation and weighting, with holonomic, rheonomic and velocity-level rows.
#include <gtest/gtest.h>

#include <iostream>

#include "dlm/mechanical_rhs.h"
#include "dlm/sparse_mechanical_rhs.h"
#include "problems/double_pendulum.h"
#include "support/test_models.h"

namespace dlm {
namespace {

// `inner` with a block-diagonal mass M' of b×b blocks (M'_kk = M_kk + 0.5 on the diagonal, 0.3
// on the off-diagonals inside a block: SPD and not diagonal) and the dense Jacobian declared as a
// sparse pattern in column order.
class BlockedColumnOrder : public MechanicalSystem {
 public:
  BlockedColumnOrder(const MechanicalSystem& inner, int b)
      : inner_(inner), b_(b), C_(inner.nc(), inner.nq()), A_(inner.nv(), inner.nq()),
        M_(inner.nq(), inner.nq()) {}
  int nq() const override { return inner_.nq(); }
  int nc() const override { return inner_.nc(); }
  int nv() const override { return inner_.nv(); }
  void Mass(double t, ConstVectorRef x, MatrixRef M) const override {
    inner_.Mass(t, x, M);
    for (int i = 0; i < nq(); ++i) {
      for (int j = 0; j < nq(); ++j) {
        if (i / b_ == j / b_) M(i, j) += i == j ? 0.5 : 0.3;
      }
    }
  }
  bool HasConstantMass() const override { return inner_.HasConstantMass(); }
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override {
    inner_.Forces(t, x, y, f);
  }
  void Constraint(double t, ConstVectorRef x, VectorRef P) const override {
    inner_.Constraint(t, x, P);
  }
  void ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const override {
    inner_.ConstraintJacobian(t, x, C);
  }
  void ConstraintTimeTerm(double t, ConstVectorRef x, VectorRef d) const override {
    inner_.ConstraintTimeTerm(t, x, d);
  }
  void AccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y, VectorRef a) const override {
    inner_.AccelerationTerm(t, x, y, a);
  }
  void VelocityConstraintMatrix(double t, ConstVectorRef x, MatrixRef A) const override {
    inner_.VelocityConstraintMatrix(t, x, A);
  }
  void VelocityConstraintRhs(double t, ConstVectorRef x, VectorRef b) const override {
    inner_.VelocityConstraintRhs(t, x, b);
  }
  void VelocityAccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y,
                                VectorRef a) const override {
    inner_.VelocityAccelerationTerm(t, x, y, a);
  }
  bool HasSparseJacobian() const override { return true; }
  void JacobianPattern(
      std::vector<std::pair<std::int64_t, std::int64_t>>* entries) const override {
    entries->clear();
    for (int c = 0; c < nq(); ++c) {
      for (int r = 0; r < nc() + nv(); ++r) entries->emplace_back(r, c);
    }
  }
  void JacobianValues(double t, ConstVectorRef x, double* values) const override {
    if (nc() > 0) inner_.ConstraintJacobian(t, x, C_);
    if (nv() > 0) inner_.VelocityConstraintMatrix(t, x, A_);
    for (int c = 0; c < nq(); ++c) {
      for (int r = 0; r < nc() + nv(); ++r) *values++ = r < nc() ? C_(r, c) : A_(r - nc(), c);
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
  const MechanicalSystem& inner_;
  const int b_;
  mutable Matrix C_, A_, M_;
};

TEST(SparseLayouts, ColumnOrderedPatternAndMassBlocksMatchDense) {
  DoublePendulum double_pendulum(1.0, 2.0, 1.0, 0.7, 9.81);
  testing::TiedKnifeEdge knife_edge;
  Vector dp_state(8), ke_state(8);
  dp_state << 0.9, -0.3, 1.4, -0.9, 0.2, 0.5, -0.4, 1.1;  // off the manifold
  ke_state << 0.1, 0.2, 0.3, 0.05, 1.0, 0.5, 0.4, -0.2;
  const struct {
    const MechanicalSystem* model;
    const Vector* state;
  } cases[] = {{&double_pendulum, &dp_state}, {&knife_edge, &ke_state}};
  for (const auto& c : cases) {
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
            Vector dense_dot(8), sparse_dot(8);
            const Vector start = *c.state * 1.01;
            dense.BeginStep(0.1, start.data(), 0.02);
            sparse.BeginStep(0.1, start.data(), 0.02);
            dense.Evaluate(0.11, c.state->data(), dense_dot.data());
            sparse.Evaluate(0.11, c.state->data(), sparse_dot.data());
            const double diff = (dense_dot - sparse_dot).cwiseAbs().maxCoeff() /
                                std::max(1.0, dense_dot.cwiseAbs().maxCoeff());
            const double dl = (dense.lambda() - sparse.lambda()).cwiseAbs().maxCoeff();
            const double dm = (dense.mu() - sparse.mu()).cwiseAbs().maxCoeff();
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

// SPDX-License-Identifier: BSD-3-Clause
// The fused tridiagonal sweeps (tridiagonal_sweeps.h) behind SparseMechanicalRhs with the banded
// back end: on chains (planar and 3D, several N, rows in their own order and shuffled) they give
// the state derivative, λ and μ of the generic banded path, of KLU and of the dense MechanicalRhs
// to round-off, for both formulations and every weighting they accept; they are not used where
// they do not apply (a net, X ≠ Y, Baumgarte, the opt-out) and a singular S is refused with the
// banded back end's diagnosis.
#include "dlm/internal/tridiagonal_sweeps.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <numeric>
#include <random>

#include "dlm/error.h"
#include "dlm/internal/mechanical_rhs.h"
#include "dlm/internal/sparse_mechanical_rhs.h"
#include "problems/chain.h"
#include "problems/chain3d.h"
#include "problems/net.h"

namespace dlm {
namespace {

// A model whose constraint rows are those of `base` in a shuffled order (row perm[i] of this
// model is row i of base): S is then tridiagonal only after reverse Cuthill–McKee.
class ShuffledRows : public MechanicalSystem {
 public:
  ShuffledRows(const MechanicalSystem& base, unsigned seed) : base_(base), perm_(base.nc()) {
    std::iota(perm_.begin(), perm_.end(), 0);
    std::shuffle(perm_.begin(), perm_.end(), std::mt19937(seed));
    scratch_ = Vector::Zero(base.nc());
  }
  int nq() const override { return base_.nq(); }
  int nc() const override { return base_.nc(); }
  void Mass(double t, ConstVectorRef x, MatrixRef M) const override { base_.Mass(t, x, M); }
  bool HasConstantMass() const override { return base_.HasConstantMass(); }
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override {
    base_.Forces(t, x, y, f);
  }
  void Constraint(double t, ConstVectorRef x, VectorRef P) const override {
    base_.Constraint(t, x, scratch_);
    Scatter(P);
  }
  void ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const override {
    Matrix base_C(base_.nc(), base_.nq());
    base_.ConstraintJacobian(t, x, base_C);
    for (int i = 0; i < base_.nc(); ++i) C.row(perm_[i]) = base_C.row(i);
  }
  void AccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y, VectorRef a) const override {
    base_.AccelerationTerm(t, x, y, scratch_);
    Scatter(a);
  }
  bool HasSparseJacobian() const override { return true; }
  void JacobianPattern(std::vector<std::pair<std::int64_t, std::int64_t>>* e) const override {
    base_.JacobianPattern(e);
    for (auto& [r, c] : *e) r = perm_[r];
  }
  void JacobianValues(double t, ConstVectorRef x, double* values) const override {
    base_.JacobianValues(t, x, values);
  }
  int MassBlockSize() const override { return base_.MassBlockSize(); }
  void MassBlocks(double t, ConstVectorRef x, double* blocks) const override {
    base_.MassBlocks(t, x, blocks);
  }

 private:
  void Scatter(VectorRef out) const {
    for (int i = 0; i < base_.nc(); ++i) out[perm_[i]] = scratch_[i];
  }
  const MechanicalSystem& base_;
  std::vector<int> perm_;
  mutable Vector scratch_;
};

struct Result {
  Vector dot, lambda, mu;
  std::string description;
};

// One evaluation of `rhs` (dense or sparse) at a state off the manifold, compensation terms from
// a perturbed step start.
template <typename Rhs>
Result Evaluate(Rhs& rhs, const Vector& state) {
  Result r;
  r.dot = Vector::Zero(state.size());
  const Vector start = state * 1.001;
  rhs.BeginStep(0.1, start.data(), 0.02);
  rhs.Evaluate(0.11, state.data(), r.dot.data());
  r.lambda = rhs.lambda();
  r.mu = rhs.mu();
  return r;
}

// The same through the sparse path, with the back end it chose.
Result EvaluateSparse(const MechanicalSystem& model, const MultiplierOptions& o,
                      const Vector& state) {
  SparseMechanicalRhs rhs(model, o);
  Result r = Evaluate(rhs, state);
  r.description = rhs.LinearSolverDescription();
  return r;
}

double Difference(const Result& a, const Result& b) {
  const double scale = std::max(1.0, a.dot.cwiseAbs().maxCoeff());
  const double lscale = std::max(1.0, a.lambda.cwiseAbs().maxCoeff());
  return std::max({(a.dot - b.dot).cwiseAbs().maxCoeff() / scale,
                   (a.lambda - b.lambda).cwiseAbs().maxCoeff() / lscale,
                   (a.mu - b.mu).cwiseAbs().maxCoeff() / lscale});
}

// A state near the straight start, perturbed: positions off the manifold, nonzero velocities.
Vector PerturbedState(const Vector& x0, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.05, 0.05), v(-1.0, 1.0);
  Vector s(2 * x0.size());
  for (Eigen::Index i = 0; i < x0.size(); ++i) {
    s[i] = x0[i] + u(rng);
    s[x0.size() + i] = v(rng);
  }
  return s;
}

bool Fused(const Result& r) {
  return r.description.find("fused tridiagonal sweeps") != std::string::npos;
}

// The weightings (X, Y) and formulations the sweeps accept: X = Y, or classical (X unused).
struct Variant {
  Formulation formulation;
  Weighting x, y;
};
constexpr Variant kAccepted[] = {
    {Formulation::kDiscrete, Weighting::kInverseMass, Weighting::kInverseMass},
    {Formulation::kDiscrete, Weighting::kIdentity, Weighting::kIdentity},
    {Formulation::kClassical, Weighting::kInverseMass, Weighting::kInverseMass},
    {Formulation::kClassical, Weighting::kIdentity, Weighting::kIdentity},
    {Formulation::kClassical, Weighting::kIdentity, Weighting::kInverseMass},
};

MultiplierOptions Options(const Variant& v, LinearSolverKind kind, bool fuse) {
  MultiplierOptions o;
  o.formulation = v.formulation;
  o.x_weight = v.x;
  o.y_weight = v.y;
  o.linear_solver.kind = kind;
  o.fuse_tridiagonal = fuse;
  return o;
}

// Compares the fused sweeps with the unfused banded path, KLU and (small N) the dense path.
void ExpectAgreement(const MechanicalSystem& model, const Vector& state, const char* name) {
  for (const Variant& v : kAccepted) {
    for (LinearSolverKind kind : {LinearSolverKind::kBanded, LinearSolverKind::kAuto}) {
      const Result fused = EvaluateSparse(model, Options(v, kind, true), state);
      const Result banded = EvaluateSparse(model, Options(v, LinearSolverKind::kBanded, false),
                                           state);
      const Result klu = EvaluateSparse(model, Options(v, LinearSolverKind::kKlu, true), state);
      // auto picks dense for the smallest S; whenever it picks banded, the sweeps apply.
      const bool banded_chosen = fused.description.rfind("banded", 0) == 0;
      EXPECT_TRUE(kind == LinearSolverKind::kAuto || banded_chosen) << fused.description;
      EXPECT_EQ(Fused(fused), banded_chosen) << fused.description;
      EXPECT_FALSE(Fused(banded)) << banded.description;
      double dense_difference = 0.0;
      if (model.nq() <= 200) {
        MechanicalRhs dense(model, Options(v, LinearSolverKind::kDense, true));
        dense_difference = Difference(Evaluate(dense, state), fused);
      }
      const double db = Difference(banded, fused), dk = Difference(klu, fused);
      std::cout << name << ", " << ToString(v.formulation) << ", X = " << ToString(v.x)
                << ", Y = " << ToString(v.y) << ", " << ToString(kind)
                << ": relative difference to banded " << db << ", klu " << dk << ", dense "
                << dense_difference << "\n";
      EXPECT_LT(db, 1e-11);
      EXPECT_LT(dk, 1e-11);
      EXPECT_LT(dense_difference, 1e-11);
    }
  }
}

TEST(TridiagonalSweeps, AgreeWithTheGenericPathsOnChains) {
  for (int links : {1, 2, 7, 60, 3000}) {
    Chain chain(links, 2.5, 0.8, 9.81);  // m ≠ 1: M⁻¹ and I differ
    const Vector state = PerturbedState(chain.StraightStart(0.6), 3 + links);
    ExpectAgreement(chain, state, ("chain N = " + std::to_string(links)).c_str());
  }
  Chain3d chain3d(40, 1.7, 0.5, 9.81);
  ExpectAgreement(chain3d, PerturbedState(chain3d.StraightStart(0.6), 5), "chain3d N = 40");
}

TEST(TridiagonalSweeps, AgreeWithTheGenericPathsOnShuffledRows) {
  Chain chain(50, 2.5, 0.8, 9.81);
  ShuffledRows shuffled(chain, 17);
  const Vector state = PerturbedState(chain.StraightStart(0.6), 9);
  ExpectAgreement(shuffled, state, "shuffled chain N = 50");
  // And the same numbers as the chain in its own order, rows permuted.
  MultiplierOptions o = Options(kAccepted[0], LinearSolverKind::kBanded, true);
  const Result own = EvaluateSparse(chain, o, state);
  const Result perm = EvaluateSparse(shuffled, o, state);
  EXPECT_LT((own.dot - perm.dot).cwiseAbs().maxCoeff(), 1e-11);
}

TEST(TridiagonalSweeps, NotUsedWhereTheyDoNotApply) {
  Net net(4, 1.0, 1.0, 9.81);
  Vector net_state = Vector::Zero(2 * net.nq());
  net_state.head(net.nq()) = net.FlatStart();
  const Result on_net =
      EvaluateSparse(net, Options(kAccepted[0], LinearSolverKind::kBanded, true), net_state);
  std::cout << "net: " << on_net.description << "\n";
  EXPECT_FALSE(Fused(on_net));
  EXPECT_NE(on_net.description.find("not a path"), std::string::npos) << on_net.description;
  Chain chain(20, 2.5, 0.8, 9.81);
  const Vector state = PerturbedState(chain.StraightStart(0.6), 4);
  // X ≠ Y in the discrete formulation needs two matrices; Baumgarte; the opt-out; KLU.
  MultiplierOptions o = Options(kAccepted[0], LinearSolverKind::kBanded, true);
  o.x_weight = Weighting::kIdentity;
  EXPECT_FALSE(Fused(EvaluateSparse(chain, o, state)));
  o = Options(kAccepted[0], LinearSolverKind::kBanded, true);
  o.formulation = Formulation::kBaumgarte;
  EXPECT_FALSE(Fused(EvaluateSparse(chain, o, state)));
  EXPECT_FALSE(Fused(EvaluateSparse(chain, Options(kAccepted[0], LinearSolverKind::kBanded,
                                                   false), state)));
  EXPECT_FALSE(Fused(EvaluateSparse(chain, Options(kAccepted[0], LinearSolverKind::kKlu, true),
                                    state)));
}

TEST(TridiagonalSweeps, RefuseASingularS) {
  // Mass 3 sits on mass 2: link 3 has length zero, its row of C vanishes and S is singular.
  for (Formulation f : {Formulation::kDiscrete, Formulation::kClassical}) {
    Chain chain(6, 1.0, 1.0, 9.81);
    Vector state = Vector::Zero(2 * chain.nq());
    state.head(chain.nq()) = chain.StraightStart(0.6);
    state[4] = state[2];
    state[5] = state[3];
    MultiplierOptions o = Options(kAccepted[0], LinearSolverKind::kBanded, true);
    o.formulation = f;
    SparseMechanicalRhs rhs(chain, o);
    ASSERT_NE(rhs.LinearSolverDescription().find("fused"), std::string::npos);
    Vector dot = Vector::Constant(state.size(), 7.0);
    rhs.BeginStep(0.0, state.data(), 0.01);
    try {
      rhs.Evaluate(0.0, state.data(), dot.data());
      ADD_FAILURE() << "a singular S was accepted";
    } catch (const Error& e) {
      std::cout << ToString(f) << ": " << e.what() << "\n";
      EXPECT_EQ(e.code(), ReturnCode::kSingularMatrix);
      const std::string message = e.what();
      EXPECT_NE(message.find("numerical rank 5 of 6"), std::string::npos) << message;
    }
    EXPECT_EQ(dot, Vector::Constant(state.size(), 7.0)) << "nothing is written on refusal";
  }
}

TEST(TridiagonalSweeps, ReportANonFiniteDerivative) {
  // A velocity of 1e200 makes Ċ y = 2 |Δy|² overflow: the derivative is not finite, and the
  // fused path says so as the generic one does.
  Chain chain(8, 1.0, 1.0, 9.81);
  Vector state = Vector::Zero(2 * chain.nq());
  state.head(chain.nq()) = chain.StraightStart(0.6);
  state[chain.nq() + 6] = 1e200;
  for (bool fuse : {true, false}) {
    MultiplierOptions o = Options(kAccepted[0], LinearSolverKind::kBanded, fuse);
    SparseMechanicalRhs rhs(chain, o);
    EXPECT_EQ(Fused(Result{Vector(), Vector(), Vector(), rhs.LinearSolverDescription()}), fuse);
    Vector dot(state.size());
    rhs.BeginStep(0.0, state.data(), 0.01);
    try {
      rhs.Evaluate(0.0, state.data(), dot.data());
      ADD_FAILURE() << "a non-finite derivative was accepted";
    } catch (const Error& e) {
      std::cout << (fuse ? "fused: " : "generic: ") << e.what() << "\n";
      EXPECT_EQ(e.code(), ReturnCode::kNonFinite);
    }
  }
}

}  // namespace
}  // namespace dlm

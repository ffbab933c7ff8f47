// SPDX-License-Identifier: BSD-3-Clause
// The one-pass evaluation and the small dense kernels against the generic paths they replace
// (docs/notes/small_systems.md): on every mechanical problem of the registry, MechanicalSystem::Evaluate equals the
// per-quantity members, and MechanicalRhs through the one pass equals MechanicalRhs through
// the per-quantity members, to round-off; the compile-time-sized kernels equal the run-time-sized
// one to round-off, for every weighting.
#include <gtest/gtest.h>

#include <iostream>
#include <memory>

#include "dlm/internal/dense_multiplier_kernel.h"
#include "dlm/internal/mechanical_rhs.h"
#include "problems/double_pendulum.h"
#include "problems/pendulum.h"
#include "problems/problem_registry.h"
#include "support/test_models.h"

namespace dlm {
namespace {

// Relative round-off level for comparisons of two evaluation orders of the same formulas.
constexpr double kRoundOff = 1e-12;

// ‖a − b‖∞ / max(1, ‖b‖∞).
double RelativeDifference(const Eigen::Ref<const Matrix>& a, const Eigen::Ref<const Matrix>& b) {
  if (a.size() == 0) return 0.0;
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

// A state near the problem's start, off its constraint manifold and with nonzero velocities.
Vector PerturbedState(const ProblemInstance& p) {
  const int n = static_cast<int>(p.x0.size());
  Vector state(2 * n);
  for (int i = 0; i < n; ++i) {
    state[i] = p.x0[i] + 1e-3 * std::sin(1.0 + i);
    state[n + i] = p.y0[i] + 0.3 * std::cos(2.0 + i);
  }
  return state;
}

// The registry's mechanical problems small enough for the dense path.
std::vector<std::string> SmallMechanicalProblems() {
  std::vector<std::string> names;
  for (const ProblemSpec& spec : Problems()) {
    const ProblemInstance p = MakeProblem(spec, {});
    if (p.is_mechanical() && p.mechanical->nq() <= 64) names.push_back(spec.name);
  }
  return names;
}

TEST(OnePassEvaluation, EqualsPerQuantityMembersOnEveryProblem) {
  for (const std::string& name : SmallMechanicalProblems()) {
    const ProblemInstance p = MakeProblem(FindProblem(name), {});
    const MechanicalSystem& s = *p.mechanical;
    const int n = s.nq(), m = s.nc();
    const Vector state = PerturbedState(p);
    const Vector x = state.head(n), y = state.tail(n);
    const double t = 0.37;
    Matrix M1(n, n), M2(n, n), C1(m, n), C2(m, n);
    Vector f1(n), f2(n), P1(m), P2(m), d1(m), d2(m), a1(m), a2(m);
    s.Mass(t, x, M1);
    s.Forces(t, x, y, f1);
    s.Constraint(t, x, P1);
    s.ConstraintJacobian(t, x, C1);
    s.ConstraintTimeTerm(t, x, d1);
    s.AccelerationTerm(t, x, y, a1);
    EvaluationOutputs out;
    out.M = M2.data(), out.f = f2.data(), out.P = P2.data(), out.C = C2.data();
    out.d = d2.data(), out.acc = a2.data();
    s.Evaluate(t, x, y, out);
    const double worst = std::max({RelativeDifference(M2, M1), RelativeDifference(f2, f1),
                                   RelativeDifference(P2, P1), RelativeDifference(C2, C1),
                                   RelativeDifference(d2, d1), RelativeDifference(a2, a1)});
    std::cout << name << ": one pass against per-quantity, largest relative difference " << worst
              << "\n";
    EXPECT_LT(worst, kRoundOff) << name;
  }
}

TEST(OnePassEvaluation, RhsEqualsPerQuantityRhsOnEveryProblem) {
  for (const std::string& name : SmallMechanicalProblems()) {
    const ProblemInstance p = MakeProblem(FindProblem(name), {});
    const testing::ForwardingSystem generic(*p.mechanical);  // per-quantity members only
    for (Formulation f : {Formulation::kDiscrete, Formulation::kClassical}) {
      MultiplierOptions options;
      options.formulation = f;
      // The redundant problems (redundant-four-bar: nc > nq) need the least-squares
      // multipliers; on a full-rank problem the option changes nothing.
      options.rank_deficient = RankDeficient::kLeastSquares;
      MechanicalRhs one_pass(*p.mechanical, options), per_quantity(generic, options);
      const Vector start = PerturbedState(p);
      Vector stage = start;
      stage.head(start.size() / 2).array() += 2e-4;
      Vector dot1(start.size()), dot2(start.size());
      for (MechanicalRhs* rhs : {&one_pass, &per_quantity}) rhs->BeginStep(0.1, start.data(), 1e-3);
      one_pass.Evaluate(0.1005, stage.data(), dot1.data());
      per_quantity.Evaluate(0.1005, stage.data(), dot2.data());
      const double diff = RelativeDifference(dot1, dot2);
      std::cout << name << " " << ToString(f) << ": state_dot relative difference " << diff
                << " (kernel " << (one_pass.fixed_size_kernel() ? "fixed" : "dynamic") << ")\n";
      EXPECT_LT(diff, kRoundOff) << name;
      EXPECT_LT(RelativeDifference(one_pass.lambda(), per_quantity.lambda()), kRoundOff) << name;
    }
  }
}

// `Model` with its constraint Jacobian doubled by an override: a derived class.
template <class Model>
class DoubledJacobian : public Model {
 public:
  using Model::Model;
  void ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const override {
    Model::ConstraintJacobian(t, x, C);
    C *= 2.0;
  }
};

// A one pass serves its own class: a derived class's override counts in Evaluate (it gets the
// per-quantity default), for an automatic-differentiation model and for the pendulum's own pass.
template <class Derived>
void ExpectOverrideCounts(const Derived& model, const char* name) {
  const int n = model.nq(), m = model.nc();
  Vector x = Vector::Constant(n, 0.3), y = Vector::Constant(n, 0.2);
  Matrix C_member(m, n), C_pass(m, n);
  model.ConstraintJacobian(0.1, x, C_member);
  EvaluationOutputs out;
  out.C = C_pass.data();
  model.Evaluate(0.1, x, y, out);
  std::cout << name << ": derived override in Evaluate, difference "
            << RelativeDifference(C_pass, C_member) << "\n";
  EXPECT_LT(RelativeDifference(C_pass, C_member), kRoundOff) << name;
}

TEST(OnePassEvaluation, DerivedClassOverridesCount) {
  ExpectOverrideCounts(DoubledJacobian<Pendulum>(1.0, 1.0, 9.8), "pendulum");
  ExpectOverrideCounts(DoubledJacobian<DoublePendulum>(1.0, 1.0, 1.0, 1.0, 9.8),
                       "double pendulum (automatic differentiation)");
}

// Random SPD M and a full-rank J of the kernel's sizes; every weighting, with and without μ.
TEST(DenseMultiplierKernel, FixedSizesEqualRunTimeSizes) {
  const int sizes[][2] = {{2, 1}, {4, 2}, {7, 6}};
  int fixed_seen = 0;
  for (const auto& nk : sizes) {
    const int n = nk[0], k = nk[1];
    std::srand(7);
    Matrix A = Matrix::Random(n, n);
    const Matrix M = A * A.transpose() + n * Matrix::Identity(n, n);
    const Matrix J = Matrix::Random(k, n);
    const Matrix user = Matrix::Identity(n, n) * 2.0 + Matrix::Constant(n, n, 0.1);
    const Vector f = Vector::Random(n), y = Vector::Random(n);
    for (Weighting w : {Weighting::kInverseMass, Weighting::kIdentity, Weighting::kUser}) {
      for (bool shared : {true, false}) {
        Vector out[2];
        for (int fixed = 0; fixed < 2; ++fixed) {
          auto kernel = MakeDenseMultiplierKernel(n, k, k, shared, fixed == 1);
          if (fixed == 1) fixed_seen += kernel->fixed_size();
          ASSERT_TRUE(kernel->FactorizeMass(M.data()));
          Vector g = f;
          kernel->SolveMass(g.data());
          ASSERT_TRUE(kernel->FactorizeVelocitySystem(J.data(), w, user.data()));
          if (!shared) {
            ASSERT_TRUE(kernel->FactorizePositionSystem(J.data(), w, user.data()));
          }
          Vector lambda(k), mu(k), x_dot = y, y_dot = g;
          const Vector zero = Vector::Zero(k);  // no acc, d, P_n, V_n: ρ_λ = J g, ρ_μ = C y
          kernel->RightHandSides(J.data(), g.data(), y.data(), zero.data(), zero.data(),
                                 zero.data(), zero.data(), 0.0, lambda.data(), mu.data());
          kernel->Solve(mu.data(), lambda.data(), x_dot.data(), y_dot.data());
          out[fixed] = Vector(2 * n + 2 * k);
          out[fixed] << x_dot, y_dot, lambda, mu;
        }
        const double diff = RelativeDifference(out[1], out[0]);
        std::cout << n << "x" << k << " " << ToString(w) << (shared ? " shared" : " separate")
                  << ": fixed against dynamic " << diff << "\n";
        EXPECT_LT(diff, kRoundOff);
      }
    }
  }
  EXPECT_EQ(fixed_seen, 3 * 3 * 2);  // every listed size is instantiated at compile time
}

// A pendulum (x1, y1) beside a free particle (x2, y2) under gravity, its constraint stated
// once or `twice` (redundant: J M⁻¹ Jᵀ is 2×2 of rank 1). Twice, nq = 4, nc = 2 is one of the
// kernel's compile-time sizes; once, (4, 1) is run-time sized.
class PendulumBesideParticle : public MechanicalSystem {
 public:
  explicit PendulumBesideParticle(bool twice) : twice_(twice) {}
  int nq() const override { return 4; }
  int nc() const override { return twice_ ? 2 : 1; }
  void Mass(double, ConstVectorRef, MatrixRef M) const override { M.setIdentity(); }
  bool HasConstantMass() const override { return true; }
  void Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const override {
    f << 0.0, -9.8, 0.0, -9.8;
  }
  void Constraint(double, ConstVectorRef x, VectorRef P) const override {
    P.setConstant(x.head(2).squaredNorm() - 1.0);
  }
  void ConstraintJacobian(double, ConstVectorRef x, MatrixRef C) const override {
    C.setZero();
    for (int i = 0; i < C.rows(); ++i) C.row(i).head(2) = 2.0 * x.head(2).transpose();
  }
  void AccelerationTerm(double, ConstVectorRef, ConstVectorRef y, VectorRef a) const override {
    a.setConstant(2.0 * y.head(2).squaredNorm());
  }

 private:
  bool twice_;
};

// Rank loss through a compile-time-sized kernel: with least squares the redundant set gives the
// independent subset's state_dot to round-off and splits its multiplier equally (minimum
// norm), for X = Y (one shared factorisation) and X ≠ Y (C X Cᵀ refused on its own), in the
// discrete and classical formulations.
TEST(DenseMultiplierKernel, RankLossAtFixedSizesMovesAsTheIndependentSubset) {
  const PendulumBesideParticle redundant(true), subset(false);
  Vector start(8), stage(8);
  start << 0.6, -0.8, 0.3, 0.1, 0.8, 0.7, -0.2, 0.5;  // C y ≠ 0: V_n enters λ
  stage = start;
  stage.head(4).array() += 2e-4;
  for (Formulation f : {Formulation::kDiscrete, Formulation::kClassical}) {
    for (Weighting x_weight : {Weighting::kInverseMass, Weighting::kIdentity}) {
      MultiplierOptions options;
      options.formulation = f;
      options.x_weight = x_weight;
      options.rank_deficient = RankDeficient::kLeastSquares;
      MechanicalRhs twice(redundant, options), once(subset, options);
      EXPECT_TRUE(twice.fixed_size_kernel());
      EXPECT_FALSE(once.fixed_size_kernel());
      Vector dot_twice(8), dot_once(8);
      for (MechanicalRhs* rhs : {&twice, &once}) rhs->BeginStep(0.1, start.data(), 1e-3);
      twice.Evaluate(0.1005, stage.data(), dot_twice.data());
      once.Evaluate(0.1005, stage.data(), dot_once.data());
      const double diff = RelativeDifference(dot_twice, dot_once);
      std::cout << ToString(f) << " X " << ToString(x_weight)
                << ": redundant (fixed kernel) against subset, state_dot " << diff << ", rank "
                << twice.counters().min_rank << "\n";
      EXPECT_LT(diff, kRoundOff);
      EXPECT_NEAR(twice.lambda()[0], twice.lambda()[1], kRoundOff * std::abs(once.lambda()[0]));
      EXPECT_NEAR(twice.lambda()[0] + twice.lambda()[1], once.lambda()[0],
                  kRoundOff * std::abs(once.lambda()[0]));
      if (f == Formulation::kDiscrete) {
        EXPECT_NEAR(twice.mu()[0] + twice.mu()[1], once.mu()[0], kRoundOff);
      }
      EXPECT_EQ(twice.counters().min_rank, 1);
      EXPECT_EQ(once.counters().rank_deficient_evals, 0);
    }
  }
}

}  // namespace
}  // namespace dlm

// The one-pass evaluation and the small dense kernels against the generic paths they replace
// (issue 15): on every mechanical problem of the registry, MechanicalSystem::Evaluate equals the
// per-quantity members, and MechanicalRhs through the one pass equals MechanicalRhs through
// the per-quantity members, to round-off; the compile-time-sized kernels equal the run-time-sized
// one to round-off, for every weighting.
#include <gtest/gtest.h>

#include <iostream>
#include <memory>

#include "dlm/dense_multiplier_kernel.h"
#include "dlm/mechanical_rhs.h"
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
    const testing::PerQuantity generic(*p.mechanical);
    for (Formulation f : {Formulation::kDiscrete, Formulation::kClassical}) {
      MultiplierOptions options;
      options.formulation = f;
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
          kernel->Products(J.data(), g.data(), y.data(), lambda.data(), mu.data());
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

}  // namespace
}  // namespace dlm

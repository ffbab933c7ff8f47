// SPDX-License-Identifier: BSD-3-Clause
// Tests of MechanicalRhs against the formulas of docs/method.md §3: multiplier signs, the frozen
// compensation terms, the factorisation counts, and the errors for singular C M⁻¹ Cᵀ.
#include "dlm/internal/mechanical_rhs.h"

#include <gtest/gtest.h>

#include <iostream>

#include "dlm/error.h"
#include "problems/pendulum.h"
#include "support/test_models.h"

namespace dlm {
namespace {

Vector State(double x1, double x2, double y1, double y2) {
  Vector s(4);
  s << x1, x2, y1, y2;
  return s;
}

TEST(MultiplierOptions, DefaultsAreValid) {
  std::string why;
  EXPECT_TRUE(MultiplierOptions().IsValid(&why)) << why;
}

// docs/method.md §3: for the pendulum hanging at rest at the bottom, λ = −m g/(2l), in both
// formulations, and the constraint force Cᵀλ holds the mass up (ẏ = 0).
TEST(MechanicalRhs, PendulumAtRestHasLambdaMinusMgOver2l) {
  const double m = 2.0, l = 1.5, g = 9.8;
  Pendulum pendulum(m, l, g);
  for (Formulation f : {Formulation::kDiscrete, Formulation::kClassical}) {
    MultiplierOptions options;
    options.formulation = f;
    MechanicalRhs rhs(pendulum, options);
    const Vector s = State(0.0, -l, 0.0, 0.0);
    Vector s_dot(4);
    rhs.BeginStep(0.0, s.data(), 0.01);
    rhs.Evaluate(0.0, s.data(), s_dot.data());
    std::cout << ToString(f) << ": lambda = " << rhs.lambda()[0] << ", expected "
              << -m * g / (2 * l) << "\n";
    EXPECT_NEAR(rhs.lambda()[0], -m * g / (2 * l), 1e-13);
    EXPECT_NEAR(rhs.mu()[0], 0.0, 1e-15);
    EXPECT_LT(s_dot.cwiseAbs().maxCoeff(), 1e-13);
  }
}

// The discrete multiplier makes every stage see dP/dt = −P_n/h and dV/dt = −V_n/h with P_n, V_n
// from the STEP START, not from the stage state: C ẋ − d = −P_n/h and C ẏ + (Ċy − ḋ) = −V_n/h.
TEST(MechanicalRhs, DiscreteMultiplierUsesFrozenStepStartTerms) {
  Pendulum pendulum(1.0, 1.0, 9.8);
  const double h = 0.02;
  const Vector start = State(1.3, 0.2, 0.4, -0.7);   // off the circle, V ≠ 0
  const Vector stage = State(0.9, -0.5, 1.1, 0.3);   // another point, also off the circle
  for (Weighting w : {Weighting::kInverseMass, Weighting::kIdentity}) {
    MultiplierOptions options;
    options.x_weight = w;
    MechanicalRhs rhs(pendulum, options);
    rhs.BeginStep(0.0, start.data(), h);
    const double P_n = rhs.step_start().P[0], V_n = rhs.step_start().V[0];
    EXPECT_NEAR(P_n, 1.3 * 1.3 + 0.2 * 0.2 - 1.0, 1e-15);
    EXPECT_NEAR(V_n, 2.0 * (1.3 * 0.4 + 0.2 * -0.7), 1e-15);
    Vector s_dot(4);
    rhs.Evaluate(0.3, stage.data(), s_dot.data());
    const Eigen::RowVector2d C(2 * stage[0], 2 * stage[1]);
    const double acc = 2.0 * stage.tail(2).squaredNorm();
    const double P_rate = C * s_dot.head(2);
    const double V_rate = C * s_dot.tail(2) + acc;
    std::cout << ToString(w) << ": C xdot = " << P_rate << " (expected " << -P_n / h
              << "), C ydot + acc = " << V_rate << " (expected " << -V_n / h << ")\n";
    EXPECT_NEAR(P_rate, -P_n / h, 1e-12 * std::abs(P_n / h));
    EXPECT_NEAR(V_rate, -V_n / h, 1e-12 * std::abs(V_n / h));
  }
}

// The classical multiplier: μ = 0, ẋ = y and P̈ = C ẏ + (Ċy − ḋ) = 0 whatever P and V are.
TEST(MechanicalRhs, ClassicalMultiplierSetsSecondDerivativeToZero) {
  Pendulum pendulum(1.0, 1.0, 9.8);
  MultiplierOptions options;
  options.formulation = Formulation::kClassical;
  MechanicalRhs rhs(pendulum, options);
  const Vector s = State(1.3, 0.2, 0.4, -0.7);
  Vector s_dot(4);
  rhs.BeginStep(0.0, s.data(), 0.01);
  rhs.Evaluate(0.0, s.data(), s_dot.data());
  EXPECT_EQ(rhs.mu()[0], 0.0);
  EXPECT_EQ(s_dot[0], s[2]);
  EXPECT_EQ(s_dot[1], s[3]);
  const double V_rate = 2 * s[0] * s_dot[2] + 2 * s[1] * s_dot[3] + 2 * s.tail(2).squaredNorm();
  EXPECT_NEAR(V_rate, 0.0, 1e-13);
}

// One factorisation of C M⁻¹ Cᵀ serves μ and λ when X = M⁻¹; X = I needs a second one (C Cᵀ);
// a configuration-dependent mass adds the factorisation of M.
TEST(MechanicalRhs, CountsFactorizationsPerEvaluation) {
  Pendulum constant_mass(1.0, 1.0, 9.8);
  testing::PendulumWithVariableMass variable_mass(1.0, 1.0, 9.8);
  struct Case {
    const MechanicalSystem* system;
    Formulation formulation;
    Weighting weighting;
    long expected_per_eval;
  };
  const Case cases[] = {
      {&constant_mass, Formulation::kDiscrete, Weighting::kInverseMass, 1},
      {&constant_mass, Formulation::kDiscrete, Weighting::kIdentity, 2},
      {&constant_mass, Formulation::kClassical, Weighting::kInverseMass, 1},
      {&variable_mass, Formulation::kDiscrete, Weighting::kInverseMass, 2},
      {&variable_mass, Formulation::kDiscrete, Weighting::kIdentity, 3},
  };
  const Vector s = State(0.6, -0.8, 0.8, 0.6);
  Vector s_dot(4);
  for (const Case& c : cases) {
    MultiplierOptions options;
    options.formulation = c.formulation;
    options.x_weight = c.weighting;
    MechanicalRhs rhs(*c.system, options);
    rhs.BeginStep(0.0, s.data(), 0.01);
    for (int i = 0; i < 7; ++i) rhs.Evaluate(0.0, s.data(), s_dot.data());
    rhs.EvaluateForOutput(0.0, s.data());  // diagnostic: not counted
    EXPECT_EQ(rhs.counters().rhs_evals, 7);
    EXPECT_EQ(rhs.counters().factorizations, 7 * c.expected_per_eval)
        << ToString(c.formulation) << ", X = " << ToString(c.weighting);
  }
}

// Both weightings give the same λ (it does not depend on X), and the same motion for a
// consistent state (μ = 0 there).
TEST(MechanicalRhs, WeightingsAgreeOnConsistentState) {
  Pendulum pendulum(1.0, 1.0, 9.8);
  const Vector s = State(0.6, -0.8, 0.8, 0.6);
  Vector dot_inverse(4), dot_identity(4);
  MultiplierOptions options;
  MechanicalRhs inverse(pendulum, options);
  options.x_weight = Weighting::kIdentity;
  MechanicalRhs identity(pendulum, options);
  inverse.BeginStep(0.0, s.data(), 0.01);
  identity.BeginStep(0.0, s.data(), 0.01);
  inverse.Evaluate(0.0, s.data(), dot_inverse.data());
  identity.Evaluate(0.0, s.data(), dot_identity.data());
  EXPECT_NEAR(inverse.lambda()[0], identity.lambda()[0], 1e-14);
  EXPECT_LT((dot_inverse - dot_identity).cwiseAbs().maxCoeff(), 1e-14);
}

void ExpectSingular(const MechanicalSystem& system, const Vector& s, const char* rank_text) {
  MechanicalRhs rhs(system, MultiplierOptions());
  Vector s_dot(s.size());
  rhs.BeginStep(0.5, s.data(), 0.01);
  try {
    rhs.Evaluate(0.5, s.data(), s_dot.data());
    ADD_FAILURE() << "expected Error(kSingularMatrix)";
  } catch (const Error& e) {
    std::cout << "message: " << e.what() << "\n";
    EXPECT_EQ(e.code(), ReturnCode::kSingularMatrix);
    EXPECT_NE(std::string(e.what()).find("t = 0.5"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find(rank_text), std::string::npos);
  }
}

TEST(MechanicalRhs, ZeroLengthPendulumIsReportedSingular) {
  Pendulum pendulum(1.0, 1.0, 9.8);
  ExpectSingular(pendulum, State(0.0, 0.0, 0.0, 0.0), "rank 0 of 1");
}

TEST(MechanicalRhs, RedundantConstraintsAreReportedWithTheirRank) {
  testing::RedundantPendulum redundant;
  ExpectSingular(redundant, State(0.6, -0.8, 0.0, 0.0), "rank 1 of 2");
}

TEST(MechanicalRhs, RejectsNonPositiveStepSize) {
  Pendulum pendulum(1.0, 1.0, 9.8);
  MechanicalRhs rhs(pendulum, MultiplierOptions());
  const Vector s = State(1.0, 0.0, 0.0, 0.0);
  EXPECT_THROW(rhs.BeginStep(0.0, s.data(), 0.0), Error);
  EXPECT_THROW(rhs.BeginStep(0.0, s.data(), -0.1), Error);
}

}  // namespace
}  // namespace dlm

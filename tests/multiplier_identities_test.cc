// SPDX-License-Identifier: BSD-3-Clause
// The defining identities of every formulation, checked at states OFF the constraint manifold
// (docs/method.md §3, §7.8), for every weighting and for both problem classes:
//   discrete:  Ṗ = C ẋ − d = −P_n/h   and   V̇ = J ẏ + (J̇y − ḃ, Ċy − ḋ) = −V_n/h
//              with P_n, V_n from the step start (not the stage state), whatever X, Y, Z are;
//   classical: ẋ = y and V̇ = 0;     Baumgarte: V̇ + 2α V + β² P = 0.
// Also the factorisation counts: one per evaluation when X = Y, two otherwise.
#include <gtest/gtest.h>

#include <iostream>

#include "dlm/internal/first_order_rhs.h"
#include "dlm/internal/mechanical_rhs.h"
#include "problems/pendulum.h"
#include "support/test_models.h"

namespace dlm {

// Names a weighting in test listings (instead of a byte dump).
void PrintTo(Weighting w, std::ostream* os) { *os << ToString(w); }

namespace {

// A fixed SPD matrix as a user-supplied weight.
void UserWeight(double, ConstVectorRef x, MatrixRef W) {
  const int n = static_cast<int>(x.size());
  W.setIdentity();
  W *= 2.0;
  for (int i = 0; i + 1 < n; ++i) W(i, i + 1) = W(i + 1, i) = 0.5;
}

// Ṗ and V̇ that a state derivative implies at (t, state): (C ẋ − d, J ẏ + acc).
struct Rates {
  Vector P_rate, V_rate, V, P;
};

Rates MechanicalRates(const MechanicalSystem& s, double t, const Vector& state,
                      const Vector& state_dot) {
  const int n = s.nq(), m = s.nc(), nv = s.nv();
  const Vector x = state.head(n), y = state.tail(n);
  Matrix C(m, n), A(nv, n);
  Vector d(m), acc(m), b(nv), acc_v(nv), P(m);
  s.ConstraintJacobian(t, x, C);
  s.ConstraintTimeTerm(t, x, d);
  s.AccelerationTerm(t, x, y, acc);
  s.Constraint(t, x, P);
  if (nv > 0) {
    s.VelocityConstraintMatrix(t, x, A);
    s.VelocityConstraintRhs(t, x, b);
    s.VelocityAccelerationTerm(t, x, y, acc_v);
  }
  Rates r;
  r.P = P;
  r.P_rate = C * state_dot.head(n) - d;
  r.V_rate = Vector(m + nv);
  r.V_rate << C * state_dot.tail(n) + acc, A * state_dot.tail(n) + acc_v;
  r.V = Vector(m + nv);
  r.V << C * y - d, A * y - b;
  return r;
}

struct Weights {
  Weighting x, y;
};

void PrintTo(const Weights& w, std::ostream* os) {
  *os << "X " << ToString(w.x) << ", Y " << ToString(w.y);
}

class MechanicalIdentities : public ::testing::TestWithParam<Weights> {};

MultiplierOptions Options(Formulation f, Weights w) {
  MultiplierOptions o;
  o.formulation = f;
  o.x_weight = w.x;
  o.y_weight = w.y;
  o.x_matrix = UserWeight;
  o.y_matrix = UserWeight;
  o.alpha = 3.0;
  o.beta = 5.0;
  return o;
}

TEST_P(MechanicalIdentities, HoldOffTheManifold) {
  const Weights w = GetParam();
  Pendulum pendulum(1.5, 1.0, 9.8);
  testing::TiedKnifeEdge knife_edge;
  Vector pendulum_start(4), pendulum_stage(4), knife_start(8), knife_stage(8);
  pendulum_start << 1.3, 0.2, 0.4, -0.7;
  pendulum_stage << 0.9, -0.5, 1.1, 0.3;
  knife_start << 0.1, 0.2, 0.3, 0.05, 1.0, 0.5, 0.4, -0.2;
  knife_stage << 0.2, 0.1, 0.5, -0.02, 0.8, -0.4, 0.6, 0.3;
  const double h = 0.02, t_start = 0.4, t_stage = 0.41;
  const struct {
    const MechanicalSystem* system;
    const Vector* start;
    const Vector* stage;
  } cases[] = {{&pendulum, &pendulum_start, &pendulum_stage},
               {&knife_edge, &knife_start, &knife_stage}};
  for (const auto& c : cases) {
    for (Formulation f : {Formulation::kDiscrete, Formulation::kClassical,
                          Formulation::kBaumgarte}) {
      MechanicalRhs rhs(*c.system, Options(f, w));
      rhs.BeginStep(t_start, c.start->data(), h);
      Vector dot(c.stage->size());
      rhs.Evaluate(t_stage, c.stage->data(), dot.data());
      const Rates r = MechanicalRates(*c.system, t_stage, *c.stage, dot);
      const int n = c.system->nq();
      double worst = 0.0;
      if (f == Formulation::kDiscrete) {
        worst = std::max((r.P_rate + rhs.step_start().P / h).cwiseAbs().maxCoeff(),
                         (r.V_rate + rhs.step_start().V / h).cwiseAbs().maxCoeff());
      } else if (f == Formulation::kClassical) {
        worst = std::max((dot.head(n) - c.stage->tail(n)).cwiseAbs().maxCoeff(),
                         r.V_rate.cwiseAbs().maxCoeff());
      } else {
        Vector residual = r.V_rate + 2.0 * 3.0 * r.V;
        residual.head(c.system->nc()) += 25.0 * r.P;
        worst = residual.cwiseAbs().maxCoeff();
      }
      std::cout << ToString(f) << ", X = " << ToString(w.x) << ", Y = " << ToString(w.y)
                << ", nc = " << c.system->nc() << ", nv = " << c.system->nv()
                << ": largest identity residual " << worst << "\n";
      EXPECT_LT(worst, 1e-11);
    }
  }
}

// One factorisation of J Y Jᵀ per evaluation when X = Y (plus M when it varies), two otherwise.
TEST_P(MechanicalIdentities, FactorizationCount) {
  const Weights w = GetParam();
  testing::TiedKnifeEdge knife_edge;  // variable mass: + 1 factorisation of M
  MechanicalRhs rhs(knife_edge, Options(Formulation::kDiscrete, w));
  Vector s(8), dot(8);
  s << 0.1, 0.2, 0.3, 0.05, 1.0, 0.5, 0.4, -0.2;
  rhs.BeginStep(0.0, s.data(), 0.01);
  for (int i = 0; i < 5; ++i) rhs.Evaluate(0.0, s.data(), dot.data());
  const bool shared = w.x == w.y && w.x != Weighting::kUser;
  EXPECT_EQ(rhs.counters().factorizations, 5 * (shared ? 2 : 3))
      << "X = " << ToString(w.x) << ", Y = " << ToString(w.y);
}

INSTANTIATE_TEST_SUITE_P(
    Weightings, MechanicalIdentities,
    ::testing::Values(Weights{Weighting::kInverseMass, Weighting::kInverseMass},
                      Weights{Weighting::kIdentity, Weighting::kInverseMass},
                      Weights{Weighting::kIdentity, Weighting::kIdentity},
                      Weights{Weighting::kUser, Weighting::kInverseMass},
                      Weights{Weighting::kInverseMass, Weighting::kUser}),
    [](const ::testing::TestParamInfo<Weights>& param_info) {
      std::string name = std::string("X_") + ToString(param_info.param.x) + "_Y_" +
                         ToString(param_info.param.y);
      for (char& ch : name) ch = ch == '-' ? '_' : ch;
      return name;
    });

class FirstOrderIdentities : public ::testing::TestWithParam<Weighting> {};

TEST_P(FirstOrderIdentities, HoldOffTheManifold) {
  testing::CircleFlow flow;
  const Vector start = (Vector(2) << 1.2, 0.3).finished();
  const Vector stage = (Vector(2) << 0.7, -0.9).finished();
  const double h = 0.05;
  for (Formulation f : {Formulation::kDiscrete, Formulation::kClassical,
                        Formulation::kBaumgarte}) {
    MultiplierOptions o;
    o.formulation = f;
    o.z_weight = GetParam();
    o.z_matrix = UserWeight;
    o.alpha = 4.0;
    FirstOrderRhs rhs(flow, o);
    rhs.BeginStep(0.0, start.data(), h);
    Vector dot(2);
    rhs.Evaluate(0.01, stage.data(), dot.data());
    const double P_rate = 2.0 * stage.dot(dot);
    const double P_stage = stage.squaredNorm() - 1.0;
    const double expected = f == Formulation::kDiscrete  ? -rhs.step_start().P[0] / h
                            : f == Formulation::kClassical ? 0.0
                                                           : -4.0 * P_stage;
    std::cout << ToString(f) << ", Z = " << ToString(GetParam()) << ": P' = " << P_rate
              << " (expected " << expected << ")\n";
    EXPECT_NEAR(P_rate, expected, 1e-12 * std::max(1.0, std::abs(expected)));
  }
}

TEST_P(FirstOrderIdentities, FactorizationCount) {
  for (bool constant_g : {true, false}) {
    testing::CircleFlow flow(constant_g);
    MultiplierOptions o;
    o.z_weight = GetParam();
    o.z_matrix = UserWeight;
    FirstOrderRhs rhs(flow, o);
    const Vector x = (Vector(2) << 0.6, 0.8).finished();
    Vector dot(2);
    rhs.BeginStep(0.0, x.data(), 0.01);
    for (int i = 0; i < 4; ++i) rhs.Evaluate(0.0, x.data(), dot.data());
    EXPECT_EQ(rhs.counters().factorizations, 4 * (constant_g ? 1 : 2));
  }
}

INSTANTIATE_TEST_SUITE_P(Weightings, FirstOrderIdentities,
                         ::testing::Values(Weighting::kInverseMass, Weighting::kIdentity,
                                           Weighting::kUser),
                         [](const ::testing::TestParamInfo<Weighting>& param_info) {
                           std::string name = ToString(param_info.param);
                           for (char& ch : name) ch = ch == '-' ? '_' : ch;
                           return name;
                         });

TEST(MultiplierOptions, UserWeightWithoutMatrixIsRefused) {
  MultiplierOptions o;
  o.x_weight = Weighting::kUser;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("x_matrix"), std::string::npos) << why;
  o.x_matrix = UserWeight;
  EXPECT_TRUE(o.IsValid(&why));
  o.alpha = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
}

}  // namespace
}  // namespace dlm

// SPDX-License-Identifier: BSD-3-Clause
// Tests of IdaBaseline (comparisons/baselines/ida_baseline.h), IDA baselines of docs/method.md §6
// generated from the MechanicalSystem that dlm integrates: the options and names; consistent
// start values in docs/method.md's signs (λ₀ = 0 for the pendulum released at rest from the
// horizontal, λ₀ = −m g/(2l) hanging at rest); the generated sparse Jacobian against central
// differences of the residual; the motion and λ of the pendulum (m = l = 1, g = 9.8) against
// its closed-form libration (PendulumExact) for ida-index3, ida-index2 and ida-ggl with the
// dense and the KLU linear solver, and dense against KLU; the drift of P under index 2 and its
// absence under GGL; velocity-level constraints (a second, uncoupled mass on a rail, A y = 0);
// stop times against interpolated outputs; what happens without the error-test treatment of
// the multipliers and of the index-3 velocities; and Andrews' mechanism (index 3, docs/problems.md
// §3), which needs the step-scaled weights; and, on the chain (a model that declares its
// sparsity), the O(nnz) residual and Jacobian against the dense ones, and unchanged GGL+KLU runs. Every test prints what it measured; the bounds are
// the measured levels with a margin (a factor 4–10).
#include "baselines/ida_baseline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>
#include <vector>

#include "problems/andrews.h"
#include "problems/chain.h"
#include "problems/pendulum.h"
#include "problems/pendulum_exact.h"
#include "support/ida_central_difference.h"

namespace dlm {
namespace {

constexpr double kMass = 1.0;
constexpr double kLength = 1.0;
constexpr double kGravity = 9.8;
constexpr double kRailAngle = 0.5;

Vector Vec(std::initializer_list<double> values) {
  Vector v(static_cast<int>(values.size()));
  int i = 0;
  for (double value : values) v[i++] = value;
  return v;
}

// The pendulum of docs/problems.md §1 and, uncoupled from it, a second mass on a rail through its
// start at angle α to the horizontal, held there by a VELOCITY-level constraint only:
//
//   x = (p₁, p₂, r₁, r₂);  M = m I;  B = (0, −m g, 0, −m g)
//   P = p₁² + p₂² − l²,  C = (2p₁, 2p₂, 0, 0),  Ċ y = 2 (y₁² + y₂²)
//   A = (0, 0, −sin α, cos α),  b = 0,  Ȧ y − ḃ = 0            (nc = 1, nv = 1)
//
// The rail mass moves along u = (cos α, sin α) with s̈ = −g sin α, and its multiplier is the
// normal force, λ_v = m g cos α (M ẏ = B + Cᵀλ_P + Aᵀλ_v).
class PendulumAndRail : public MechanicalSystem {
 public:
  int nq() const override { return 4; }
  int nc() const override { return 1; }
  int nv() const override { return 1; }
  void Mass(double, ConstVectorRef, MatrixRef M) const override {
    M.setIdentity();
    M *= kMass;
  }
  bool HasConstantMass() const override { return true; }
  void Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const override {
    f << 0.0, -kMass * kGravity, 0.0, -kMass * kGravity;
  }
  void Constraint(double, ConstVectorRef x, VectorRef P) const override {
    P[0] = x[0] * x[0] + x[1] * x[1] - kLength * kLength;
  }
  void ConstraintJacobian(double, ConstVectorRef x, MatrixRef C) const override {
    C << 2.0 * x[0], 2.0 * x[1], 0.0, 0.0;
  }
  void AccelerationTerm(double, ConstVectorRef, ConstVectorRef y, VectorRef a) const override {
    a[0] = 2.0 * (y[0] * y[0] + y[1] * y[1]);
  }
  void VelocityConstraintMatrix(double, ConstVectorRef, MatrixRef A) const override {
    A << 0.0, 0.0, -std::sin(kRailAngle), std::cos(kRailAngle);
  }
  void VelocityConstraintRhs(double, ConstVectorRef, VectorRef b) const override { b.setZero(); }
  void VelocityAccelerationTerm(double, ConstVectorRef, ConstVectorRef,
                                VectorRef a) const override {
    a.setZero();
  }
};

// The exact λ of the pendulum at (x, y): from C ẏ + Ċ y = 0 with M ẏ = f + Cᵀλ,
// λ = −(m |y|² + x·f)/(2 l²) = −m (|y|² − g x₂)/(2 l²).
double ExactLambda(const Eigen::Vector2d& x, const Eigen::Vector2d& y) {
  return -kMass * (y.squaredNorm() - kGravity * x[1]) / (2.0 * kLength * kLength);
}

// Largest errors of one pendulum run against the exact libration, over the output times.
struct PendulumErrors {
  RunSummary summary;
  IdaStats stats;
  double x = 0.0, y = 0.0, lambda = 0.0;
  double lambda0 = 0.0;             // λ reported at t0
  std::vector<double> t;            // output times
  std::vector<Eigen::Vector2d> xs;  // x at the output times
  std::vector<double> abs_P;        // |P| at the output times
};

PendulumErrors RunPendulum(const IdaOptions& options, const Vector& x0, const Vector& y0,
                           double t_end, double output_every) {
  Pendulum pendulum(kMass, kLength, kGravity);
  PendulumExact exact(kGravity, kLength, Eigen::Vector2d(x0[0], x0[1]),
                      Eigen::Vector2d(y0[0], y0[1]));
  IdaBaseline ida(pendulum, options);
  PendulumErrors e;
  e.summary = ida.Run(
      0.0, x0, y0, t_end, output_every,
      [&](double t, ConstVectorRef x, ConstVectorRef y, ConstVectorRef lambda, ConstVectorRef mu) {
        EXPECT_EQ(lambda.size(), 1);
        EXPECT_EQ(mu.size(), 1);
        const PendulumExactState r = exact.At(t);
        if (e.t.empty()) e.lambda0 = lambda[0];
        e.t.push_back(t);
        e.xs.emplace_back(x[0], x[1]);
        e.abs_P.push_back(std::abs(x.squaredNorm() - kLength * kLength));
        e.x = std::max(e.x, (x - r.x).cwiseAbs().maxCoeff());
        e.y = std::max(e.y, (y - r.y).cwiseAbs().maxCoeff());
        e.lambda = std::max(e.lambda, std::abs(lambda[0] - ExactLambda(r.x, r.y)));
      });
  e.stats = ida.stats();
  return e;
}

IdaOptions Options(IdaFormulation formulation, const std::string& solver, double rtol) {
  IdaOptions o;
  o.formulation = formulation;
  o.linear_solver = solver;
  o.rtol = rtol;
  o.atol = 1e-2 * rtol;
  return o;
}

void Print(const char* what, const IdaOptions& o, const PendulumErrors& e) {
  std::printf(
      "%-22s %-10s %-5s rtol %.0e: %s steps %5ld rejected %4ld (error test %ld, Newton %ld) "
      "residuals %6ld factorisations %5ld | err x %.2e y %.2e lambda %.2e | max|P| %.2e "
      "max|V| %.2e %s\n",
      what, ToString(o.formulation), o.linear_solver.c_str(), o.rtol,
      e.summary.ok() ? "ok" : "FAILED", e.summary.steps, e.summary.rejected_steps,
      e.stats.error_test_failures, e.stats.convergence_failures, e.summary.rhs_evals,
      e.summary.factorizations, e.x, e.y, e.lambda, e.summary.max_abs_P, e.summary.max_abs_V,
      e.summary.message.c_str());
}

const Vector kHorizontal = Vec({1.0, 0.0});
const Vector kBottom = Vec({0.0, -1.0});
const Vector kRest = Vec({0.0, 0.0});

const IdaFormulation kFormulations[] = {IdaFormulation::kIndex3, IdaFormulation::kIndex2,
                                        IdaFormulation::kGgl};
const char* const kSolvers[] = {"dense", "klu"};

TEST(IdaOptionsTest, DefaultsAreValidAndNamesRoundTrip) {
  std::string why;
  EXPECT_TRUE(IdaOptions().IsValid(&why)) << why;
  for (IdaFormulation f : kFormulations) {
    IdaFormulation parsed = IdaFormulation::kGgl;
    EXPECT_TRUE(FromString(ToString(f), &parsed));
    EXPECT_EQ(parsed, f);
  }
  EXPECT_EQ(IdaFormulationNames(),
            (std::vector<std::string>{"ida-index3", "ida-index2", "ida-ggl"}));
  IdaFormulation unused = IdaFormulation::kGgl;
  EXPECT_FALSE(FromString("ida-index1", &unused));

  IdaOptions bad;
  bad.rtol = 0.0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("rtol"), std::string::npos) << why;
  bad = IdaOptions();
  bad.linear_solver = "lu";
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("linear_solver"), std::string::npos) << why;
  bad = IdaOptions();
  bad.max_order = 6;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("max_order"), std::string::npos) << why;
  bad = IdaOptions();
  bad.formulation = IdaFormulation::kIndex3;
  bad.exclude_index3_velocities = true;
  bad.suppress_alg = false;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("suppress_alg"), std::string::npos) << why;

  Pendulum pendulum(kMass, kLength, kGravity);
  IdaOptions invalid;
  invalid.atol = -1.0;
  EXPECT_THROW(IdaBaseline(pendulum, invalid), Error);
}

// λ₀ and ẏ₀ come from the classical multiplier: λ₀ = 0 released from the horizontal at rest
// (C f = 0 there and y = 0), λ₀ = −m g/(2l) hanging at rest; the residual vanishes there.
TEST(IdaBaselineTest, StartValuesAreConsistentInMethodSigns) {
  Pendulum pendulum(kMass, kLength, kGravity);
  for (IdaFormulation f : kFormulations) {
    IdaBaseline ida(pendulum, Options(f, "dense", 1e-8));
    const int expected_size = f == IdaFormulation::kGgl ? 6 : 5;
    ASSERT_EQ(ida.state_size(), expected_size) << ToString(f);
    Vector u(expected_size), u_dot(expected_size), F(expected_size);

    ida.StartValues(0.0, kHorizontal, kRest, u, u_dot);
    ida.Residual(0.0, u.data(), u_dot.data(), F.data());
    std::printf("%-10s horizontal: lambda0 = %g, y_dot0 = (%g, %g), |F| = %.1e\n", ToString(f),
                u[4], u_dot[2], u_dot[3], F.cwiseAbs().maxCoeff());
    EXPECT_EQ(u[4], 0.0);
    EXPECT_NEAR(u_dot[2], 0.0, 1e-15);
    EXPECT_NEAR(u_dot[3], -kGravity, 1e-14);
    EXPECT_LE(F.cwiseAbs().maxCoeff(), 1e-14);

    ida.StartValues(0.0, kBottom, kRest, u, u_dot);
    ida.Residual(0.0, u.data(), u_dot.data(), F.data());
    std::printf("%-10s bottom:     lambda0 = %.17g (-m g/(2l) = %g), |F| = %.1e\n", ToString(f),
                u[4], -kMass * kGravity / (2.0 * kLength), F.cwiseAbs().maxCoeff());
    EXPECT_NEAR(u[4], -kMass * kGravity / (2.0 * kLength), 1e-14);
    EXPECT_LE(u_dot.cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LE(F.cwiseAbs().maxCoeff(), 1e-14);
    if (f == IdaFormulation::kGgl) {
      EXPECT_EQ(u[5], 0.0);  // μ₀
    }
  }
}

// Hanging at rest is an equilibrium: every formulation and solver keeps it, and reports
// λ(t) = −m g/(2l) at every output time (the constraint force m g, pointing up).
TEST(IdaBaselineTest, BottomAtRestKeepsClassicalMultiplier) {
  for (IdaFormulation f : kFormulations) {
    for (const char* solver : kSolvers) {
      const IdaOptions o = Options(f, solver, 1e-8);
      const PendulumErrors e = RunPendulum(o, kBottom, kRest, 2.0, 0.5);
      Print("bottom at rest", o, e);
      ASSERT_TRUE(e.summary.ok()) << e.summary.message;
      EXPECT_NEAR(e.lambda0, -kMass * kGravity / (2.0 * kLength), 1e-14);
      EXPECT_EQ(e.t.size(), 5u);
      EXPECT_LE(e.x, 1e-12);
      EXPECT_LE(e.lambda, 1e-9);
    }
  }
}

// The generated "klu" Jacobian (difference quotients in the x, y columns with column groups,
// exact λ, μ columns and c_j ∂F/∂u̇) against central differences of the residual,
// (F(u + δe_j, u̇ + c_j δe_j) − F(u − δe_j, u̇ − c_j δe_j))/(2δ), at a generic state of a model
// with both holonomic and velocity-level constraints.
TEST(IdaBaselineTest, GeneratedJacobianMatchesCentralDifferences) {
  PendulumAndRail model;
  const double cj = 50.0;
  for (IdaFormulation f : kFormulations) {
    IdaBaseline ida(model, Options(f, "klu", 1e-8));
    const int nu = ida.state_size();
    Vector u(nu), u_dot(nu);
    for (int i = 0; i < nu; ++i) {
      u[i] = 0.3 + 0.17 * i - 0.05 * i * i;
      u_dot[i] = -0.4 + 0.11 * i;
    }
    const Matrix J = ida.GeneratedJacobian(0.0, cj, u, u_dot);
    const Matrix J_ref = testing_support::IdaCentralDifferenceJacobian(ida, 0.0, cj, u, u_dot);
    const double scale = J_ref.cwiseAbs().maxCoeff();
    const double error = (J - J_ref).cwiseAbs().maxCoeff();
    const int nonzeros_ref = static_cast<int>((J_ref.array().abs() > 1e-9 * scale).count());
    std::printf(
        "%-10s nu = %d: max |J - J_cd| = %.2e (max |J| = %.1f), nonzeros %ld, "
        "pattern %ld, column groups %d, pattern misses %ld\n",
        ToString(f), nu, error, scale, static_cast<long>(nonzeros_ref),
        ida.stats().jacobian_nonzeros, ida.stats().jacobian_groups, ida.stats().pattern_misses);
    EXPECT_LE(error, 2e-8 * scale) << ToString(f);
    EXPECT_GE(ida.stats().jacobian_nonzeros, nonzeros_ref);
    EXPECT_EQ(ida.stats().pattern_misses, 0);
    EXPECT_LT(ida.stats().jacobian_groups, 2 * model.nq());  // grouping saves evaluations
  }
}

// The motion against the exact libration from the horizontal at rest, t ∈ [0, 2], output
// every 0.01 (each output time a stop time). Measured at rtol 1e-8 (atol 1e-10): index-2 and
// GGL ‖x − x_exact‖∞ ≤ 2.2e-7, ‖y − y_exact‖∞ ≤ 1e-6, |λ − λ_exact| ≤ 6e-4; index-3 only
// 3e-5 … 6.3e-5 in x and O(1) in λ at single output times (just after the step-size cuts at
// the stop times). Tightening rtol to 1e-10 divides the x error by 36 … 230.
class IdaPendulumTest : public ::testing::TestWithParam<std::tuple<IdaFormulation, const char*>> {};

TEST_P(IdaPendulumTest, MotionMatchesExactLibration) {
  const IdaFormulation f = std::get<0>(GetParam());
  const char* solver = std::get<1>(GetParam());
  const bool index3 = f == IdaFormulation::kIndex3;
  const IdaOptions o8 = Options(f, solver, 1e-8);
  const PendulumErrors e8 = RunPendulum(o8, kHorizontal, kRest, 2.0, 0.01);
  Print("exact libration", o8, e8);
  const IdaOptions o10 = Options(f, solver, 1e-10);
  const PendulumErrors e10 = RunPendulum(o10, kHorizontal, kRest, 2.0, 0.01);
  Print("exact libration", o10, e10);
  std::printf("  x error quotient rtol 1e-8 / 1e-10: %.1f\n", e8.x / e10.x);

  ASSERT_TRUE(e8.summary.ok()) << e8.summary.message;
  ASSERT_TRUE(e10.summary.ok()) << e10.summary.message;
  EXPECT_EQ(e8.lambda0, 0.0);
  ASSERT_EQ(e8.t.size(), 201u);
  EXPECT_EQ(e8.t.back(), 2.0);
  EXPECT_NEAR(e8.t[100], 1.0, 1e-14);
  if (index3) {
    EXPECT_LE(e8.x, 5e-4);
    EXPECT_LE(e8.lambda, 0.2);
    EXPECT_LE(e8.summary.max_abs_P, 1e-7);  // P is enforced; V is not
  } else {
    EXPECT_LE(e8.x, 2e-6);
    EXPECT_LE(e8.y, 1e-5);
    EXPECT_LE(e8.lambda, 5e-4);
  }
  EXPECT_GE(e8.x / e10.x, 10.0);
}

INSTANTIATE_TEST_SUITE_P(
    AllFormulations, IdaPendulumTest,
    ::testing::Combine(::testing::ValuesIn(kFormulations), ::testing::ValuesIn(kSolvers)),
    [](const ::testing::TestParamInfo<IdaPendulumTest::ParamType>& param_info) {
      std::string name = std::string(ToString(std::get<0>(param_info.param))) + "_" +
                         std::get<1>(param_info.param);
      std::replace(name.begin(), name.end(), '-', '_');
      return name;
    });

// Dense (IDA's difference-quotient Jacobian) and KLU (the generated sparse Jacobian) solve the
// same DAE: their trajectories agree to the accuracy level of the formulation.
TEST(IdaBaselineTest, DenseAndKluAgree) {
  for (IdaFormulation f : kFormulations) {
    const PendulumErrors dense =
        RunPendulum(Options(f, "dense", 1e-8), kHorizontal, kRest, 2.0, 0.01);
    const PendulumErrors klu = RunPendulum(Options(f, "klu", 1e-8), kHorizontal, kRest, 2.0, 0.01);
    ASSERT_TRUE(dense.summary.ok() && klu.summary.ok());
    ASSERT_EQ(dense.xs.size(), klu.xs.size());
    double difference = 0.0;
    for (size_t i = 0; i < dense.xs.size(); ++i) {
      EXPECT_EQ(dense.t[i], klu.t[i]);
      difference = std::max(difference, (dense.xs[i] - klu.xs[i]).cwiseAbs().maxCoeff());
    }
    std::printf(
        "%-10s rtol 1e-8: max |x_dense - x_klu| = %.2e (errors %.2e, %.2e; steps %ld, "
        "%ld; residuals %ld, %ld)\n",
        ToString(f), difference, dense.x, klu.x, dense.summary.steps, klu.summary.steps,
        dense.summary.rhs_evals, klu.summary.rhs_evals);
    EXPECT_LE(difference, f == IdaFormulation::kIndex3 ? 1e-4 : 2e-6);
  }
}

// Index 2 enforces only C y − d = 0: P drifts. GGL enforces both and keeps P and V bounded at
// the level of IDA's Newton tolerance (|P| ≈ 3e-8 at ordinary step ends, 1e-11 at the stop
// times); index 3 keeps P but not V (y is out of the error test). Pendulum from the horizontal
// at rest, t ∈ [0, 200] (84 periods), rtol 1e-8, KLU. Measured: index 2 max |P| at the outputs
// 1.2e-7 in [0, 20], 9.1e-7 in [180, 200]; GGL 2e-12 and 1.2e-11, max over all steps 2.6e-8.
TEST(IdaBaselineTest, IndexTwoDriftsInPositionGglDoesNot) {
  double index2_last = 0.0, ggl_last = 0.0;
  for (IdaFormulation f : kFormulations) {
    const IdaOptions o = Options(f, "klu", 1e-8);
    const PendulumErrors e = RunPendulum(o, kHorizontal, kRest, 200.0, 0.1);
    Print("drift over [0, 200]", o, e);
    ASSERT_TRUE(e.summary.ok()) << e.summary.message;
    double first = 0.0, last = 0.0;  // max |P| at the outputs in [0, 20] and in [180, 200]
    for (size_t i = 0; i < e.t.size(); ++i) {
      if (e.t[i] <= 20.0) first = std::max(first, e.abs_P[i]);
      if (e.t[i] >= 180.0) last = std::max(last, e.abs_P[i]);
    }
    std::printf("  max|P| at the outputs in [0, 20] %.2e, in [180, 200] %.2e\n", first, last);
    if (f == IdaFormulation::kIndex2) {
      index2_last = last;
      EXPECT_GE(last, 3.0 * first);  // grows
    }
    if (f == IdaFormulation::kGgl) {
      ggl_last = last;
      EXPECT_LE(e.summary.max_abs_P, 1e-7);  // over every step end of the 200 s
      EXPECT_LE(e.summary.max_abs_V, 1e-6);
    }
  }
  EXPECT_LE(100.0 * ggl_last, index2_last);
}

// A velocity-level constraint in all three formulations: the rail mass follows its exact
// quadratic motion, λ_v = m g cos α (the normal force), and the pendulum is unaffected.
TEST(IdaBaselineTest, VelocityConstraintsInAllFormulations) {
  PendulumAndRail model;
  PendulumExact exact(kGravity, kLength, Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0.0, 0.0));
  const Eigen::Vector2d along(std::cos(kRailAngle), std::sin(kRailAngle));
  const double s0 = 1.0, v0 = 0.5;
  const Vector x0 = Vec({1.0, 0.0, s0 * along[0], s0 * along[1]});
  const Vector y0 = Vec({0.0, 0.0, v0 * along[0], v0 * along[1]});
  for (IdaFormulation f : kFormulations) {
    for (const char* solver : kSolvers) {
      IdaBaseline ida(model, Options(f, solver, 1e-8));
      double pendulum_error = 0.0, rail_error = 0.0, lambda_v_error = 0.0, lambda_p_error = 0.0;
      const RunSummary s = ida.Run(
          0.0, x0, y0, 2.0, 0.05,
          [&](double t, ConstVectorRef x, ConstVectorRef y, ConstVectorRef lambda,
              ConstVectorRef mu) {
            EXPECT_EQ(lambda.size(), 2);
            EXPECT_EQ(mu.size(), 1);
            const PendulumExactState r = exact.At(t);
            const double st = s0 + v0 * t - 0.5 * kGravity * std::sin(kRailAngle) * t * t;
            pendulum_error = std::max(pendulum_error, (x.head(2) - r.x).cwiseAbs().maxCoeff());
            rail_error = std::max(rail_error, (x.tail(2) - st * along).cwiseAbs().maxCoeff());
            lambda_p_error = std::max(lambda_p_error, std::abs(lambda[0] - ExactLambda(r.x, r.y)));
            lambda_v_error = std::max(
                lambda_v_error, std::abs(lambda[1] - kMass * kGravity * std::cos(kRailAngle)));
            (void)y;
          });
      std::printf(
          "%-10s %-5s: %s steps %ld | pendulum x %.2e lambda_P %.2e | rail x %.2e "
          "lambda_v %.2e | max|P| %.2e max|V| %.2e %s\n",
          ToString(f), solver, s.ok() ? "ok" : "FAILED", s.steps, pendulum_error, lambda_p_error,
          rail_error, lambda_v_error, s.max_abs_P, s.max_abs_V, s.message.c_str());
      ASSERT_TRUE(s.ok()) << s.message;
      EXPECT_LE(pendulum_error, f == IdaFormulation::kIndex3 ? 5e-4 : 2e-6);
      EXPECT_LE(rail_error, f == IdaFormulation::kIndex3 ? 5e-4 : 2e-6);
      EXPECT_LE(lambda_v_error, 1e-8);
    }
  }
}

// Output times as stop times (IDASetStopTime) against IDA's interpolation (IDAGetDky), every
// 0.01 on [0, 2] at rtol 1e-8. A stop time shortens the step that reaches it; for index 3 the
// abrupt step-size change spoils λ at some output times (measured |λ − λ_exact| = 0.04 dense,
// 110 KLU, against 0.02–0.03 interpolated; how badly depends on round-off: 9.4 dense with
// SUNDIALS' own vector operations) and every formulation pays with new Jacobians (≈ 400
// factorisations against ≈ 70–90).
TEST(IdaBaselineTest, StopTimesAgainstInterpolatedOutputs) {
  double worst_stopped_index3_lambda = 0.0;
  for (IdaFormulation f : kFormulations) {
    for (const char* solver : kSolvers) {
      IdaOptions o = Options(f, solver, 1e-8);
      const PendulumErrors interpolated = RunPendulum(o, kHorizontal, kRest, 2.0, 0.01);
      Print("interpolated outputs", o, interpolated);
      o.interpolate_outputs = false;
      const PendulumErrors stopped = RunPendulum(o, kHorizontal, kRest, 2.0, 0.01);
      Print("stop times", o, stopped);
      ASSERT_TRUE(interpolated.summary.ok() && stopped.summary.ok());
      ASSERT_EQ(interpolated.t.size(), stopped.t.size());
      for (size_t i = 0; i < stopped.t.size(); ++i) EXPECT_EQ(interpolated.t[i], stopped.t[i]);
      EXPECT_GT(stopped.summary.factorizations, 2 * interpolated.summary.factorizations);
      if (f == IdaFormulation::kIndex3) {
        EXPECT_GT(stopped.lambda, interpolated.lambda);
        EXPECT_LT(interpolated.lambda, 0.2);
        worst_stopped_index3_lambda = std::max(worst_stopped_index3_lambda, stopped.lambda);
      }
    }
  }
  EXPECT_GT(worst_stopped_index3_lambda, 1.0) << "index 3 with stop times, dense or KLU";
}

// What the error-test treatment does, at rtol 1e-8 on the pendulum (dense and KLU). Measured
// with the plain IDA settings (every component in the error test, unscaled weights) every
// formulation fails: IDA cuts h to 1e-12 … 1e-17 near t = 0 (IDA_ERR_FAIL, or max_steps spent
// before t = 0.01); index 3 with λ left out but y in the test (unscaled) fails too. Each
// treatment alone is printed; the defaults (suppress_alg, exclude_index3_velocities,
// scale_by_step) run every formulation.
TEST(IdaBaselineTest, ErrorTestTreatmentIsNeeded) {
  for (const char* solver : kSolvers) {
    for (IdaFormulation f : kFormulations) {
      IdaOptions o = Options(f, solver, 1e-8);
      o.suppress_alg = false;
      o.exclude_index3_velocities = false;
      o.scale_by_step = false;
      o.max_steps = 20000;
      const PendulumErrors plain = RunPendulum(o, kHorizontal, kRest, 2.0, 0.01);
      Print("plain IDA", o, plain);
      EXPECT_FALSE(plain.summary.ok());
      EXPECT_FALSE(plain.summary.message.empty());

      o.scale_by_step = true;
      Print("scaled only", o, RunPendulum(o, kHorizontal, kRest, 2.0, 0.01));
      o.scale_by_step = false;
      o.suppress_alg = true;
      const PendulumErrors suppressed = RunPendulum(o, kHorizontal, kRest, 2.0, 0.01);
      Print("suppressed only", o, suppressed);
      if (f == IdaFormulation::kIndex3) {
        EXPECT_FALSE(suppressed.summary.ok());
        o.exclude_index3_velocities = true;
        Print("suppressed, y out", o, RunPendulum(o, kHorizontal, kRest, 2.0, 0.01));
      }
      const IdaOptions defaults = Options(f, solver, 1e-8);
      const PendulumErrors treated = RunPendulum(defaults, kHorizontal, kRest, 2.0, 0.01);
      Print("defaults", defaults, treated);
      EXPECT_TRUE(treated.summary.ok()) << treated.summary.message;
    }
  }
}

// Andrews' squeezing mechanism (docs/problems.md §3; index 3, λ₀ ≈ 100, angles and velocities of
// very different scales) on [0, 0.03] at rtol 1e-8, atol 1e-10, dense and KLU. Checked with
// the energy identity E(t) = E(0) + mom (β(t) − β(0)) at the outputs (every 0.001), index 2
// against GGL at t = 0.03, and λ₀ against the collection's (sign flipped). Measured: index 2
// and GGL |ΔE| ≤ 4e-7 and agree to 4e-7 at t = 0.03; index 3 runs, but only to |ΔE| ≈ 1.4e-4
// and 1e-3 from GGL. Without the step-size scaling of the weights, GGL and index 3 fail in
// the first step (IDA_CONV_FAIL at t = 0, h cut to 3e-11 … 5e-20); index 2 still runs (and
// takes 1.7× fewer steps unscaled).
TEST(IdaBaselineTest, AndrewsNeedsStepScaledWeights) {
  Andrews andrews;
  const Vector x0 = Eigen::Map<const Vector>(kAndrewsQ0.data(), 7);
  const Vector y0 = Vector::Zero(7);
  const double E0 = andrews.Energy(x0, y0);
  for (const char* solver : kSolvers) {
    Vector x_end[3];
    for (int k = 0; k < 3; ++k) {
      const IdaFormulation f = kFormulations[k];
      IdaOptions o = Options(f, solver, 1e-8);
      double energy_error = 0.0;
      Vector lambda0;
      auto run = [&](const IdaOptions& options) {
        IdaBaseline ida(andrews, options);
        energy_error = 0.0;
        return ida.Run(0.0, x0, y0, 0.03, 0.001,
                       [&](double t, ConstVectorRef x, ConstVectorRef y, ConstVectorRef lambda,
                           ConstVectorRef) {
                         if (t == 0.0) lambda0 = lambda;
                         const double work = andrews.parameters().mom * (x[0] - x0[0]);
                         energy_error =
                             std::max(energy_error, std::abs(andrews.Energy(x, y) - E0 - work));
                         if (t == 0.03) x_end[k] = x;
                       });
      };
      const RunSummary s = run(o);
      std::printf(
          "andrews %-10s %-5s defaults:  %s steps %5ld rejected %4ld residuals %6ld "
          "factorisations %4ld | max|dE| %.2e | max|P| %.2e max|V| %.2e %s\n",
          ToString(f), solver, s.ok() ? "ok" : "FAILED", s.steps, s.rejected_steps, s.rhs_evals,
          s.factorizations, energy_error, s.max_abs_P, s.max_abs_V, s.message.c_str());
      ASSERT_TRUE(s.ok()) << s.message;
      ASSERT_EQ(lambda0.size(), 6);
      for (int i = 0; i < 6; ++i) {
        EXPECT_NEAR(lambda0[i], -kAndrewsLambda0Collection[i],
                    1e-9 * std::abs(kAndrewsLambda0Collection[0]));
      }
      EXPECT_LE(energy_error, f == IdaFormulation::kIndex3 ? 1e-3 : 2e-6);

      o.scale_by_step = false;
      const RunSummary unscaled = run(o);
      std::printf("andrews %-10s %-5s unscaled: %s steps %5ld | max|dE| %.2e %s\n", ToString(f),
                  solver, unscaled.ok() ? "ok" : "FAILED", unscaled.steps,
                  unscaled.ok() ? energy_error : 0.0, unscaled.message.c_str());
      if (f != IdaFormulation::kIndex2) {
        EXPECT_FALSE(unscaled.ok());
      }
    }
    const double difference = (x_end[1] - x_end[2]).cwiseAbs().maxCoeff();
    std::printf("andrews %-5s: |x_index2 - x_ggl| at t = 0.03: %.2e, |x_index3 - x_ggl| %.2e\n",
                solver, difference, (x_end[0] - x_end[2]).cwiseAbs().maxCoeff());
    EXPECT_LE(difference, 2e-6);
  }
}


// A chain state off the manifold, with velocities, multipliers and derivatives all nonzero.
void GenericChainState(const Chain& chain, int nu, Vector* u, Vector* u_dot) {
  *u = Vector::Zero(nu);
  *u_dot = Vector::Zero(nu);
  u->head(chain.nq()) = chain.StraightStart(0.6);
  for (int i = 0; i < nu; ++i) {
    (*u)[i] += 0.05 * std::sin(1.3 * i + 0.2) + (i >= chain.nq() ? 0.3 * std::cos(0.4 * i) : 0.0);
    (*u_dot)[i] = 0.7 * std::cos(0.9 * i + 0.1);
  }
}

// The residual and the "klu" Jacobian from the chain's declared sparsity (O(nnz)) equal those of
// the dense path (the model's dense M and C) for every formulation; the Jacobians to the level
// of their forward differences (round-off / √ε). Measured: residuals equal to ≤ 4e-16,
// Jacobians to ≤ 1e-8 relative.
TEST(IdaBaselineTest, DeclaredSparsityGivesDenseResidualAndJacobian) {
  for (const int N : {1, 2, 7}) {
    const Chain chain(N, 1.3, 0.9, 9.81);
    for (IdaFormulation f : kFormulations) {
      IdaOptions options;
      options.formulation = f;
      options.linear_solver = "klu";
      IdaBaseline sparse(chain, options);
      options.use_declared_sparsity = false;
      IdaBaseline dense(chain, options);
      ASSERT_TRUE(sparse.uses_declared_sparsity());
      ASSERT_FALSE(dense.uses_declared_sparsity());
      const int nu = sparse.state_size();
      ASSERT_EQ(nu, dense.state_size());
      Vector u, u_dot;
      GenericChainState(chain, nu, &u, &u_dot);
      Vector F_sparse(nu), F_dense(nu);
      sparse.Residual(0.3, u.data(), u_dot.data(), F_sparse.data());
      dense.Residual(0.3, u.data(), u_dot.data(), F_dense.data());
      const double residual_difference = (F_sparse - F_dense).cwiseAbs().maxCoeff();
      const double cj = 37.0;
      const Matrix J_sparse = sparse.GeneratedJacobian(0.3, cj, u, u_dot);
      const Matrix J_dense = dense.GeneratedJacobian(0.3, cj, u, u_dot);
      const double scale = 1.0 + J_dense.cwiseAbs().maxCoeff();
      const double jacobian_difference = (J_sparse - J_dense).cwiseAbs().maxCoeff() / scale;
      std::printf("chain N=%d %-10s: |F_sparse - F_dense| = %.1e, |J_sparse - J_dense|/|J| = "
                  "%.1e (nonzeros %ld vs %ld, groups %d vs %d)\n",
                  N, ToString(f), residual_difference, jacobian_difference,
                  sparse.stats().jacobian_nonzeros, dense.stats().jacobian_nonzeros,
                  sparse.stats().jacobian_groups, dense.stats().jacobian_groups);
      EXPECT_LE(residual_difference, 1e-13 * (1.0 + F_dense.cwiseAbs().maxCoeff()));
      EXPECT_LE(jacobian_difference, 1e-6);
      // Every entry of the dense Jacobian that is nonzero is in the declared pattern.
      for (int j = 0; j < nu; ++j) {
        for (int i = 0; i < nu; ++i) {
          if (J_dense(i, j) != 0.0) {
            EXPECT_NE(J_sparse(i, j), 0.0) << i << ", " << j;
          }
        }
      }
    }
  }
}

// IDA-GGL with KLU on a 6-link chain gives the same motion with the declared sparsity as with
// the dense assembly: the two differ only by round-off in the residual. Measured: tip difference
// ≤ 1e-13, same step counts.
TEST(IdaBaselineTest, DeclaredSparsityKeepsGglKluResults) {
  const Chain chain(6, 1.0, 1.0, 9.81);
  const Vector x0 = chain.StraightStart(0.7), y0 = Vector::Zero(chain.nq());
  Vector tips[2];
  long steps[2];
  for (int dense = 0; dense < 2; ++dense) {
    IdaOptions options;
    options.formulation = IdaFormulation::kGgl;
    options.linear_solver = "klu";
    options.rtol = 1e-8;
    options.atol = 1e-10;
    options.use_declared_sparsity = dense == 0;
    IdaBaseline ida(chain, options);
    Vector tip(2);
    const RunSummary summary = ida.Run(
        0.0, x0, y0, 1.0, 0.0,
        [&](double, ConstVectorRef x, ConstVectorRef, ConstVectorRef, ConstVectorRef) {
          tip = x.tail(2);
        });
    ASSERT_TRUE(summary.ok()) << summary.message;
    tips[dense] = tip;
    steps[dense] = summary.steps;
  }
  const double difference = (tips[0] - tips[1]).cwiseAbs().maxCoeff();
  std::printf("chain N=6 GGL+KLU rtol 1e-8: tip sparse - dense = %.1e, steps %ld vs %ld\n",
              difference, steps[0], steps[1]);
  EXPECT_LE(difference, 1e-9);
  EXPECT_LE(std::abs(steps[0] - steps[1]), 2);
}

}  // namespace
}  // namespace dlm

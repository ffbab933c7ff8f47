// SPDX-License-Identifier: BSD-3-Clause
// The discrete multiplier at an implicit corrector (SteppedRhs::SetCorrector, docs/method.md "At
// an implicit corrector"), without SUNDIALS: BDF1 and BDF2 at a fixed step with a Newton
// iteration (difference-quotient Jacobian) solved to round-off. Where the corrector converges the
// constraints hold to round-off at every step — for the mechanical class (dense and sparse back
// ends), a rheonomic model (d ≠ 0), velocity-level constraints (A y = b) and the first-order
// class — and ProjectOntoTangent removes exactly the normal components.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "dlm/constrained_rhs.h"
#include "dlm/stepped_rhs.h"
#include "problems/problem_registry.h"
#include "support/test_models.h"

namespace dlm {
namespace testing {
namespace {

// y_{n+1} = a + γ f(y_{n+1}) by Newton with a forward-difference Jacobian, to ‖Δ‖∞ ≤ 1e-14
// (scaled).
void SolveCorrector(SteppedRhs& rhs, double t, const Vector& a, double gamma, Vector* y) {
  const int n = rhs.state_size();
  rhs.SetCorrector(gamma, a.data());
  Vector f(n), f2(n), r(n), yp(n);
  Matrix J(n, n);
  for (int it = 0; it < 30; ++it) {
    rhs.Evaluate(t, y->data(), f.data());
    r = *y - a - gamma * f;
    for (int j = 0; j < n; ++j) {
      yp = *y;
      const double e = 1e-7 * std::max(1.0, std::abs(yp[j]));
      yp[j] += e;
      rhs.Evaluate(t, yp.data(), f2.data());
      J.col(j) = (yp - a - gamma * f2 - r) / e;
    }
    const Vector delta = J.partialPivLu().solve(-r);
    *y += delta;
    if (delta.lpNorm<Eigen::Infinity>() <= 1e-14 * std::max(1.0, y->lpNorm<Eigen::Infinity>())) {
      return;
    }
  }
}

double MaxViolation(SteppedRhs& rhs, double t, const Vector& y) {
  Vector P(rhs.num_position_residuals()), V(rhs.num_velocity_residuals());
  rhs.Violations(t, y.data(), P, V);
  return std::max(P.size() ? P.cwiseAbs().maxCoeff() : 0.0,
                  V.size() ? V.cwiseAbs().maxCoeff() : 0.0);
}

// `steps` steps of BDF1 then BDF2 (constant step h) from a consistent y0; the largest violation
// after any step.
double RunBdf(SteppedRhs& rhs, double t0, const Vector& y0, double h, int steps) {
  Vector y_prev = y0, y = y0;
  double t = t0, worst = 0.0;
  for (int k = 0; k < steps; ++k) {
    Vector a;
    double gamma;
    Vector y_new;
    if (k == 0) {  // BDF1: y1 = y0 + h f(y1)
      a = y;
      gamma = h;
      y_new = y;
    } else {  // BDF2: y_{n+1} = 4/3 y_n − 1/3 y_{n−1} + 2/3 h f(y_{n+1})
      a = (4.0 * y - y_prev) / 3.0;
      gamma = 2.0 * h / 3.0;
      y_new = 2.0 * y - y_prev;  // predictor
    }
    SolveCorrector(rhs, t + h, a, gamma, &y_new);
    t += h;
    y_prev = y;
    y = y_new;
    worst = std::max(worst, MaxViolation(rhs, t, y));
  }
  return worst;
}

struct Case {
  std::string problem;
  double h;
  int steps;
};

TEST(Corrector, ConstraintsHoldToRoundOffWhereTheCorrectorConverges) {
  // pendulum (dense), andrews (dense, stiff), caraxis (rheonomic: d ≠ 0), knife-edge
  // (velocity-level A y = b), chain (sparse back end, fused sweeps).
  const Case cases[] = {{"pendulum", 0.01, 50},
                        {"andrews", 1e-4, 20},
                        {"caraxis", 1e-3, 30},
                        {"knife-edge", 0.01, 50},
                        {"chain", 1e-3, 10}};
  for (const Case& c : cases) {
    ProblemInstance instance = MakeProblem(FindProblem(c.problem), {});
    ASSERT_TRUE(instance.is_mechanical()) << c.problem;
    auto rhs = MakeConstrainedRhs(*instance.mechanical, MultiplierOptions());
    const Vector y0 = instance.StartState(instance.x0, instance.y0);
    const double start = MaxViolation(*rhs, 0.0, y0);
    const double worst = RunBdf(*rhs, 0.0, y0, c.h, c.steps);
    std::cout << c.problem << " (" << rhs->LinearSolverDescription() << "): start violation "
              << start << ", max violation after " << c.steps << " BDF steps of h = " << c.h << ": "
              << worst << "\n";
    EXPECT_LE(worst, 1e-11 * std::max(1.0, y0.lpNorm<Eigen::Infinity>())) << c.problem;
  }
}

TEST(Corrector, FirstOrderClassHoldsItsConstraintToRoundOff) {
  CircleFlow model;
  auto rhs = MakeConstrainedRhs(model, MultiplierOptions());
  Vector y0(2);
  y0 << 1.0, 0.0;
  const double worst = RunBdf(*rhs, 0.0, y0, 0.02, 50);
  std::cout << "circle flow: max |P| after 50 BDF steps " << worst << "\n";
  EXPECT_LE(worst, 1e-13);
}

TEST(Corrector, TheCouplingTermChangesNothingWhereTheCorrectorConverges) {
  ProblemInstance instance = MakeProblem(FindProblem("pendulum"), {});
  auto plain = MakeConstrainedRhs(*instance.mechanical, MultiplierOptions());
  auto coupled = MakeConstrainedRhs(*instance.mechanical, MultiplierOptions());
  coupled->set_corrector_coupling(true);
  const Vector y0 = instance.StartState(instance.x0, instance.y0);
  const double worst = RunBdf(*coupled, 0.0, y0, 0.01, 50);
  EXPECT_LE(worst, 1e-12);
  // The two give the same steps to the corrector's tolerance.
  Vector a = y0, y1 = y0, y2 = y0;
  SolveCorrector(*plain, 0.01, a, 0.01, &y1);
  SolveCorrector(*coupled, 0.01, a, 0.01, &y2);
  EXPECT_LE((y1 - y2).lpNorm<Eigen::Infinity>(), 1e-12);
}

TEST(Corrector, ProjectOntoTangentRemovesExactlyTheNormalComponents) {
  for (const char* name : {"pendulum", "knife-edge", "chain"}) {
    ProblemInstance instance = MakeProblem(FindProblem(name), {});
    auto rhs = MakeConstrainedRhs(*instance.mechanical, MultiplierOptions());
    const Vector y0 = instance.StartState(instance.x0, instance.y0);
    const int n = rhs->state_size(), nq = n / 2;
    Vector w = Vector::LinSpaced(n, -1.0, 2.0), out(n), twice(n);
    rhs->ProjectOntoTangent(0.0, y0.data(), w.data(), out.data());
    rhs->ProjectOntoTangent(0.0, y0.data(), out.data(), twice.data());
    // J·out = 0 for both halves: the residual change along out is second order.
    Vector P(rhs->num_position_residuals()), V(rhs->num_velocity_residuals()), P0(P.size()),
        V0(V.size());
    Vector shifted = y0;
    shifted.tail(nq) = out.head(nq);  // V(x, out_x) = C out_x − d
    rhs->Violations(0.0, shifted.data(), P, V);
    shifted.tail(nq).setZero();  // V(x, 0) = −d
    rhs->Violations(0.0, shifted.data(), P0, V0);
    const double c_out_x = rhs->num_position_residuals() > 0
                               ? (V - V0).head(rhs->num_position_residuals()).cwiseAbs().maxCoeff()
                               : 0.0;
    shifted.tail(nq) = out.tail(nq);
    rhs->Violations(0.0, shifted.data(), P, V);
    const double j_out_y = (V - V0).cwiseAbs().maxCoeff();
    std::cout << name << ": |C out_x| " << c_out_x << ", |J out_y| " << j_out_y
              << ", |P(P(w)) − P(w)| " << (twice - out).lpNorm<Eigen::Infinity>() << "\n";
    EXPECT_LE(c_out_x, 1e-12) << name;
    EXPECT_LE(j_out_y, 1e-12) << name;
    EXPECT_LE((twice - out).lpNorm<Eigen::Infinity>(), 1e-12) << name;
  }
}

}  // namespace
}  // namespace testing
}  // namespace dlm

// SPDX-License-Identifier: BSD-3-Clause
// Correctness of the benchmark problems andrews, caraxis, chain and slider-crank (see
// docs/problems.md §2–§5) without any printed reference solution: consistency of published start
// values (and, for Andrews, the collection's q̈(0) and λ(0) as a check of the transcription),
// invariants (the energy identities), self-convergence, hand-written derivatives against finite
// differences, an independent formulation (the chain in absolute link angles, integrated by a
// plain RK4 loop here) and exact kinematics (the driven slider-crank). All runs use rk4 (order
// 4) with the discrete multiplier; the expected order is stated in each test and every test
// prints what it measured.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "dlm/derivative_check.h"
#include "dlm/internal/mechanical_rhs.h"
#include "drivers/simulation.h"
#include "problems/andrews.h"
#include "problems/caraxis.h"
#include "problems/chain.h"
#include "problems/problem_registry.h"
#include "problems/slider_crank.h"
#include "support/recorded_run.h"

namespace dlm {
namespace {

using testing::Trajectory;

// Runs `problem` with rk4 at step h on [0, t_end], output every `output_every` (0: every step).
Trajectory RunRk4(const std::string& problem, const ParameterValues& parameters, double h,
                  double t_end, double output_every = 0.0,
                  Formulation formulation = Formulation::kDiscrete) {
  SimulationRequest request = testing::Rk4Request(problem, parameters, h, t_end, output_every);
  request.multipliers.formulation = formulation;
  return testing::Record(request);
}

// max over the common outputs of ‖a.x − b.x‖∞ (both runs must have the same output times).
double MaxPositionDifference(const Trajectory& a, const Trajectory& b) {
  EXPECT_EQ(a.x.size(), b.x.size());
  double worst = 0.0;
  for (size_t k = 0; k < std::min(a.x.size(), b.x.size()); ++k) {
    worst = std::max(worst, (a.x[k] - b.x[k]).cwiseAbs().maxCoeff());
  }
  return worst;
}

// ‖a − b‖∞ / ‖b‖∞.
double RelativeError(const Vector& a, const Vector& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

// The classical multiplier (formulation A) and the acceleration ẏ of `system` at (0, x, y).
void ClassicalStart(const MechanicalSystem& system, const Vector& x, const Vector& y,
                    Vector* lambda, Vector* ydot) {
  MultiplierOptions options;
  options.formulation = Formulation::kClassical;
  MechanicalRhs rhs(system, options);
  Vector state(2 * x.size()), state_dot(2 * x.size());
  state << x, y;
  rhs.BeginStep(0.0, state.data(), 1e-5);
  rhs.Evaluate(0.0, state.data(), state_dot.data());
  *lambda = rhs.lambda();
  *ydot = state_dot.tail(x.size());
}

// ---------------------------------------------------------------------------------------------
// Andrews' squeezing mechanism.

// The collection's start is consistent (P(q0) ≈ 0; V = C q̇0 = 0 since q̇0 = 0), and dlm's
// classical multiplier and acceleration there equal −λ0 and q̈0 of the collection to 1e-8
// relative: a check of the transcription of M, f and g (the values are the collection's own,
// computed from the same equations).
TEST(Andrews, StartIsConsistentAndMatchesTheCollectionsAccelerationAndMultiplier) {
  const Andrews model;
  const Vector q0 = Eigen::Map<const Vector>(kAndrewsQ0.data(), 7);
  const Vector v0 = Vector::Zero(7);
  Vector P(6);
  model.Constraint(0.0, q0, P);
  Vector lambda, qddot;
  ClassicalStart(model, q0, v0, &lambda, &qddot);
  const Vector lambda_ref = -Eigen::Map<const Vector>(kAndrewsLambda0Collection.data(), 6);
  const Vector qddot_ref = Eigen::Map<const Vector>(kAndrewsQddot0.data(), 7);
  const double e_lambda = RelativeError(lambda, lambda_ref);
  const double e_qddot = RelativeError(qddot, qddot_ref);
  std::cout.precision(6);
  std::cout << "andrews start: max |P(q0)| = " << P.cwiseAbs().maxCoeff()
            << "; lambda(0) = " << lambda.transpose() << " (relative error vs -lambda0 " << e_lambda
            << "); qddot(0) relative error vs qddot0 " << e_qddot << "\n";
  EXPECT_LT(P.cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT(e_lambda, 1e-8);
  EXPECT_LT(e_qddot, 1e-8);
}

// Andrews' energy identity defect D = max_t |E(t) − E(0) − mom (β(t) − β(0))| along a dlm run
// on [0, 0.03] is a global error of an order-4 method: halving h divides it by about 16.
TEST(Andrews, EnergyIdentityDefectConvergesAtOrderFour) {
  const Andrews model;
  const double mom = model.parameters().mom;
  auto defect = [&](double h, double* energy_scale) {
    const Trajectory run = RunRk4("andrews", {}, h, 0.03);
    const double e0 = model.Energy(run.x[0], run.y[0]), beta0 = run.x[0][0];
    double worst = 0.0;
    *energy_scale = 0.0;
    for (size_t k = 0; k < run.x.size(); ++k) {
      const double e = model.Energy(run.x[k], run.y[k]);
      *energy_scale = std::max(*energy_scale, std::abs(e));
      worst = std::max(worst, std::abs(e - e0 - mom * (run.x[k][0] - beta0)));
    }
    return worst;
  };
  double scale = 0.0;
  const double d1 = defect(1e-5, &scale), d2 = defect(5e-6, &scale), d3 = defect(2.5e-6, &scale);
  std::cout << "andrews rk4: energy identity defect (max |E| " << scale << ") h=1e-5 " << d1
            << ", 5e-6 " << d2 << ", 2.5e-6 " << d3 << "; quotients " << d1 / d2 << ", " << d2 / d3
            << " (order 4: 16)\n";
  EXPECT_GT(d1 / d2, 0.7 * 16);
  EXPECT_LT(d1 / d2, 1.4 * 16);
  EXPECT_GT(d2 / d3, 0.7 * 16);
  EXPECT_LT(d2 / d3, 1.4 * 16);
}

// Self-convergence: with x_h the positions at the outputs (every 1e-3 s) of a run at step h,
// ‖x_h − x_{h/2}‖ / ‖x_{h/2} − x_{h/4}‖ ≈ 16 for an order-4 method; the constraint residuals
// stay at the per-step level O(h⁵).
TEST(Andrews, SelfConvergesAtOrderFour) {
  const Trajectory a = RunRk4("andrews", {}, 1e-5, 0.03, 1e-3);
  const Trajectory b = RunRk4("andrews", {}, 5e-6, 0.03, 1e-3);
  const Trajectory c = RunRk4("andrews", {}, 2.5e-6, 0.03, 1e-3);
  const double d1 = MaxPositionDifference(a, b), d2 = MaxPositionDifference(b, c);
  std::cout << "andrews rk4: max |x_h - x_h/2| at h=1e-5 " << d1 << ", at 5e-6 " << d2
            << ", quotient " << d1 / d2 << " (order 4: 16); max |P| " << a.max_P << ", " << b.max_P
            << ", " << c.max_P << "; beta(0.03) = " << c.x.back()[0] << "\n";
  EXPECT_GT(d1 / d2, 0.7 * 16);
  EXPECT_LT(d1 / d2, 1.4 * 16);
  EXPECT_LT(c.max_P, a.max_P);
}

// ---------------------------------------------------------------------------------------------
// The car axis.

// The collection's start is consistent at position and velocity level (P = V = 0 to round-off),
// and its λ(0) = 0 is what the classical multiplier gives there (the springs are at rest length
// and gravity alone is compatible with both constraints at t = 0).
TEST(CarAxis, StartIsConsistent) {
  const ProblemInstance p = MakeProblem(FindProblem("caraxis"), {});
  const MechanicalSystem& s = *p.mechanical;
  Vector P(2), d(2), lambda, ydot;
  Matrix C(2, 4);
  s.Constraint(0.0, p.x0, P);
  s.ConstraintJacobian(0.0, p.x0, C);
  s.ConstraintTimeTerm(0.0, p.x0, d);
  const Vector V = C * p.y0 - d;
  ClassicalStart(s, p.x0, p.y0, &lambda, &ydot);
  std::cout << "caraxis start: max |P| " << P.cwiseAbs().maxCoeff() << ", max |V| "
            << V.cwiseAbs().maxCoeff() << ", lambda(0) = " << lambda.transpose() << "\n";
  EXPECT_LT(P.cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT(V.cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT(lambda.cwiseAbs().maxCoeff(), 1e-15);
}

// Self-convergence on [0, 3] (outputs every 0.01): quotient ≈ 16 (order 4) per halving.
TEST(CarAxis, SelfConvergesAtOrderFour) {
  const Trajectory a = RunRk4("caraxis", {}, 2e-3, 3.0, 0.01);
  const Trajectory b = RunRk4("caraxis", {}, 1e-3, 3.0, 0.01);
  const Trajectory c = RunRk4("caraxis", {}, 5e-4, 3.0, 0.01);
  const double d1 = MaxPositionDifference(a, b), d2 = MaxPositionDifference(b, c);
  std::cout << "caraxis rk4: max |x_h - x_h/2| at h=2e-3 " << d1 << ", at 1e-3 " << d2
            << ", quotient " << d1 / d2 << " (order 4: 16); x(3) = " << c.x.back().transpose()
            << "\n";
  EXPECT_GT(d1 / d2, 0.7 * 16);
  EXPECT_LT(d1 / d2, 1.4 * 16);
}

// The residuals stay bounded over [0, 3]: the largest |P| and |V| over [2, 3] are no larger than
// a few times those over [0, 1] (no accumulation), and the classical multiplier, which lets them
// accumulate, ends far above.
TEST(CarAxis, ConstraintsStayBounded) {
  const Trajectory run = RunRk4("caraxis", {}, 1e-3, 3.0);
  const Trajectory classical = RunRk4("caraxis", {}, 1e-3, 3.0, 0.0, Formulation::kClassical);
  const ProblemInstance p = MakeProblem(FindProblem("caraxis"), {});
  auto window = [&](const Trajectory& r, double t0, double t1, double* max_P, double* max_V) {
    *max_P = *max_V = 0.0;
    Vector P(2), d(2);
    Matrix C(2, 4);
    for (size_t k = 0; k < r.t.size(); ++k) {
      if (r.t[k] < t0 || r.t[k] > t1) continue;
      p.mechanical->Constraint(r.t[k], r.x[k], P);
      p.mechanical->ConstraintJacobian(r.t[k], r.x[k], C);
      p.mechanical->ConstraintTimeTerm(r.t[k], r.x[k], d);
      *max_P = std::max(*max_P, P.cwiseAbs().maxCoeff());
      *max_V = std::max(*max_V, (C * r.y[k] - d).cwiseAbs().maxCoeff());
    }
  };
  double P01, V01, P23, V23, Pc, Vc;
  window(run, 0.0, 1.0, &P01, &V01);
  window(run, 2.0, 3.0, &P23, &V23);
  window(classical, 2.0, 3.0, &Pc, &Vc);
  std::cout << "caraxis rk4 h=1e-3: max |P| on [0,1] " << P01 << ", on [2,3] " << P23
            << "; max |V| on [0,1] " << V01 << ", on [2,3] " << V23 << "; classical on [2,3]: |P| "
            << Pc << ", |V| " << Vc << "\n";
  EXPECT_LT(P23, 3.0 * P01);
  EXPECT_LT(V23, 3.0 * V01);
  EXPECT_LT(P23, 1e-9);
  EXPECT_GT(Pc, 10.0 * P23);
}

// ---------------------------------------------------------------------------------------------
// The N-link chain.

// The hand-written C, d = 0 and Ċy against finite differences of P, at a bent configuration
// with arbitrary velocities (N = 5).
TEST(Chain, HandWrittenDerivativesMatchFiniteDifferences) {
  const Chain chain(5, 1.0, 1.0, 9.81);
  Vector x(10), y(10);
  for (int i = 0; i < 10; ++i) {
    x[i] = std::sin(1.3 * i + 0.4) + 0.1 * i;
    y[i] = std::cos(0.7 * i - 0.2);
  }
  const DerivativeReport report = CheckDerivatives(chain, 0.0, x, y);
  std::cout << "chain N=5 derivative check:\n" << report.ToString() << "\n";
  EXPECT_TRUE(report.ok(1e-6));
}

// The energy error max_t |E(t) − E(0)| for N = 10 on [0, 2]: order 4 (quotient ≈ 16).
TEST(Chain, EnergyErrorConvergesAtOrderFour) {
  const Chain chain(10, 1.0, 1.0, 9.81);
  auto energy_error = [&](double h, double* max_P) {
    const Trajectory run = RunRk4("chain", {}, h, 2.0);
    const double e0 = chain.Energy(run.x[0], run.y[0]);
    double worst = 0.0;
    for (size_t k = 0; k < run.x.size(); ++k) {
      worst = std::max(worst, std::abs(chain.Energy(run.x[k], run.y[k]) - e0));
    }
    *max_P = run.max_P;
    return worst;
  };
  double P1, P2, P3;
  const double e1 = energy_error(2e-3, &P1), e2 = energy_error(1e-3, &P2),
               e3 = energy_error(5e-4, &P3);
  std::cout << "chain N=10 rk4: energy error h=2e-3 " << e1 << ", 1e-3 " << e2 << ", 5e-4 " << e3
            << "; quotients " << e1 / e2 << ", " << e2 / e3 << " (order 4: 16); max |P| " << P1
            << ", " << P2 << ", " << P3 << "\n";
  EXPECT_GT(e2 / e3, 0.7 * 16);
  EXPECT_LT(e2 / e3, 1.4 * 16);
  EXPECT_LT(P3, P2);
}

// The chain in absolute link angles θⱼ from the downward vertical (minimal coordinates), from
// its kinetic and potential energy: with pᵢ = l Σ_{j≤i} (sin θⱼ, −cos θⱼ) and c_jk = m (N −
// max(j,k)) (0-based: the number of masses beyond both links),
//   T = ½ Σ_jk M_jk θ̇ⱼ θ̇ₖ,  M_jk = c_jk l² cos(θⱼ − θₖ),  V = −m g l Σⱼ (N − j) cos θⱼ
//   Σₖ M_jk θ̈ₖ = −Σₖ c_jk l² sin(θⱼ − θₖ) θ̇ₖ² − m g l (N − j) sin θⱼ
// Fills the positions p(θ) (2N).
void AnglesToPositions(const Vector& theta, double l, Vector* p) {
  const int n = static_cast<int>(theta.size());
  p->resize(2 * n);
  double px = 0.0, py = 0.0;
  for (int j = 0; j < n; ++j) {
    px += l * std::sin(theta[j]);
    py -= l * std::cos(theta[j]);
    (*p)[2 * j] = px;
    (*p)[2 * j + 1] = py;
  }
}

// The angle ODE's right-hand side: state (θ, θ̇), 2N.
Vector AngleChainRhs(const Vector& s, double m, double l, double g) {
  const int n = static_cast<int>(s.size() / 2);
  const Vector th = s.head(n), w = s.tail(n);
  Matrix M(n, n);
  Vector rhs(n);
  for (int j = 0; j < n; ++j) {
    rhs[j] = -m * g * l * (n - j) * std::sin(th[j]);
    for (int k = 0; k < n; ++k) {
      const double c = m * (n - std::max(j, k)) * l * l;
      M(j, k) = c * std::cos(th[j] - th[k]);
      rhs[j] -= c * std::sin(th[j] - th[k]) * w[k] * w[k];
    }
  }
  Vector ds(2 * n);
  ds << w, M.ldlt().solve(rhs);
  return ds;
}

// Positions of the angle formulation at the times k·dt_out, k = 0 … K, by classical RK4 at step
// h (a plain loop, nothing of dlm).
std::vector<Vector> AngleChainPositions(int n, double theta0, double h, double dt_out, int K) {
  const double m = 1.0, l = 1.0, g = 9.81;
  Vector s = Vector::Zero(2 * n);
  s.head(n).setConstant(theta0);
  const long per_output = std::lround(dt_out / h);
  std::vector<Vector> out;
  Vector p;
  AnglesToPositions(s.head(n), l, &p);
  out.push_back(p);
  for (int k = 1; k <= K; ++k) {
    for (long i = 0; i < per_output; ++i) {
      const Vector k1 = AngleChainRhs(s, m, l, g);
      const Vector k2 = AngleChainRhs(s + 0.5 * h * k1, m, l, g);
      const Vector k3 = AngleChainRhs(s + 0.5 * h * k2, m, l, g);
      const Vector k4 = AngleChainRhs(s + h * k3, m, l, g);
      s += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    AnglesToPositions(s.head(n), l, &p);
    out.push_back(p);
  }
  return out;
}

// N = 3 on [0, 2] (outputs every 0.05): dlm (Cartesian, 3 constraints) at h against the angle
// formulation at h_ref = 1e-4. dlm's own error at h, estimated by Richardson from the runs at h
// and h/2 as (16/15) |x_h − x_{h/2}|, must match its distance from the angle solution to within
// a factor 1.5, and the error must fall at order 4 (quotient ≈ 16); the reference's own error
// (its distance from a run at 2 h_ref) is far below.
TEST(Chain, AgreesWithTheAngleFormulation) {
  const int n = 3, K = 40;
  const double dt_out = 0.05, theta0 = M_PI / 4;
  const std::vector<Vector> ref = AngleChainPositions(n, theta0, 1e-4, dt_out, K);
  const std::vector<Vector> ref2 = AngleChainPositions(n, theta0, 2e-4, dt_out, K);
  double ref_error = 0.0;
  for (int k = 0; k <= K; ++k) {
    ref_error = std::max(ref_error, (ref[k] - ref2[k]).cwiseAbs().maxCoeff());
  }
  const ParameterValues params = {{"links", n}};
  auto error = [&](const Trajectory& run) {
    EXPECT_EQ(run.x.size(), ref.size());
    double worst = 0.0;
    for (size_t k = 0; k < std::min(run.x.size(), ref.size()); ++k) {
      worst = std::max(worst, (run.x[k] - ref[k]).cwiseAbs().maxCoeff());
    }
    return worst;
  };
  const Trajectory a = RunRk4("chain", params, 5e-3, 2.0, dt_out);
  const Trajectory b = RunRk4("chain", params, 2.5e-3, 2.0, dt_out);
  const Trajectory c = RunRk4("chain", params, 1.25e-3, 2.0, dt_out);
  const double ea = error(a), eb = error(b), ec = error(c);
  const double richardson = 16.0 / 15.0 * MaxPositionDifference(a, b);
  std::cout << "chain N=3 vs angle formulation (rk4 at 1e-4, own error " << ref_error
            << "): dlm rk4 error h=5e-3 " << ea << " (Richardson estimate " << richardson
            << "), 2.5e-3 " << eb << ", 1.25e-3 " << ec << "; quotients " << ea / eb << ", "
            << eb / ec << " (order 4: 16)\n";
  EXPECT_LT(ref_error, 0.01 * ec);
  EXPECT_LT(ea, 1.5 * richardson);
  EXPECT_GT(ea, richardson / 1.5);
  EXPECT_GT(ea / eb, 0.7 * 16);
  EXPECT_LT(ea / eb, 1.4 * 16);
  EXPECT_GT(eb / ec, 0.7 * 16);
  EXPECT_LT(eb / ec, 1.4 * 16);
}

// ---------------------------------------------------------------------------------------------
// The driven slider-crank.

// Positions are fixed by the constraints alone (zero degrees of freedom, C square): with X = M⁻¹
// the position equation becomes ẋ = y + X Cᵀ μ = C⁻¹ (d − P_n/h), the exact kinematic velocity
// with the pull-back of the step start's residual, so that each step's O(h⁵) error is removed by
// the next step instead of being carried on. The position error of rk4 is therefore the per-step
// error: it falls at order 5 (quotient ≈ 32 per halving), not at the global order 4 (16).
// Measured at h = 0.05, 0.025, 0.0125 (at h = 1e-3 it is already at round-off, 1e-14).
TEST(SliderCrank, FollowsTheExactKinematics) {
  const ProblemInstance p = MakeProblem(FindProblem("slider-crank"), {});
  const auto& model = static_cast<const SliderCrank&>(*p.mechanical);
  auto errors = [&](double h, double* slider, double* all) {
    const Trajectory run = RunRk4("slider-crank", {}, h, 2.0);
    *slider = *all = 0.0;
    Vector x(5), y(5);
    for (size_t k = 0; k < run.t.size(); ++k) {
      *slider = std::max(*slider, std::abs(run.x[k][4] - model.SliderPosition(run.t[k])));
      model.ExactState(run.t[k], x, y);
      *all = std::max(*all, (run.x[k] - x).cwiseAbs().maxCoeff());
    }
  };
  double s[3], a[3];
  const double h[3] = {0.05, 0.025, 0.0125};
  for (int i = 0; i < 3; ++i) errors(h[i], &s[i], &a[i]);
  std::cout << "slider-crank rk4 on [0,2], max |s - s_exact|: h=0.05 " << s[0] << ", 0.025 " << s[1]
            << ", 0.0125 " << s[2] << " (quotients " << s[0] / s[1] << ", " << s[1] / s[2]
            << "); all positions " << a[0] << ", " << a[1] << ", " << a[2] << " (quotients "
            << a[0] / a[1] << ", " << a[1] / a[2] << "); per-step order 5 predicts 32\n";
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(s[i] / s[i + 1], 0.7 * 32) << "h = " << h[i];
    EXPECT_LT(s[i] / s[i + 1], 1.4 * 32) << "h = " << h[i];
    EXPECT_GT(a[i] / a[i + 1], 0.7 * 32) << "h = " << h[i];
    EXPECT_LT(a[i] / a[i + 1], 1.4 * 32) << "h = " << h[i];
  }
  EXPECT_LT(s[2], 1e-9);
}

// The driving constraint does work: E(T) − E(0) = ∫₀ᵀ λ₅ ω dt (the driving torque λ₅, sign as in
// docs/method.md), over a quarter turn (T = 0.25, where E has changed; over a half turn the gain is
// zero by symmetry). The integral by the composite Simpson rule over the outputs at every step;
// the measured difference (about 6e-11 of a gain of 1.2) is the quadrature's and the run's
// error, while a wrong sign or factor of λ₅ would be of the order of the gain itself.
TEST(SliderCrank, DrivingTorqueDoesTheWork) {
  const ProblemInstance p = MakeProblem(FindProblem("slider-crank"), {});
  const auto& model = static_cast<const SliderCrank&>(*p.mechanical);
  const double h = 1e-3;
  const Trajectory run = RunRk4("slider-crank", {}, h, 0.25);
  const size_t n = run.t.size() - 1;  // even number of intervals
  ASSERT_EQ(n % 2, 0u);
  double work = 0.0, max_power = 0.0;
  for (size_t k = 0; k <= n; ++k) {
    const double w = (k == 0 || k == n) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
    const double power = run.lambda[k][4] * model.omega();
    work += w * power;
    max_power = std::max(max_power, std::abs(power));
  }
  work *= h / 3.0;
  const double gain = model.Energy(run.x[n], run.y[n]) - model.Energy(run.x[0], run.y[0]);
  std::cout << "slider-crank rk4 h=1e-3 on [0,0.25]: E(T) - E(0) = " << gain
            << ", work of the drive " << work << " (difference " << gain - work << ", max |power| "
            << max_power << ")\n";
  EXPECT_LT(std::abs(gain - work), 1e-8 * max_power);
}

}  // namespace
}  // namespace dlm

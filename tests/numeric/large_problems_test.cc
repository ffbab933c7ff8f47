// SPDX-License-Identifier: BSD-3-Clause
// Correctness of the large sparse benchmark problems chain3d and net (docs/problems.md §2,
// variants): hand-written derivatives against finite differences, consistent starts, energy
// conservation at order 4 with rk4 (discrete multiplier), the sparse path (SparseMechanicalRhs,
// which Simulate takes for these models since they declare their structure) against the dense
// MechanicalRhs on the same model, the planar invariance of the 3D chain, and a net of K = 100
// (19,800 constraints) through every sparse back end. Every test prints what it measured.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>
#include <string>
#include <vector>

#include "dlm/derivative_check.h"
#include "dlm/internal/mechanical_rhs.h"
#include "dlm/internal/sparse_mechanical_rhs.h"
#include "drivers/simulation.h"
#include "problems/chain.h"
#include "problems/chain3d.h"
#include "problems/net.h"
#include "problems/problem_registry.h"
#include "support/recorded_run.h"

namespace dlm {
namespace {

using testing::Trajectory;

// Runs `problem` with rk4 at step h on [0, t_end], output every `output_every` (0: every step),
// discrete multiplier, sparse back end `kind`.
Trajectory RunRk4(const std::string& problem, const ParameterValues& parameters, double h,
                  double t_end, double output_every = 0.0,
                  LinearSolverKind kind = LinearSolverKind::kAuto) {
  SimulationRequest request = testing::Rk4Request(problem, parameters, h, t_end, output_every);
  request.multipliers.linear_solver.kind = kind;
  return testing::Record(request);
}

// max_t |E(t) − E(0)| along a run, for a model with Energy(x, y).
template <typename Model>
double MaxEnergyError(const Model& model, const Trajectory& run) {
  const double e0 = model.Energy(run.x[0], run.y[0]);
  double worst = 0.0;
  for (size_t k = 0; k < run.x.size(); ++k) {
    worst = std::max(worst, std::abs(model.Energy(run.x[k], run.y[k]) - e0));
  }
  return worst;
}

// A smooth, arbitrary vector of size n (for off-manifold states).
Vector Wiggle(int n, double a, double b, double scale) {
  Vector v(n);
  for (int i = 0; i < n; ++i) v[i] = scale * std::sin(a * i + b);
  return v;
}

// ---------------------------------------------------------------------------------------------
// Hand-written derivatives and consistent starts.

// C, d = 0 and Ċy against finite differences of P at bent configurations with arbitrary
// velocities: chain3d with N = 5, the net with K = 3 (both corner rods and loops included).
TEST(LargeProblems, HandWrittenDerivativesMatchFiniteDifferences) {
  const Chain3d chain(5, 1.0, 1.0, 9.81);
  const Vector xc = chain.StraightStart(M_PI / 4) + Wiggle(15, 1.3, 0.4, 0.3);
  const DerivativeReport rc = CheckDerivatives(chain, 0.0, xc, Wiggle(15, 0.7, -0.2, 1.0));
  const Net net(3, 1.0, 1.0, 9.81);
  const Vector xn = net.FlatStart() + Wiggle(24, 1.1, 0.3, 0.3);
  const DerivativeReport rn = CheckDerivatives(net, 0.0, xn, Wiggle(24, 0.9, 0.5, 1.0));
  std::cout << "chain3d N=5 derivative check:\n"
            << rc.ToString() << "\nnet K=3 derivative check:\n"
            << rn.ToString() << "\n";
  EXPECT_TRUE(rc.ok(1e-6));
  EXPECT_TRUE(rn.ok(1e-6));
}

// max |P| and max |V| = |C y| of a problem's start, with the dense C.
void StartResiduals(const std::string& name, const ParameterValues& parameters, double* P_max,
                    double* V_max) {
  const ProblemInstance p = MakeProblem(FindProblem(name), parameters);
  const MechanicalSystem& s = *p.mechanical;
  Vector P(s.nc());
  Matrix C(s.nc(), s.nq());
  s.Constraint(0.0, p.x0, P);
  s.ConstraintJacobian(0.0, p.x0, C);
  *P_max = P.cwiseAbs().maxCoeff();
  *V_max = (C * p.y0).cwiseAbs().maxCoeff();
}

// The registry's starts satisfy P = 0 and V = C y = 0 to round-off: chain3d (also with an
// out-of-plane start velocity) and the flat net at rest.
TEST(LargeProblems, StartsAreConsistent) {
  double Pc, Vc, Pz, Vz, Pn, Vn;
  StartResiduals("chain3d", {}, &Pc, &Vc);
  StartResiduals("chain3d", {{"vz0", 0.5}}, &Pz, &Vz);
  StartResiduals("net", {}, &Pn, &Vn);
  std::cout << "starts: chain3d N=10 max |P| " << Pc << ", |V| " << Vc << "; with vz0 = 0.5 |P| "
            << Pz << ", |V| " << Vz << "; net K=10 |P| " << Pn << ", |V| " << Vn << "\n";
  for (double r : {Pc, Vc, Pz, Vz, Pn, Vn}) EXPECT_LT(r, 1e-13);
}

// ---------------------------------------------------------------------------------------------
// Energy conservation.

// chain3d, N = 10, vz0 = 0.5 (a genuinely 3D motion), on [0, 2]: max |E − E(0)| falls at
// order 4 (quotient ≈ 16 per halving of h).
TEST(LargeProblems, Chain3dEnergyErrorConvergesAtOrderFour) {
  const Chain3d chain(10, 1.0, 1.0, 9.81);
  const ParameterValues params = {{"vz0", 0.5}};
  const Trajectory a = RunRk4("chain3d", params, 2e-3, 2.0);
  const Trajectory b = RunRk4("chain3d", params, 1e-3, 2.0);
  const Trajectory c = RunRk4("chain3d", params, 5e-4, 2.0);
  const double e1 = MaxEnergyError(chain, a), e2 = MaxEnergyError(chain, b),
               e3 = MaxEnergyError(chain, c);
  std::cout << "chain3d N=10 vz0=0.5 rk4: energy error h=2e-3 " << e1 << ", 1e-3 " << e2
            << ", 5e-4 " << e3 << "; quotients " << e1 / e2 << ", " << e2 / e3
            << " (order 4: 16); max |P| " << a.max_P << ", " << b.max_P << ", " << c.max_P
            << "\n";
  EXPECT_GT(e2 / e3, 0.7 * 16);
  EXPECT_LT(e2 / e3, 1.4 * 16);
  EXPECT_LT(c.max_P, b.max_P);
}

// The net, K = 5 (40 constraints), falling from flat on [0, 0.5]: max |E − E(0)| falls at order
// 4. (Later, near t ≈ 0.5 … 1, the free corner whips round and the error jumps by orders of
// magnitude — at h = 2e-3 to 0.19 by t = 1 — and rk4's usable step shrinks as K grows: K = 20
// fails on [0, 2] at h = 5e-3 and needs h ≤ 2.5e-3.)
constexpr double kNetH = 2e-3;

TEST(LargeProblems, NetEnergyErrorConvergesAtOrderFour) {
  const Net net(5, 1.0, 1.0, 9.81);
  const ParameterValues params = {{"K", 5}};
  const Trajectory a = RunRk4("net", params, kNetH, 0.5);
  const Trajectory b = RunRk4("net", params, kNetH / 2, 0.5);
  const Trajectory c = RunRk4("net", params, kNetH / 4, 0.5);
  const double e1 = MaxEnergyError(net, a), e2 = MaxEnergyError(net, b),
               e3 = MaxEnergyError(net, c);
  std::cout << "net K=5 rk4 on [0,0.5]: energy error h=" << kNetH << " " << e1 << ", h/2 " << e2
            << ", h/4 " << e3 << "; quotients " << e1 / e2 << ", " << e2 / e3
            << " (order 4: 16); max |P| " << a.max_P << ", " << b.max_P << ", " << c.max_P
            << "; lowest point z(0.5) = " << c.x.back()(Eigen::seqN(2, 24, 3)).minCoeff()
            << "\n";
  EXPECT_GT(e2 / e3, 0.7 * 16);
  EXPECT_LT(e2 / e3, 1.4 * 16);
}

// ---------------------------------------------------------------------------------------------
// The sparse path against the dense one.

// One Evaluate of SparseMechanicalRhs (back end `kind`) and of MechanicalRhs on the same model
// at the same off-manifold state (P ≠ 0, V ≠ 0), discrete multiplier with h = 1e-2: the largest
// difference of ẋ, ẏ, λ and μ relative to their size.
double SparseDenseDifference(const MechanicalSystem& model, const Vector& x, const Vector& y,
                             LinearSolverKind kind) {
  MultiplierOptions options;
  options.linear_solver.kind = kind;
  MechanicalRhs dense(model, options);
  SparseMechanicalRhs sparse(model, options);
  const int n = model.nq();
  Vector state(2 * n), dot_dense(2 * n), dot_sparse(2 * n);
  state << x, y;
  dense.BeginStep(0.0, state.data(), 1e-2);
  sparse.BeginStep(0.0, state.data(), 1e-2);
  dense.Evaluate(0.0, state.data(), dot_dense.data());
  sparse.Evaluate(0.0, state.data(), dot_sparse.data());
  auto rel = [](const Vector& a, const Vector& b) {
    return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
  };
  return std::max({rel(dot_sparse, dot_dense), rel(sparse.lambda(), dense.lambda()),
                   rel(sparse.mu(), dense.mu())});
}

TEST(LargeProblems, SparsePathAgreesWithDense) {
  const Chain3d chain(6, 1.0, 1.0, 9.81);
  const Vector xc = chain.StraightStart(M_PI / 4) + Wiggle(18, 1.3, 0.4, 0.05);
  const Vector yc = Wiggle(18, 0.7, -0.2, 1.0);
  const Net net(4, 1.0, 1.0, 9.81);
  const Vector xn = net.FlatStart() + Wiggle(45, 1.1, 0.3, 0.05);
  const Vector yn = Wiggle(45, 0.9, 0.5, 1.0);
  std::cout << "sparse vs dense, one evaluation off the manifold (relative difference):";
  for (LinearSolverKind kind : {LinearSolverKind::kKlu, LinearSolverKind::kCholesky,
                                LinearSolverKind::kBanded, LinearSolverKind::kAuto}) {
    if (!SpdSolver::IsAvailable(kind)) continue;
    const double dc = SparseDenseDifference(chain, xc, yc, kind);
    const double dn = SparseDenseDifference(net, xn, yn, kind);
    std::cout << " " << ToString(kind) << ": chain3d N=6 " << dc << ", net K=4 " << dn << ";";
    EXPECT_LT(dc, 1e-12) << ToString(kind);
    EXPECT_LT(dn, 1e-12) << ToString(kind);
  }
  std::cout << "\n";
}

// ---------------------------------------------------------------------------------------------
// The 3D chain's plane.

// With vz0 = 0 nothing pushes the masses out of the x₁-x₂ plane: x₃ ≡ 0 along the run (to
// round-off; in fact exactly) and the in-plane motion is that of the planar chain; with
// vz0 = 0.5 the chain leaves the plane. N = 10, rk4 h = 1e-3 on [0, 1].
TEST(LargeProblems, Chain3dStaysInThePlaneUnlessPushedOut) {
  const Trajectory planar = RunRk4("chain3d", {}, 1e-3, 1.0, 0.01);
  const Trajectory chain2d = RunRk4("chain", {}, 1e-3, 1.0, 0.01);
  const Trajectory pushed = RunRk4("chain3d", {{"vz0", 0.5}}, 1e-3, 1.0, 0.01);
  double z_planar = 0.0, z_pushed = 0.0, vs_2d = 0.0;
  for (size_t k = 0; k < planar.x.size(); ++k) {
    for (int i = 0; i < 10; ++i) {
      z_planar = std::max(z_planar, std::abs(planar.x[k][3 * i + 2]));
      z_pushed = std::max(z_pushed, std::abs(pushed.x[k][3 * i + 2]));
      vs_2d = std::max({vs_2d, std::abs(planar.x[k][3 * i] - chain2d.x[k][2 * i]),
                        std::abs(planar.x[k][3 * i + 1] - chain2d.x[k][2 * i + 1])});
    }
  }
  std::cout << "chain3d N=10 rk4 h=1e-3 on [0,1]: vz0=0 max |x3| " << z_planar
            << ", max in-plane difference from the planar chain " << vs_2d << "; vz0=0.5 max |x3| "
            << z_pushed << "\n";
  EXPECT_LT(z_planar, 1e-14);
  EXPECT_LT(vs_2d, 1e-10);
  EXPECT_GT(z_pushed, 0.1);
}

// ---------------------------------------------------------------------------------------------
// Size.

// A net of K = 100 (9,999 free points, 19,800 constraints) takes 10 rk4 steps of h = 1e-3 with
// each sparse back end; the violations stay at round-off level.
TEST(LargeProblems, Net100RunsWithEverySparseBackEnd) {
  const ParameterValues params = {{"K", 100}};
  std::cout << "net K=100 (19800 constraints), 10 rk4 steps of 1e-3:";
  for (LinearSolverKind kind : {LinearSolverKind::kKlu, LinearSolverKind::kCholesky,
                                LinearSolverKind::kBanded, LinearSolverKind::kAuto}) {
    if (!SpdSolver::IsAvailable(kind)) {
      std::cout << " " << ToString(kind) << " not built;";
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    const Trajectory run = RunRk4("net", params, 1e-3, 1e-2, 0.0, kind);
    const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << " " << ToString(kind) << ": max |P| " << run.max_P << ", |V| " << run.max_V
              << ", " << seconds << " s (cpu " << cpu << " s);";
    EXPECT_EQ(run.summary.steps, 10);
    EXPECT_LT(run.max_P, 1e-12);
    EXPECT_LT(run.max_V, 1e-11);
  }
  std::cout << "\n";
}

// chain3d with 10⁶ links (3·10⁶ positions): construction, pattern and one rk4 step run in O(N)
// time and memory. (S = C M⁻¹ Cᵀ is tridiagonal with condition ~N², so |V| after the step is
// round-off amplified by it, about 1e-6.)
TEST(LargeProblems, Chain3dMillionLinksTakesAStep) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  const Trajectory run = RunRk4("chain3d", {{"links", 1e6}}, 1e-3, 1e-3);
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "chain3d N=1e6, one rk4 step of 1e-3: max |P| " << run.max_P << ", |V| "
            << run.max_V << ", " << seconds << " s (cpu " << cpu << " s)\n";
  EXPECT_EQ(run.summary.steps, 1);
  EXPECT_LT(run.max_P, 1e-9);
  EXPECT_LT(run.max_V, 1e-4);
}

}  // namespace
}  // namespace dlm

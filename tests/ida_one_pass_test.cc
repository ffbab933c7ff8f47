// SPDX-License-Identifier: BSD-3-Clause
// The IDA baseline evaluates the model as dlm does: its residual from ONE
// MechanicalSystem::Evaluate pass (no time-term pass for scleronomic constraints) equals the
// residual from the per-quantity members (Mass, Forces, Constraint, ConstraintJacobian,
// ConstraintTimeTerm, called one by one) to round-off on every mechanical problem of the
// registry and every formulation; the models' analytic second-order terms (EvaluateTangents)
// equal central differences of their first-order members; and the analytic Newton matrix IDA is
// given equals the one with difference quotients.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "baselines/ida_baseline.h"
#include "dlm/error.h"
#include "problems/problem_registry.h"

namespace dlm {
namespace {

const IdaFormulation kFormulations[] = {IdaFormulation::kIndex3, IdaFormulation::kIndex2,
                                        IdaFormulation::kGgl};

// A model seen through its per-quantity members only: MechanicalSystem's default Evaluate
// calls them one by one, IsRheonomic() is the default true (d is always evaluated), and no
// structure or tangents are declared.
class PerQuantity final : public MechanicalSystem {
 public:
  explicit PerQuantity(const MechanicalSystem& m) : m_(m) {}
  int nq() const override { return m_.nq(); }
  int nc() const override { return m_.nc(); }
  int nv() const override { return m_.nv(); }
  void Mass(double t, ConstVectorRef x, MatrixRef M) const override { m_.Mass(t, x, M); }
  bool HasConstantMass() const override { return m_.HasConstantMass(); }
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override {
    m_.Forces(t, x, y, f);
  }
  void Constraint(double t, ConstVectorRef x, VectorRef P) const override {
    m_.Constraint(t, x, P);
  }
  void ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const override {
    m_.ConstraintJacobian(t, x, C);
  }
  void ConstraintTimeTerm(double t, ConstVectorRef x, VectorRef d) const override {
    m_.ConstraintTimeTerm(t, x, d);
  }
  void AccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y, VectorRef a) const override {
    m_.AccelerationTerm(t, x, y, a);
  }
  void VelocityConstraintMatrix(double t, ConstVectorRef x, MatrixRef A) const override {
    m_.VelocityConstraintMatrix(t, x, A);
  }
  void VelocityConstraintRhs(double t, ConstVectorRef x, VectorRef b) const override {
    m_.VelocityConstraintRhs(t, x, b);
  }
  void VelocityAccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y,
                                VectorRef a) const override {
    m_.VelocityAccelerationTerm(t, x, y, a);
  }

 private:
  const MechanicalSystem& m_;
};

// A point off the start, every component of u and u̇ moved (so no term vanishes at rest).
void GenericPoint(IdaBaseline& ida, const ProblemInstance& p, Vector* u, Vector* u_dot) {
  const int nu = ida.state_size();
  *u = Vector::Zero(nu);
  *u_dot = Vector::Zero(nu);
  try {
    ida.StartValues(0.0, p.x0, p.y0, *u, *u_dot);
  } catch (const Error&) {  // no classical multiplier at a singular start: any point will do
    u->head(p.x0.size()) = p.x0;
    u->segment(p.x0.size(), p.y0.size()) = p.y0;
  }
  for (int i = 0; i < nu; ++i) {
    (*u)[i] += 0.03 * std::sin(1.7 * i + 0.4);
    (*u_dot)[i] += 0.05 * std::cos(0.8 * i + 0.3);
  }
}

// Every mechanical problem of the registry (default parameters; the chains short), every
// formulation, dense and declared-sparsity paths: F(one pass) = F(per quantity) to 1e-13 of
// max(1, |F|∞) at t = 0.37 (the rheonomic models' time terms nonzero there). Measured:
// ≤ 3e-15 (the one-pass models share sines and cosines by the addition formulas).
TEST(IdaOnePassTest, ResidualEqualsPerQuantityResidualOnEveryProblem) {
  int checked = 0;
  for (const ProblemSpec& spec : Problems()) {
    ParameterValues params;
    for (const auto& parameter : spec.parameters) {
      if (parameter.name == "links" || parameter.name == "N" || parameter.name == "K") {
        params[parameter.name] = 3;
      }
    }
    const ProblemInstance problem = MakeProblem(spec, params);
    if (!problem.is_mechanical()) continue;
    const MechanicalSystem& model = *problem.mechanical;
    // More constraints than positions (redundant ones): no IDA formulation takes them.
    if (model.nc() + model.nv() > model.nq()) continue;
    const PerQuantity per_quantity(model);
    for (IdaFormulation f : kFormulations) {
      for (bool declared : {false, true}) {
        if (declared && !(model.HasSparseJacobian() && model.MassBlockSize() > 0)) continue;
        IdaOptions o;
        o.formulation = f;
        o.use_declared_sparsity = declared;
        o.project_start = false;
        IdaBaseline one_pass(model, o);
        IdaOptions dense = o;
        dense.use_declared_sparsity = false;
        IdaBaseline reference(per_quantity, dense);
        Vector u, u_dot;
        GenericPoint(reference, problem, &u, &u_dot);
        Vector F(one_pass.state_size()), F_ref(reference.state_size());
        one_pass.Residual(0.37, u.data(), u_dot.data(), F.data());
        reference.Residual(0.37, u.data(), u_dot.data(), F_ref.data());
        const double scale = std::max(1.0, F_ref.cwiseAbs().maxCoeff());
        const double difference = (F - F_ref).cwiseAbs().maxCoeff();
        std::printf("%-20s %-10s %-6s rheonomic %d: max |F - F_per_quantity| = %.1e (|F| %.1e)\n",
                    spec.name.c_str(), ToString(f), declared ? "sparse" : "dense",
                    model.IsRheonomic() ? 1 : 0, difference, scale);
        EXPECT_LE(difference, 1e-13 * scale) << spec.name << " " << ToString(f);
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 30);  // ten or more mechanical problems, three formulations
}

// Central differences of g(x) (n entries) along each x_k, δ = 1e-6 max(1, |x_k|).
template <class Fn>
Matrix CentralDifferences(const Vector& x, int rows, Fn&& g) {
  Matrix J(rows, x.size());
  Vector xp = x, gp(rows), gm(rows);
  for (int k = 0; k < x.size(); ++k) {
    const double delta = 1e-6 * std::max(1.0, std::abs(x[k]));
    xp[k] = x[k] + delta;
    g(xp, gp);
    xp[k] = x[k] - delta;
    g(xp, gm);
    xp[k] = x[k];
    J.col(k) = (gp - gm) / (2.0 * delta);
  }
  return J;
}

// For every model that declares tangents (HasTangents): K = ∂(M a − f)/∂x, ∂f/∂y,
// H = ∂(Cᵀw)/∂x and G = ∂(C y − d)/∂x against central differences of Mass, Forces,
// ConstraintJacobian and ConstraintTimeTerm at a generic point, to 1e-7 of the larger of
// the block's magnitude and 1. Measured: ≤ 1e-9.
TEST(IdaOnePassTest, ModelTangentsMatchCentralDifferences) {
  int checked = 0;
  for (const ProblemSpec& spec : Problems()) {
    const ProblemInstance problem = MakeProblem(spec, {});
    if (!problem.is_mechanical() || !problem.mechanical->HasTangents()) continue;
    const MechanicalSystem& m = *problem.mechanical;
    const int n = m.nq(), nc = m.nc();
    const double t = 0.37;
    Vector x = problem.x0, y = problem.y0, a(n), w(nc);
    for (int i = 0; i < n; ++i) {
      x[i] += 0.02 * std::sin(1.1 * i + 0.5);
      y[i] += 3.0 * std::cos(0.7 * i + 0.2);
      a[i] = 50.0 * std::sin(0.3 * i + 1.0);
    }
    for (int r = 0; r < nc; ++r) w[r] = 7.0 * std::cos(1.3 * r + 0.1);
    Matrix K(n, n), f_y(n, n), H(n, n), G(nc, n);
    TangentOutputs out;
    out.a = a.data();
    out.w = w.data();
    out.K = K.data();
    out.f_y = f_y.data();
    out.H = H.data();
    out.G = G.data();
    m.EvaluateTangents(t, x, y, out);
    Matrix M(n, n), C(nc, n);
    Vector f(n), d(nc);
    const Matrix K_cd = CentralDifferences(x, n, [&](const Vector& xs, Vector& g) {
      m.Mass(t, xs, M);
      m.Forces(t, xs, y, f);
      g = M * a - f;
    });
    const Matrix f_y_cd =
        CentralDifferences(y, n, [&](const Vector& ys, Vector& g) { m.Forces(t, x, ys, g); });
    const Matrix H_cd = CentralDifferences(x, n, [&](const Vector& xs, Vector& g) {
      m.ConstraintJacobian(t, xs, C);
      g = C.transpose() * w;
    });
    const Matrix G_cd = CentralDifferences(x, nc, [&](const Vector& xs, Vector& g) {
      m.ConstraintJacobian(t, xs, C);
      m.ConstraintTimeTerm(t, xs, d);
      g = C * y - d;
    });
    const std::pair<const char*, std::pair<const Matrix*, const Matrix*>> blocks[] = {
        {"K", {&K, &K_cd}}, {"f_y", {&f_y, &f_y_cd}}, {"H", {&H, &H_cd}}, {"G", {&G, &G_cd}}};
    for (const auto& [name, pair] : blocks) {
      const double scale = std::max(1.0, pair.second->cwiseAbs().maxCoeff());
      const double difference = (*pair.first - *pair.second).cwiseAbs().maxCoeff();
      std::printf("%-10s %-3s max |analytic - central| = %.1e (|block| %.1e)\n", spec.name.c_str(),
                  name, difference, scale);
      EXPECT_LE(difference, 1e-7 * scale) << spec.name << " " << name;
    }
    ++checked;
  }
  EXPECT_GE(checked, 2);  // the pendulum and Andrews' mechanism
}

// The Newton matrix IDA is given, analytic (the model's tangents) against the grouped forward
// differences of the one-pass residual (analytic_jacobian = false), at a generic point, for the
// models with tangents and every formulation: equal to 1e-6 of max |J| (forward differences err
// by O(√u) relative). Measured: ≤ 1e-7.
TEST(IdaOnePassTest, AnalyticNewtonMatrixMatchesDifferenceQuotients) {
  for (const char* name : {"pendulum", "andrews"}) {
    const ProblemInstance problem = MakeProblem(FindProblem(name), {});
    for (IdaFormulation f : kFormulations) {
      IdaOptions o;
      o.formulation = f;
      IdaBaseline analytic(*problem.mechanical, o);
      o.analytic_jacobian = false;
      IdaBaseline quotients(*problem.mechanical, o);
      ASSERT_TRUE(analytic.uses_analytic_jacobian()) << name;
      ASSERT_FALSE(quotients.uses_analytic_jacobian()) << name;
      Vector u, u_dot;
      GenericPoint(analytic, problem, &u, &u_dot);
      const double cj = 2e3;
      const Matrix J = analytic.GeneratedJacobian(0.0, cj, u, u_dot);
      const Matrix J_dq = quotients.GeneratedJacobian(0.0, cj, u, u_dot);
      const double scale = J_dq.cwiseAbs().maxCoeff();
      const double difference = (J - J_dq).cwiseAbs().maxCoeff();
      std::printf("%-9s %-10s max |J_analytic - J_dq| / max |J| = %.1e, groups %d | %d\n", name,
                  ToString(f), difference / scale, analytic.stats().jacobian_groups,
                  quotients.stats().jacobian_groups);
      EXPECT_LE(difference, 1e-6 * scale) << name << " " << ToString(f);
      EXPECT_EQ(analytic.stats().jacobian_groups, 0) << "no difference quotients";
    }
  }
}

}  // namespace
}  // namespace dlm

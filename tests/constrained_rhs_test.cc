// SPDX-License-Identifier: BSD-3-Clause
// The core's entry point MakeConstrainedRhs (constrained_rhs.h) and the free-motion function of
// every SteppedRhs: the dense or sparse path chosen from the model; user weightings on a
// structured model take the dense path (and an explicit sparse back end with them is refused
// with a message); a free motion equal to the model's own gives the model's derivative to
// round-off on the dense path, the generic sparse path and the fused sweeps, moves ẋ by what
// it adds to it, reports its failures, and allocates nothing per evaluation.
#include "dlm/constrained_rhs.h"

#include <gtest/gtest.h>

#include <iostream>
#include <string>

#include "dlm/internal/dense_cholesky.h"
#include "dlm/error.h"
#include "dlm/internal/mechanical_rhs.h"
#include "problems/chain.h"
#include "problems/double_pendulum.h"
#include "problems/problem_registry.h"
#include "support/allocation_counter.h"
#include "support/test_models.h"

namespace dlm {
namespace {

// The free motion (y, M⁻¹ (B + F)) computed from the model itself, with the dense mass, plus
// `x_shift` on every component of ẋ. Storage sized once: calls allocate nothing.
class ModelFreeMotion {
 public:
  ModelFreeMotion(const MechanicalSystem& model, double x_shift)
      : model_(model),
        x_shift_(x_shift),
        M_(model.nq(), model.nq()),
        f_(model.nq()),
        chol_(model.nq()) {}
  int operator()(double t, const double* state, double* state_dot) {
    const int n = model_.nq();
    Eigen::Map<const Vector> x(state, n), y(state + n, n);
    model_.Mass(t, x, M_);
    model_.Forces(t, x, y, f_);
    if (!chol_.Factorize(M_)) return -1;
    chol_.SolveInPlace(f_);
    Eigen::Map<Vector>(state_dot + n, n) = f_;
    Eigen::Map<Vector>(state_dot, n) = y.array() + x_shift_;
    return 0;
  }

 private:
  const MechanicalSystem& model_;
  const double x_shift_;
  Matrix M_;
  Vector f_;
  DenseCholesky chol_;
};

// One evaluation at a state off the manifold after a perturbed step start.
Vector EvaluateOnce(SteppedRhs& rhs, const Vector& state) {
  Vector dot = Vector::Zero(state.size());
  const Vector start = state * 1.001;
  rhs.BeginStep(0.1, start.data(), 0.02);
  rhs.Evaluate(0.11, state.data(), dot.data());
  return dot;
}

Vector PendulumState() {
  Vector s(8);
  s << 0.9, -0.3, 1.4, -0.9, 0.2, 0.5, -0.4, 1.1;
  return s;
}

Vector ChainState(const Chain& chain) {
  Vector x0 = chain.StraightStart(0.6);
  Vector s(2 * x0.size());
  for (Eigen::Index i = 0; i < x0.size(); ++i) {
    s[i] = x0[i] + 0.01 * std::sin(3.0 * i);
    s[x0.size() + i] = std::cos(1.7 * i);
  }
  return s;
}

TEST(MakeConstrainedRhs, ChoosesDenseOrSparseFromTheModel) {
  DoublePendulum pendulum(1.0, 2.0, 1.0, 0.7, 9.81);
  testing::DenseAsSparse structured(pendulum);
  const MultiplierOptions o;
  EXPECT_EQ(MakeConstrainedRhs(pendulum, o)->LinearSolverDescription(), "dense");
  const std::string sparse = MakeConstrainedRhs(structured, o)->LinearSolverDescription();
  std::cout << "structured model: " << sparse << "\n";
  EXPECT_NE(sparse, "dense");  // "dense (…reason…)" is the sparse path's dense back end
  MultiplierOptions klu = o;
  klu.linear_solver.kind = LinearSolverKind::kKlu;
  EXPECT_EQ(MakeConstrainedRhs(structured, klu)->LinearSolverDescription().rfind("klu", 0), 0u);
  EXPECT_THROW(MakeConstrainedRhs(pendulum, klu), Error);
}

TEST(MakeConstrainedRhs, UserWeightingsOnAStructuredModelTakeTheDensePath) {
  DoublePendulum pendulum(1.0, 2.0, 1.0, 0.7, 9.81);
  testing::DenseAsSparse structured(pendulum);
  MultiplierOptions o;
  o.x_weight = Weighting::kUser;
  o.x_matrix = [](double, ConstVectorRef x, MatrixRef W) {
    W.setIdentity();
    W.diagonal().array() += 0.5 * x.array().square();  // SPD, state-dependent
  };
  auto rhs = MakeConstrainedRhs(structured, o);
  EXPECT_EQ(rhs->LinearSolverDescription(), "dense");
  MechanicalRhs reference(pendulum, o);
  const Vector state = PendulumState();
  const Vector a = EvaluateOnce(*rhs, state), b = EvaluateOnce(reference, state);
  const double diff = (a - b).cwiseAbs().maxCoeff();
  std::cout << "user X through MakeConstrainedRhs vs MechanicalRhs: " << diff << "\n";
  EXPECT_EQ(diff, 0.0);  // the same class on the same equations

  o.linear_solver.kind = LinearSolverKind::kKlu;
  try {
    MakeConstrainedRhs(structured, o);
    ADD_FAILURE() << "klu with a user weighting was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ReturnCode::kIllInput);
    EXPECT_NE(std::string(e.what()).find("user weighting"), std::string::npos) << e.what();
  }
}

struct FreeMotionCase {
  std::string name;
  const MechanicalSystem* model;
  MultiplierOptions options;
  Vector state;
};

// A02 with 4 cranks (a sparse constant, banded mass: the augmented path [M Jᵀ; J 0]), its start.
const ProblemInstance& FourBar() {
  static const ProblemInstance instance =
      MakeProblem(FindProblem("n-four-bar"), ParameterValues{{"N", 4.0}});
  return instance;
}

// Every path: dense, the generic sparse path (X = Y and X ≠ Y, KLU), the fused sweeps (banded
// on a chain, W = M⁻¹ and W = I), the augmented system of a sparse mass (KLU), for the discrete
// formulation and Baumgarte.
std::vector<FreeMotionCase> FreeMotionCases(const MechanicalSystem& pendulum,
                                            const MechanicalSystem& structured,
                                            const Chain& chain) {
  std::vector<FreeMotionCase> cases;
  {
    const ProblemInstance& bar = FourBar();
    Vector state(2 * bar.x0.size());
    state << bar.x0, bar.y0;
    MultiplierOptions klu;
    klu.linear_solver.kind = LinearSolverKind::kKlu;
    cases.push_back({"n-four-bar augmented", bar.mechanical.get(), klu, state});
  }
  for (Formulation f : {Formulation::kDiscrete, Formulation::kBaumgarte}) {
    MultiplierOptions o;
    o.formulation = f;
    o.alpha = 2.0;
    o.beta = 3.0;
    const std::string fname = ToString(f);
    cases.push_back({"dense " + fname, &pendulum, o, PendulumState()});
    MultiplierOptions klu = o;
    klu.linear_solver.kind = LinearSolverKind::kKlu;
    cases.push_back({"sparse klu " + fname, &structured, klu, PendulumState()});
    klu.x_weight = Weighting::kIdentity;
    cases.push_back({"sparse klu X = I " + fname, &structured, klu, PendulumState()});
  }
  for (Weighting w : {Weighting::kInverseMass, Weighting::kIdentity}) {
    MultiplierOptions banded;
    banded.linear_solver.kind = LinearSolverKind::kBanded;
    banded.x_weight = banded.y_weight = w;
    cases.push_back(
        {std::string("chain sweeps W = ") + ToString(w), &chain, banded, ChainState(chain)});
  }
  return cases;
}

TEST(FreeMotion, EqualToTheModelsOwnOnEveryPath) {
  DoublePendulum pendulum(1.0, 2.0, 1.0, 0.7, 9.81);
  testing::DenseAsSparse structured(pendulum);
  Chain chain(30, 2.5, 0.8, 9.81);  // m ≠ 1: M⁻¹ and I differ
  for (const FreeMotionCase& c : FreeMotionCases(pendulum, structured, chain)) {
    auto plain = MakeConstrainedRhs(*c.model, c.options);
    auto with_free = MakeConstrainedRhs(*c.model, c.options);
    if (c.name.rfind("chain", 0) == 0) {
      EXPECT_NE(with_free->LinearSolverDescription().find("fused"), std::string::npos)
          << with_free->LinearSolverDescription();
    }
    with_free->set_free_motion(ModelFreeMotion(*c.model, 0.0));
    EXPECT_TRUE(with_free->has_free_motion());
    const Vector a = EvaluateOnce(*plain, c.state), b = EvaluateOnce(*with_free, c.state);
    const double scale = std::max(1.0, a.cwiseAbs().maxCoeff());
    const double diff = (a - b).cwiseAbs().maxCoeff() / scale;
    const double dl = (plain->lambda() - with_free->lambda()).cwiseAbs().maxCoeff() /
                      std::max(1.0, plain->lambda().cwiseAbs().maxCoeff());
    std::cout << c.name << " (" << with_free->LinearSolverDescription()
              << "): free motion vs model |Δ| " << diff << ", |Δλ| " << dl << "\n";
    EXPECT_LT(diff, 1e-12) << c.name;
    EXPECT_LT(dl, 1e-11) << c.name;

    // ẋ moves by what the free motion adds to it; ẏ does not see it (λ depends on y, not ẋ).
    auto shifted = MakeConstrainedRhs(*c.model, c.options);
    shifted->set_free_motion(ModelFreeMotion(*c.model, 0.25));
    const Vector s = EvaluateOnce(*shifted, c.state);
    const int n = static_cast<int>(c.state.size()) / 2;
    const double dx = ((s.head(n) - b.head(n)).array() - 0.25).abs().maxCoeff();
    const double dy = (s.tail(n) - b.tail(n)).cwiseAbs().maxCoeff() / scale;
    EXPECT_LT(dx, 1e-12) << c.name;
    EXPECT_LT(dy, 1e-12) << c.name;

    // An empty function restores the model's forces.
    with_free->set_free_motion(nullptr);
    EXPECT_FALSE(with_free->has_free_motion());
    EXPECT_LT((EvaluateOnce(*with_free, c.state) - a).cwiseAbs().maxCoeff() / scale, 1e-15);
  }
}

TEST(FreeMotion, FailuresAreReportedWithTheirKind) {
  DoublePendulum pendulum(1.0, 2.0, 1.0, 0.7, 9.81);
  testing::DenseAsSparse structured(pendulum);
  Chain chain(30, 2.5, 0.8, 9.81);
  for (const FreeMotionCase& c : FreeMotionCases(pendulum, structured, chain)) {
    for (int code : {1, -2}) {
      auto rhs = MakeConstrainedRhs(*c.model, c.options);
      rhs->set_free_motion([code](double, const double*, double*) { return code; });
      try {
        EvaluateOnce(*rhs, c.state);
        ADD_FAILURE() << c.name << ": a failing free motion was not reported";
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), code > 0 ? ReturnCode::kRecoverable : ReturnCode::kCallbackFailed);
        EXPECT_NE(std::string(e.what()).find("returned " + std::to_string(code)), std::string::npos)
            << e.what();
      }
    }
  }
}

TEST(FreeMotion, FirstOrderSystemsTakeItToo) {
  testing::CircleFlow flow;  // G ≠ I, not symmetric
  auto plain = MakeConstrainedRhs(flow, MultiplierOptions());
  auto with_free = MakeConstrainedRhs(flow, MultiplierOptions());
  using testing::CircleFlow;
  with_free->set_free_motion([](double, const double* x, double* x_dot) {
    x_dot[0] = -CircleFlow::kOmega * x[1] + CircleFlow::kA * x[0];  // G⁻¹ (B + F): the field
    x_dot[1] = CircleFlow::kOmega * x[0] + CircleFlow::kA * x[1];
    return 0;
  });
  Vector state(flow.nx());
  state.setLinSpaced(0.3, 1.1);
  const Vector a = EvaluateOnce(*plain, state), b = EvaluateOnce(*with_free, state);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-14);
}

#ifndef DLM_NO_ALLOCATION_COUNTER
TEST(FreeMotion, EvaluationsAllocateNothing) {
  DoublePendulum pendulum(1.0, 2.0, 1.0, 0.7, 9.81);
  testing::DenseAsSparse structured(pendulum);
  Chain chain(30, 2.5, 0.8, 9.81);
  for (const FreeMotionCase& c : FreeMotionCases(pendulum, structured, chain)) {
    auto rhs = MakeConstrainedRhs(*c.model, c.options);
    rhs->set_free_motion(ModelFreeMotion(*c.model, 0.0));
    Vector dot = Vector::Zero(c.state.size());
    rhs->BeginStep(0.0, c.state.data(), 0.01);
    rhs->Evaluate(0.0, c.state.data(), dot.data());  // warm-up
    const long allocations = testing::CountAllocations([&] {
      for (int i = 0; i < 5; ++i) {
        rhs->BeginStep(0.01 * i, c.state.data(), 0.01);
        rhs->Evaluate(0.01 * i, c.state.data(), dot.data());
      }
    });
    EXPECT_EQ(allocations, 0) << c.name;
  }
}
#endif

}  // namespace
}  // namespace dlm

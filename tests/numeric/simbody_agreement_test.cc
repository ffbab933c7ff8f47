// SPDX-License-Identifier: BSD-3-Clause
// Simbody and dlm integrate the same systems (comparisons/baselines/simbody_model.h): on the
// pendulum and on the 5-link chain, both Simbody forms (particles with Constraint::Rod, a tree
// of pin joints) at a tight accuracy agree with dlm (discrete multiplier, Verner 8(5,6) at rtol
// 1e-12) to 1e-8 in every position at every output time, through `dlm run`'s Simulate. Also:
// the pin form refuses a start off the constraints, the Cartesian form pulls it back, and the
// Simbody rows report steps, evaluations and wall seconds. Built only with DLM_WITH_SIMBODY.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "dlm/error.h"
#include "drivers/simulation.h"

namespace dlm {
namespace {

struct Outputs {
  std::vector<Vector> x;
  RunSummary summary;
};

Outputs Integrate(SimulationRequest request) {
  Outputs out;
  out.summary = Simulate(request, [&](const OutputRecord& r) { out.x.push_back(r.x); });
  return out;
}

SimulationRequest Request(const std::string& problem, double links, double t_end) {
  SimulationRequest r;
  r.problem = problem;
  if (problem == "chain") r.parameters["links"] = links;
  r.t_end = t_end;
  r.output_every = t_end / 4;
  return r;
}

// The largest position difference over the outputs.
double Distance(const Outputs& a, const Outputs& b) {
  EXPECT_EQ(a.x.size(), b.x.size());
  double d = 0.0;
  for (size_t k = 0; k < std::min(a.x.size(), b.x.size()); ++k) {
    d = std::max(d, (a.x[k] - b.x[k]).cwiseAbs().maxCoeff());
  }
  return d;
}

struct Case {
  const char* problem;
  double links;
  double t_end;
};

class SimbodyAgreement : public ::testing::TestWithParam<Case> {};

// "pendulum", "chain5": the test names of the cases.
std::string CaseName(const ::testing::TestParamInfo<Case>& c) {
  return std::string(c.param.problem) + (std::string(c.param.problem) == "chain" ? "5" : "");
}

TEST_P(SimbodyAgreement, BothFormsAgreeWithDlmTo1e8InPositions) {
  const Case c = GetParam();
  SimulationRequest dlm_request = Request(c.problem, c.links, c.t_end);
  dlm_request.stepping.method = "ARKODE_VERNER_8_5_6";
  dlm_request.stepping.h = 0.0;  // error control
  dlm_request.rtol = dlm_request.atol = 1e-12;
  const Outputs dlm = Integrate(dlm_request);
  ASSERT_TRUE(dlm.summary.ok()) << dlm.summary.message;
  ASSERT_EQ(dlm.x.size(), 5u);
  for (const char* solver : {"simbody-cartesian", "simbody-pin"}) {
    SimulationRequest request = Request(c.problem, c.links, c.t_end);
    request.solver = solver;
    request.rtol = 1e-11;
    const Outputs simbody = Integrate(request);
    ASSERT_TRUE(simbody.summary.ok()) << solver << ": " << simbody.summary.message;
    const double distance = Distance(simbody, dlm);
    std::cout << c.problem << " (" << dlm.x.front().size() / 2 << " bobs), " << solver
              << " at accuracy 1e-11: " << simbody.summary.steps << " steps, "
              << simbody.summary.rhs_evals << " realizations, max |x - x_dlm| over the outputs "
              << distance << ", max |P| " << simbody.summary.max_abs_P << "\n";
    EXPECT_LT(distance, 1e-8) << solver;
    EXPECT_GT(simbody.summary.steps, 0);
    EXPECT_GT(simbody.summary.rhs_evals, simbody.summary.steps);
    EXPECT_GT(simbody.summary.wall_seconds, 0.0);
    EXPECT_LT(simbody.summary.max_abs_P, 1e-8);
  }
}

INSTANTIATE_TEST_SUITE_P(Models, SimbodyAgreement,
                         ::testing::Values(Case{"pendulum", 1, 2.0}, Case{"chain", 5, 1.0}),
                         CaseName);

// CPodes is refused: libSimTKmath's bundled SUNDIALS functions would bind to dlm's SUNDIALS
// (docs/notes/simbody.md), so the request fails before any integration.
TEST(SimbodyAgreement, CpodesIsRefusedWithTheReason) {
  SimulationRequest request = Request("pendulum", 1, 2.0);
  request.solver = "simbody-pin";
  request.simbody_integrator = "cpodes";
  request.rtol = 1e-8;
  try {
    Integrate(request);
    ADD_FAILURE() << "cpodes was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ReturnCode::kIllInput);
    EXPECT_NE(std::string(e.what()).find("SUNDIALS"), std::string::npos) << e.what();
  }
}

// A start off the rod: the Cartesian form projects it (Simbody's initialize), the pin form
// cannot represent it and says so.
TEST(SimbodyAgreement, StartOffTheConstraints) {
  SimulationRequest request = Request("pendulum", 1, 0.5);
  request.rtol = 1e-8;
  Vector x0(2), y0(2);
  x0 << 1.01, 0.0;
  y0 << 0.0, 0.0;
  request.x0 = x0;
  request.y0 = y0;
  request.solver = "simbody-cartesian";
  const Outputs cartesian = Integrate(request);
  ASSERT_TRUE(cartesian.summary.ok()) << cartesian.summary.message;
  const double length = cartesian.x.back().norm();
  std::cout << "simbody-cartesian from |x0| = 1.01: |x(0.5)| = " << length << "\n";
  EXPECT_NEAR(length, 1.0, 1e-7);
  request.solver = "simbody-pin";
  try {
    Integrate(request);
    ADD_FAILURE() << "simbody-pin accepted a start off the rod";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ReturnCode::kIllInput);
    EXPECT_NE(std::string(e.what()).find("simbody-cartesian"), std::string::npos) << e.what();
  }
}

// Models Simbody does not have, and an absolute tolerance it does not take, are refused.
TEST(SimbodyAgreement, RefusesOtherModelsAndAtol) {
  SimulationRequest request = Request("andrews", 1, 0.01);
  request.solver = "simbody-pin";
  request.rtol = 1e-6;
  EXPECT_THROW(Integrate(request), Error);
  request = Request("pendulum", 1, 0.5);
  request.solver = "simbody-pin";
  request.rtol = 1e-6;
  request.atol = 1e-6;
  EXPECT_THROW(Integrate(request), Error);
}

}  // namespace
}  // namespace dlm

// SPDX-License-Identifier: BSD-3-Clause
// One run of a registered problem through Simulate (drivers/simulation.h) with every output
// kept: what the numerical tests of the benchmark and large problems look at.
#ifndef DLM_TESTS_SUPPORT_RECORDED_RUN_H_
#define DLM_TESTS_SUPPORT_RECORDED_RUN_H_

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "drivers/simulation.h"

namespace dlm {
namespace testing {

// The outputs of one run, and the largest residuals over them.
struct Trajectory {
  std::vector<double> t;
  std::vector<Vector> x, y, lambda;
  double max_P = 0.0;  // max over the outputs of ‖P‖∞
  double max_V = 0.0;  // max over the outputs of ‖V‖∞
  RunSummary summary;
};

// `problem` with rk4 at step h on [0, t_end], output every `output_every` (0: every step), the
// default multiplier options.
inline SimulationRequest Rk4Request(const std::string& problem, const ParameterValues& parameters,
                                    double h, double t_end, double output_every) {
  SimulationRequest request;
  request.problem = problem;
  request.parameters = parameters;
  request.stepping.method = "rk4";
  request.stepping.h = h;
  request.t_end = t_end;
  request.output_every = output_every;
  return request;
}

// Runs `request`, keeping every output; expects the run to succeed.
inline Trajectory Record(const SimulationRequest& request) {
  Trajectory out;
  out.summary = Simulate(request, [&](const OutputRecord& r) {
    out.t.push_back(r.t);
    out.x.push_back(r.x);
    out.y.push_back(r.y);
    out.lambda.push_back(r.lambda);
    if (r.P.size() > 0) out.max_P = std::max(out.max_P, r.P.cwiseAbs().maxCoeff());
    if (r.V.size() > 0) out.max_V = std::max(out.max_V, r.V.cwiseAbs().maxCoeff());
  });
  EXPECT_TRUE(out.summary.ok()) << request.problem << " h = " << request.stepping.h << ": "
                                << out.summary.message;
  return out;
}

}  // namespace testing
}  // namespace dlm

#endif  // DLM_TESTS_SUPPORT_RECORDED_RUN_H_

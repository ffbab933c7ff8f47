// SPDX-License-Identifier: BSD-3-Clause
// The experts' hand-written IDA programs (comparisons/experts/) are correct: at rtol = atol =
// 1e-6, index 2 and GGL, each runs to t_end and its end-point positions are within a stated
// level (pendulum 1e-3, measured 2.8e-4; Andrews 1e-4, measured 1e-5) of the reference `dlm
// compare` uses (the pendulum's exact libration; for Andrews cvode-projection at rtol 1e-12), in
// `dlm compare`'s measure max_i |x_i − x_ref,i| / max(1, max_i |x_ref,i|). Their time is `dlm bench
// experts`' business, not asserted here.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "drivers/compare_runs.h"
#include "drivers/compare_setup.h"
#include "problems/pendulum_exact.h"

namespace dlm {
namespace {

// The "key value" lines of one run of `command`.
std::map<std::string, std::string> Run(const std::string& command) {
  std::map<std::string, std::string> fields;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return fields;
  char buffer[1024];
  while (fgets(buffer, sizeof buffer, pipe)) {
    std::string line(buffer);
    if (!line.empty() && line.back() == '\n') line.pop_back();
    const size_t space = line.find(' ');
    if (space != std::string::npos) fields[line.substr(0, space)] = line.substr(space + 1);
  }
  fields["exit"] = std::to_string(pclose(pipe));
  return fields;
}

double EndError(const std::string& x_end, const Vector& ref) {
  std::istringstream in(x_end);
  std::vector<double> x;
  for (double v; in >> v;) x.push_back(v);
  if (x.size() != static_cast<size_t>(ref.size())) return NAN;
  double worst = 0.0;
  for (size_t i = 0; i < x.size(); ++i) worst = std::max(worst, std::abs(x[i] - ref[i]));
  return worst / std::max(1.0, ref.cwiseAbs().maxCoeff());
}

void CheckProgram(const std::string& program, const Vector& ref, double level) {
  for (const char* variant : {"", " --ggl"}) {
    const std::map<std::string, std::string> f =
        Run("'" + program + "' --rtol 1e-6" + variant + " 2>&1");
    ASSERT_EQ(f.at("exit"), "0") << program << variant;
    ASSERT_EQ(f.at("status"), "ok") << program << variant;
    const double error = EndError(f.at("x_end"), ref);
    std::printf("%s%s at rtol 1e-6: %s steps, end-point position error %.2e (level %.0e)\n",
                program.c_str(), variant, f.at("steps").c_str(), error, level);
    EXPECT_LE(error, level) << program << variant;
    EXPECT_GT(std::stol(f.at("steps")), 10);
  }
}

TEST(ExpertPrograms, PendulumEndPointWithinLevelOfExactLibration) {
  Vector x0(2), y0 = Vector::Zero(2);
  x0 << 1.0, 0.0;
  const PendulumExact exact(9.8, 1.0, x0, y0);
  // Ten seconds, five periods: the global error at rtol 1e-6 is some hundred times rtol.
  CheckProgram(EXPERT_IDA_PENDULUM, exact.At(10.0).x, 1e-3);
}

TEST(ExpertPrograms, AndrewsEndPointWithinLevelOfCompareReference) {
  const ProblemSetup setup = SetupFor("andrews", {}, false);
  const RunResult a = RunOnce(setup, {"cvode-projection", "projection", "bdf-newton", "rtol", {}},
                              1e-12, Scales(), 1e-14);
  ASSERT_TRUE(a.summary.ok()) << a.summary.message;
  CheckProgram(EXPERT_IDA_ANDREWS, a.grid.x.back(), 1e-4);
}

}  // namespace
}  // namespace dlm

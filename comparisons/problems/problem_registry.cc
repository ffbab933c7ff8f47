// SPDX-License-Identifier: BSD-3-Clause
// The registry of benchmark problems.
#include "problems/problem_registry.h"

#include <cmath>
#include <sstream>

#include "dlm/error.h"
#include "problems/andrews.h"
#include "problems/caraxis.h"
#include "problems/chain.h"
#include "problems/chain3d.h"
#include "problems/circle_flow.h"
#include "problems/double_pendulum.h"
#include "problems/inclined_line.h"
#include "problems/knife_edge.h"
#include "problems/n_four_bar.h"
#include "problems/net.h"
#include "problems/pendulum.h"
#include "problems/rotating_wire.h"
#include "problems/slider_crank.h"

namespace dlm {

const std::vector<ProblemSpec>& Problems() {
  static const std::vector<ProblemSpec> problems = {
      PendulumProblem(),     DoublePendulumProblem(), InclinedLineProblem(),
      RotatingWireProblem(), KnifeEdgeProblem(),      CircleFlowProblem(),
      ChainProblem(),        AndrewsProblem(),        CarAxisProblem(),
      SliderCrankProblem(),   Chain3dProblem(),        NetProblem(),
      NFourBarProblem(),      RedundantFourBarProblem()};
  return problems;
}

const ProblemSpec& FindProblem(const std::string& name) {
  for (const ProblemSpec& p : Problems()) {
    if (p.name == name) return p;
  }
  std::ostringstream os;
  os << "unknown problem '" << name << "'; valid problems:";
  for (const ProblemSpec& p : Problems()) os << ' ' << p.name;
  throw Error(ReturnCode::kIllInput, os.str());
}

ProblemInstance MakeProblem(const ProblemSpec& spec, const ParameterValues& overrides) {
  ParameterValues values;
  for (const ParameterSpec& p : spec.parameters) values[p.name] = p.default_value;
  for (const auto& [name, value] : overrides) {
    if (values.count(name) == 0) {
      std::ostringstream os;
      os << "problem '" << spec.name << "' has no parameter '" << name << "'; its parameters:";
      for (const ParameterSpec& p : spec.parameters) os << ' ' << p.name;
      throw Error(ReturnCode::kIllInput, os.str());
    }
    if (!std::isfinite(value)) {
      std::ostringstream os;
      os << "parameter '" << name << "' of problem '" << spec.name << "' is " << value
         << "; it must be finite";
      throw Error(ReturnCode::kIllInput, os.str());
    }
    values[name] = value;
  }
  return spec.make(values);
}

}  // namespace dlm

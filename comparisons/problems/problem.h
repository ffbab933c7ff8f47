// SPDX-License-Identifier: BSD-3-Clause
// A benchmark problem as the drivers see it: a named, self-describing factory of a mechanical
// model with its default start values and parameters (docs/problems.md; docs/style.md "Problems
// are small self-describing types").
#ifndef DLM_COMPARISONS_PROBLEMS_PROBLEM_H_
#define DLM_COMPARISONS_PROBLEMS_PROBLEM_H_

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "dlm/first_order_system.h"
#include "dlm/mechanical_system.h"
#include "dlm/multiplier_options.h"
#include "dlm/stepped_rhs.h"

namespace dlm {

// One named parameter of a problem, with its default and its meaning (units included).
struct ParameterSpec {
  std::string name;
  double default_value;
  std::string meaning;
};

using ParameterValues = std::map<std::string, double>;

// A model built for given parameters, with its default start at t = 0. Exactly one of the
// two models is set: a mechanical system (state x, y) or a first-order one (state x; y0 empty).
struct ProblemInstance {
  std::unique_ptr<MechanicalSystem> mechanical;
  std::unique_ptr<FirstOrderSystem> first_order;
  Vector x0;
  Vector y0;

  bool is_mechanical() const { return mechanical != nullptr; }
  // The start state: (x0, y0) for a mechanical system, x0 for a first-order one; checks sizes
  // and finiteness (Error(kIllInput) naming the component).
  Vector StartState(const Vector& x0, const Vector& y0) const;
  // The stepping RHS of the model (MechanicalRhs or FirstOrderRhs); the instance must outlive it.
  std::unique_ptr<SteppedRhs> MakeRhs(const MultiplierOptions& options) const;
};

struct ProblemSpec {
  std::string name;         // as given to --problem
  std::string description;  // one paragraph: equations, state order, start, reference
  std::vector<ParameterSpec> parameters;
  // Builds the model; `values` holds every parameter (defaults filled in).
  std::function<ProblemInstance(const ParameterValues& values)> make;
};

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_PROBLEM_H_

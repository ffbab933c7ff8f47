// A benchmark problem as the drivers see it: a named, self-describing factory of a mechanical
// model with its default start values and parameters (shared problems.md; style.md "Problems
// are small self-describing types").
#ifndef DLM_COMPARISONS_PROBLEMS_PROBLEM_H_
#define DLM_COMPARISONS_PROBLEMS_PROBLEM_H_

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "dlm/mechanical_system.h"

namespace dlm {

// One named parameter of a problem, with its default and its meaning (units included).
struct ParameterSpec {
  std::string name;
  double default_value;
  std::string meaning;
};

using ParameterValues = std::map<std::string, double>;

// A model built for given parameters, with its default start (x0, y0) at t = 0.
struct ProblemInstance {
  std::unique_ptr<MechanicalSystem> system;
  Vector x0;
  Vector y0;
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

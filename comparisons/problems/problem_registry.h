// SPDX-License-Identifier: BSD-3-Clause
// The problems that `dlm run --problem NAME` knows, by name.
#ifndef DLM_COMPARISONS_PROBLEMS_PROBLEM_REGISTRY_H_
#define DLM_COMPARISONS_PROBLEMS_PROBLEM_REGISTRY_H_

#include <string>
#include <vector>

#include "problems/problem.h"

namespace dlm {

// Every registered problem, in the order `--list-problems` shows them.
const std::vector<ProblemSpec>& Problems();

// The problem called `name`; throws Error(kIllInput) listing the valid names otherwise.
const ProblemSpec& FindProblem(const std::string& name);

// Builds `spec` with its defaults overridden by `overrides`; throws Error(kIllInput) for a
// parameter the problem does not have (listing the ones it has) or a non-finite value.
ProblemInstance MakeProblem(const ProblemSpec& spec, const ParameterValues& overrides);

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_PROBLEM_REGISTRY_H_

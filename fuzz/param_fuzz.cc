// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target: the number parsing behind --param NAME=VALUE (ParseParam) and the
// parameter check of the problem registry (MakeProblem) for the problems without a size
// parameter. The input is the flag's text. Expected failures are dlm::Error of kind kIllInput;
// a parsed value must be finite, and any other exception, crash or sanitizer report is a finding.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "apps/cli/param_parse.h"
#include "dlm/error.h"
#include "problems/problem_registry.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::pair<std::string, double> parsed;
  try {
    parsed = dlm::ParseParam(text);
  } catch (const dlm::Error& e) {
    if (e.code() != dlm::ReturnCode::kIllInput) std::abort();
    return 0;
  }
  if (!std::isfinite(parsed.second)) std::abort();
  // Every problem whose parameters do not set its size, with this one override.
  for (const char* name : {"pendulum", "double-pendulum", "slider-crank", "andrews"}) {
    try {
      dlm::MakeProblem(dlm::FindProblem(name), {parsed});
    } catch (const dlm::Error& e) {
      if (e.code() != dlm::ReturnCode::kIllInput) std::abort();
    }
  }
  return 0;
}

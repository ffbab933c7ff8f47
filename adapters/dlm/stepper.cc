// SPDX-License-Identifier: BSD-3-Clause
// The stepper seam: names, options and the factory of dlm's steppers.
#include "dlm/stepper.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dlm/internal/cvode_adams_driver.h"
#include "dlm/internal/erk_adaptive_driver.h"
#include "dlm/internal/erk_fixed_step_driver.h"

namespace dlm {
namespace {

constexpr StepperKind kKinds[] = {StepperKind::kErkFixed, StepperKind::kErkAdaptive,
                                  StepperKind::kCvodeAdams, StepperKind::kCvodeBdf};

FixedStepOptions FixedOf(const StepperOptions& o) {
  FixedStepOptions f;
  f.method = o.method;
  f.h = o.h;
  f.growth = o.growth;
  return f;
}

// The driver options of the error-controlled kinds: their defaults with the seam's tolerances.
template <typename DriverOptions>
DriverOptions WithTolerances(const StepperOptions& o, DriverOptions d) {
  d.rtol = o.rtol;
  d.atol = o.atol;
  return d;
}

AdaptiveStepOptions AdaptiveOf(const StepperOptions& o) {
  AdaptiveStepOptions a = WithTolerances(o, AdaptiveStepOptions());
  a.method = o.method;
  return a;
}

CvodeAdamsOptions CvodeAdamsOf(const StepperOptions& o) {
  CvodeAdamsOptions c = WithTolerances(o, CvodeAdamsOptions());
  c.max_order = o.max_order;
  c.bdf = o.kind == StepperKind::kCvodeBdf;
  c.linear_solver = o.linear_solver;
  return c;
}

}  // namespace

const char* ToString(StepperKind kind) {
  switch (kind) {
    case StepperKind::kErkFixed:
      return "erk-fixed";
    case StepperKind::kErkAdaptive:
      return "erk-adaptive";
    case StepperKind::kCvodeAdams:
      return "cvode-adams";
    case StepperKind::kCvodeBdf:
      return "cvode-bdf";
  }
  return "?";
}

bool FromString(const std::string& name, StepperKind* kind) {
  for (StepperKind k : kKinds) {
    if (name == ToString(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
}

std::vector<std::string> StepperKindNames() {
  std::vector<std::string> names;
  for (StepperKind k : kKinds) names.emplace_back(ToString(k));
  return names;
}

bool StepperOptions::IsValid(std::string* why) const {
  switch (kind) {
    case StepperKind::kErkFixed:
      return FixedOf(*this).IsValid(why);
    case StepperKind::kErkAdaptive:
      return AdaptiveOf(*this).IsValid(why);
    case StepperKind::kCvodeAdams:
    case StepperKind::kCvodeBdf:
      return CvodeAdamsOf(*this).IsValid(why);
  }
  *why = "unknown stepper kind";
  return false;
}

std::unique_ptr<Stepper> MakeStepper(SteppedRhs* rhs, const StepperOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw Error(ReturnCode::kIllInput, std::string(ToString(options.kind)) + ": " + why);
  }
  switch (options.kind) {
    case StepperKind::kErkFixed:
      return std::make_unique<ErkFixedStepDriver>(rhs, FixedOf(options));
    case StepperKind::kErkAdaptive:
      return std::make_unique<ErkAdaptiveDriver>(rhs, AdaptiveOf(options));
    case StepperKind::kCvodeAdams:
    case StepperKind::kCvodeBdf:
      return std::make_unique<CvodeAdamsDriver>(rhs, CvodeAdamsOf(options));
  }
  throw Error(ReturnCode::kIllInput, "unknown stepper kind");
}

long WholeMultiple(double value, double h, const char* value_name, const char* h_name) {
  const double ratio = value / h;
  const double rounded = std::round(ratio);
  if (!std::isfinite(ratio) || rounded < 1.0 ||
      std::abs(ratio - rounded) > 1e-9 * std::max(1.0, rounded)) {
    std::ostringstream os;
    os.precision(17);
    os << value_name << " " << value << " is not a positive whole multiple of " << h_name << " "
       << h << " (ratio " << ratio << "); choose " << value_name << " = k * " << h_name
       << " for an integer k >= 1";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  return static_cast<long>(rounded);
}

}  // namespace dlm

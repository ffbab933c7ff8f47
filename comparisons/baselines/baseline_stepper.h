// SPDX-License-Identifier: BSD-3-Clause
// The IDA, CVODE-projection and ERK-projection baselines behind dlm's stepper seam
// (adapters/dlm/stepper.h): a thin adapter that constructs IdaBaseline, CvodeProjection or
// ErkProjection with their own options and forwards Run, so that `dlm run`, the conformance
// suite and the comparisons set a baseline up and run it like any stepper. The state is (x, y) as for dlm's mechanical steppers; the
// multipliers the baseline reports at each output (method.md's signs; μ = 0 except for
// ida-ggl) are available from last_lambda() and last_mu() inside the output callback.
// wall_seconds: RunClock around the baseline's Run with the output callbacks left out (the
// baseline's own set-up inside its Run, IDACreate/CVodeCreate and the start values, counts).
#ifndef DLM_COMPARISONS_BASELINES_BASELINE_STEPPER_H_
#define DLM_COMPARISONS_BASELINES_BASELINE_STEPPER_H_

#include <memory>
#include <string>
#include <vector>

#include "baselines/cvode_projection.h"
#include "baselines/erk_projection.h"
#include "baselines/ida_baseline.h"
#include "dlm/stepper.h"

namespace dlm {

// Which baseline and its options; the options of the other baseline are ignored.
struct BaselineOptions {
  std::string solver = "ida-ggl";  // one of BaselineNames()
  IdaOptions ida;                  // for ida-index3, ida-index2, ida-ggl (formulation from solver)
  CvodeProjectionOptions cvode;    // for cvode-projection
  ErkProjectionOptions erk;        // for erk-projection
};

// "ida-index3", "ida-index2", "ida-ggl", "cvode-projection", "erk-projection".
std::vector<std::string> BaselineNames();

class BaselineStepper : public Stepper {
 public:
  // `system` must outlive this object. Throws Error(kIllInput) for an unknown solver name
  // (naming the valid ones) or invalid options.
  BaselineStepper(const MechanicalSystem& system, const BaselineOptions& options);
  ~BaselineStepper() override;

  // Splits state0 into (x0, y0) and forwards to the baseline's Run; output receives (x, y) and,
  // as its step argument, the index of the output (the baselines report no step index).
  RunSummary Integrate(double t0, ConstVectorRef state0, double t_end, double output_every,
                       const OutputFn& output) override;
  // No stepping-layer promise: the baselines integrate the classical equations (index 3, 2,
  // GGL, or BDF or ERK with projection). cvode-projection and erk-projection pull an
  // inconsistent start back (their first projection); all report callback failures in the
  // summary.
  StepperPromises promises() const override;
  // The baselines evaluate no SteppedRhs: ignored.
  void set_observer(StageObserver*) override {}

  // λ and μ at the output being reported (valid inside the output callback).
  const Vector& last_lambda() const { return lambda_; }
  const Vector& last_mu() const { return mu_; }
  // The baseline itself, for its statistics (null for the kind not in use).
  const IdaBaseline* ida() const { return ida_.get(); }
  const CvodeProjection* cvode_projection() const { return cvode_.get(); }
  const ErkProjection* erk_projection() const { return erk_.get(); }

 private:
  const MechanicalSystem& system_;
  std::unique_ptr<IdaBaseline> ida_;
  std::unique_ptr<CvodeProjection> cvode_;
  std::unique_ptr<ErkProjection> erk_;
  Vector state_, lambda_, mu_;
};

}  // namespace dlm

#endif  // DLM_COMPARISONS_BASELINES_BASELINE_STEPPER_H_

// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// dlm's RHS inside CVODE's BDF corrector, for CvodePlugin: which call is a corrector's, and the
/// corrector's data for SteppedRhs::SetCorrector.
///
/// CVODE calls the RHS from its nonlinear system function (cvNlsResidual, cvNlsFPFunction) only
/// during a solve, through the function CVodeSetNlsRhsFn gives it: that one is the corrector's
/// (OnSystemCall). Every other call comes through CVodeInit's f (OnMainCall): inside the solve
/// that last called the system function — same t, step count and error-test failure count — it
/// is a difference-quotient Jacobian (or J·v) of the corrector's function and gets the same
/// corrector data; before the first solve of a start (CVode's f(t0, y0), cvHin's estimates) or
/// after an error-test failure (cvDoErrorTest's order-1 reload) it gets no compensation. A solve
/// that did not come through the system function (CVodeSetNonlinearSolver after the start resets
/// CVODE's choice) is recognised as such and the function installed again. The corrector's data:
/// CVodeGetNonlinearSystemData, a = ypred − rl1·zn1 and γ, as cvNlsResidual forms the residual
/// ycor + rl1·zn1 − γ f(ypred + ycor). Facts per SUNDIALS version: docs/notes/cvode_plugin_probe.md.
#ifndef DLM_INTERNAL_CVODE_CORRECTOR_H_
#define DLM_INTERNAL_CVODE_CORRECTOR_H_

#include <cvode/cvode.h>

#include "dlm/internal/sundials_handles.h"
#include "dlm/stepped_rhs.h"

namespace dlm::internal {

/// How CvodeCorrector classified a call of CVODE's f.
enum class CvodeCall {
  kCorrector,  ///< the nonlinear system function's, or a solve that bypassed it
  kJacobian,   ///< a difference quotient inside the current solve
  kStart,      ///< CVode's f(t0, y0) (y is CVODE's zn[0]) before the first solve of a start
  kEstimate,   ///< cvHin's initial step estimate
  kReload,     ///< cvDoErrorTest's order-1 reload f(t_n, y_n)
};

/// The classification and the corrector's data (see the top of this file).
class CvodeCorrector {
 public:
  /// `rhs` must outlive it. Connect before the first call.
  explicit CvodeCorrector(SteppedRhs* rhs) : rhs_(rhs) {}

  /// The CVODE memory (CVodeInit done) and a vector like its state, for a's storage.
  void Connect(void* cvode_mem, N_Vector like);
  /// A new start (CVodeInit, CVodeReInit): forget the last solve.
  void Reset();
  /// The nonlinear system function's call at t: records the solve and sets the corrector.
  void OnSystemCall(double t);
  /// A call of CVODE's f at (t, y): classified, the RHS set accordingly (corrector data or no
  /// compensation), the function `system_fn` given to CVodeSetNlsRhsFn again where CVODE lost it.
  CvodeCall OnMainCall(double t, N_Vector y, CVRhsFn system_fn);

 private:
  /// SetCorrector from CVodeGetNonlinearSystemData (throws Error(kInternal) when t is not the
  /// corrector's time).
  void SetCorrector(double t);
  void Record(double t);

  SteppedRhs* rhs_;
  void* cvode_mem_ = nullptr;
  NVectorHandle a_;
  bool seen_ = false;  ///< a system call since the start
  double t_ = 0.0;
  long nst_ = 0, netf_ = 0;
  long last_nst_ = 0;  ///< CVodeGetNumSteps at the last call (a drop: a CVodeReInit)
};

}  // namespace dlm::internal

#endif  // DLM_INTERNAL_CVODE_CORRECTOR_H_

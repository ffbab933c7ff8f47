// SPDX-License-Identifier: BSD-3-Clause
// The classification of CVODE's RHS calls at the BDF corrector (cvode_corrector.h).
#include "dlm/internal/cvode_corrector.h"

#include <sstream>

#include "dlm/error.h"

namespace dlm::internal {
namespace {

struct SystemData {
  double tcur = 0.0, gamma = 0.0, rl1 = 0.0;
  N_Vector ypred = nullptr, yn = nullptr, fn = nullptr, zn1 = nullptr;
  void* user_data = nullptr;
};

SystemData GetSystemData(void* cvode_mem) {
  SystemData d;
  CVodeGetNonlinearSystemData(cvode_mem, &d.tcur, &d.ypred, &d.yn, &d.fn, &d.gamma, &d.rl1,
                              &d.zn1, &d.user_data);
  return d;
}

}  // namespace

void CvodeCorrector::Connect(void* cvode_mem, N_Vector like) {
  cvode_mem_ = cvode_mem;
  if (!a_) {
    a_.reset(N_VClone(like));
    if (!a_) throw Error(ReturnCode::kInternal, "CvodeCorrector: N_VClone failed");
  }
  Reset();
}

void CvodeCorrector::Reset() {
  seen_ = false;
  last_nst_ = 0;
}

void CvodeCorrector::SetCorrector(double t) {
  const SystemData d = GetSystemData(cvode_mem_);
  if (t != d.tcur || d.ypred == nullptr || d.zn1 == nullptr) {
    std::ostringstream os;
    os << "CVODE called the corrector's right-hand side at t = " << t
       << ", not at the corrector's time " << d.tcur;
    throw Error(ReturnCode::kInternal, os.str());
  }
  // cvNlsResidual: y = ypred + ycor solves ycor + rl1 zn1 − γ f = 0, i.e. y = a + γ f(y).
  N_VLinearSum(1.0, d.ypred, -d.rl1, d.zn1, a_.get());
  rhs_->SetCorrector(d.gamma, N_VGetArrayPointer(a_.get()));
}

void CvodeCorrector::Record(double t) {
  CVodeGetNumSteps(cvode_mem_, &nst_);
  CVodeGetNumErrTestFails(cvode_mem_, &netf_);
  t_ = t;
  seen_ = true;
  last_nst_ = nst_;
}

void CvodeCorrector::OnSystemCall(double t) {
  Record(t);
  SetCorrector(t);
}

CvodeCall CvodeCorrector::OnMainCall(double t, N_Vector y, CVRhsFn system_fn) {
  long nst = 0, netf = 0;
  CVodeGetNumSteps(cvode_mem_, &nst);
  CVodeGetNumErrTestFails(cvode_mem_, &netf);
  if (nst < last_nst_) seen_ = false;  // the program's own CVodeReInit
  last_nst_ = nst;
  if (seen_ && t == t_ && nst == nst_ && netf == netf_) {
    // Inside the solve that last called the system function: a difference-quotient Jacobian
    // (or J·v) of the corrector's function, which needs the same corrector data.
    SetCorrector(t);
    return CvodeCall::kJacobian;
  }
  if (!seen_) {
    // Before the first solve since the start: CVode's f(t0, y0) and cvHin's estimates.
    rhs_->SuspendCompensation();
    if (y != GetSystemData(cvode_mem_).ypred) return CvodeCall::kEstimate;
    CVodeSetNlsRhsFn(cvode_mem_, system_fn);  // after the program's own nonlinear solver
    return CvodeCall::kStart;
  }
  if (netf != netf_) {
    // cvDoErrorTest's order-1 reload after repeated error-test failures: f(t_n, y_n) to restart
    // the history, outside every solve.
    rhs_->SuspendCompensation();
    return CvodeCall::kReload;
  }
  // A solve whose system function did not come through system_fn: the program set its own
  // nonlinear solver after the start (CVodeSetNonlinearSolver resets CVODE's nls_f). This is a
  // corrector call; take the system function back for the next ones.
  CVodeSetNlsRhsFn(cvode_mem_, system_fn);
  Record(t);
  SetCorrector(t);
  return CvodeCall::kCorrector;
}

}  // namespace dlm::internal

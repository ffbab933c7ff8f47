// SPDX-License-Identifier: BSD-3-Clause
// A program outside the dlm source tree that attaches the INSTALLED dlm to its own integrators
// through the C++ plugins: ERKStep (ErkPlugin), ARKStep in explicit mode (ArkStepPlugin) and
// CVODE Adams (CvodePlugin, in place of CVodeInit), each with a dense model (the pendulum, the
// program's own free-fall RHS) and a sparse one (a 50-link hanging chain that declares its
// Jacobian pattern and diagonal mass, so dlm picks a sparse back end). Exits non-zero
// when a run fails, when the sparse model runs on the dense back end, or when max |P| at the
// step starts exceeds 1e-7 (CVODE, not one-step exact) or 1e-9 (ERKStep, ARKStep).
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "dlm/arkstep_plugin.h"
#include "dlm/cvode_plugin.h"
#include "dlm/dlm_c.h"  // DLM_SUN_COMM_NULL
#include "dlm/erk_plugin.h"
#include "pendulum.h"

// SUNDIALS 7.1 moved the functions that every ARKODE stepper shares to ARKode* (ARKodeEvolve,
// ARKodeSetFixedStep, …) and deprecated the stepper forms this program is written with:
// on 7.x they are mapped to the new names (docs/sundials.md "SUNDIALS 7.1.1").
#if SUNDIALS_VERSION_MAJOR >= 7
#define ERKStepSetFixedStep ARKodeSetFixedStep
#define ERKStepSetMaxNumSteps ARKodeSetMaxNumSteps
#define ERKStepEvolve ARKodeEvolve
#define ERKStepFree ARKodeFree
#define ARKStepSStolerances ARKodeSStolerances
#define ARKStepSetMaxNumSteps ARKodeSetMaxNumSteps
#define ARKStepEvolve ARKodeEvolve
#define ARKStepFree ARKodeFree
#endif

namespace {

// A chain of `links` unit masses on rods of length 1 hanging from the origin (sparse C: each
// row touches the two masses of its rod), gravity −y.
class Chain : public dlm::MechanicalSystem {
 public:
  explicit Chain(int links) : links_(links) {}
  int nq() const override { return 2 * links_; }
  int nc() const override { return links_; }
  void Mass(double, dlm::ConstVectorRef, dlm::MatrixRef M) const override { M.setIdentity(); }
  bool HasConstantMass() const override { return true; }
  void Forces(double, dlm::ConstVectorRef, dlm::ConstVectorRef, dlm::VectorRef f) const override {
    for (int i = 0; i < links_; ++i) f[2 * i] = 0.0, f[2 * i + 1] = -9.81;
  }
  double D(dlm::ConstVectorRef v, int i, int k) const {
    return v[2 * i + k] - (i > 0 ? v[2 * (i - 1) + k] : 0.0);
  }
  void Constraint(double, dlm::ConstVectorRef x, dlm::VectorRef P) const override {
    for (int i = 0; i < links_; ++i) P[i] = D(x, i, 0) * D(x, i, 0) + D(x, i, 1) * D(x, i, 1) - 1;
  }
  void ConstraintJacobian(double, dlm::ConstVectorRef x, dlm::MatrixRef C) const override {
    C.setZero();
    for (int i = 0; i < links_; ++i) {
      for (int k = 0; k < 2; ++k) {
        C(i, 2 * i + k) = 2.0 * D(x, i, k);
        if (i > 0) C(i, 2 * (i - 1) + k) = -2.0 * D(x, i, k);
      }
    }
  }
  void AccelerationTerm(double, dlm::ConstVectorRef, dlm::ConstVectorRef y,
                        dlm::VectorRef a) const override {
    for (int i = 0; i < links_; ++i)
      a[i] = 2.0 * (D(y, i, 0) * D(y, i, 0) + D(y, i, 1) * D(y, i, 1));
  }
  bool HasSparseJacobian() const override { return true; }
  void JacobianPattern(std::vector<std::pair<std::int64_t, std::int64_t>>* e) const override {
    e->clear();
    for (int i = 0; i < links_; ++i) {
      for (int c = (i == 0 ? 2 : 0); c < 4; ++c) e->emplace_back(i, 2 * (i - 1) + c);
    }
  }
  void JacobianValues(double, dlm::ConstVectorRef x, double* v) const override {
    for (int i = 0; i < links_; ++i) {
      if (i > 0) *v++ = -2.0 * D(x, i, 0), *v++ = -2.0 * D(x, i, 1);
      *v++ = 2.0 * D(x, i, 0), *v++ = 2.0 * D(x, i, 1);
    }
  }
  int MassBlockSize() const override { return 1; }
  void MassBlocks(double, dlm::ConstVectorRef, double* blocks) const override {
    for (int i = 0; i < 2 * links_; ++i) blocks[i] = 1.0;
  }

 private:
  int links_;
};

// The program's own RHS: free fall of unit masses, x' = y, y' = (0, −9.81, …).
int FreeFall(double, N_Vector y, N_Vector ydot, void*) {
  const long n = N_VGetLength(y) / 2;
  const double* s = N_VGetArrayPointer(y);
  double* d = N_VGetArrayPointer(ydot);
  for (long i = 0; i < n; ++i) d[i] = s[n + i], d[n + i] = (i % 2 == 1) ? -9.81 : 0.0;
  return 0;
}

// The start: pendulum horizontal at rest, chain straight along +x at rest.
N_Vector Start(const dlm::MechanicalSystem& model, SUNContext ctx) {
  N_Vector y = N_VNew_Serial(2 * model.nq(), ctx);
  N_VConst(0.0, y);
  for (int i = 0; i < model.nq() / 2; ++i) N_VGetArrayPointer(y)[2 * i] = i + 1.0;
  return y;
}

int failures = 0;

// Prints a run's result and counts a failure when a condition does not hold.
void Report(const char* what, bool sparse, int flag, const std::string& error,
            const dlm::RhsCounters& counters, const std::string& solver, double level) {
  const bool ok =
      flag >= 0 && counters.max_abs_P <= level && (!sparse || solver.compare(0, 5, "dense") != 0);
  std::printf("%-8s %-6s: %s, max |P| %.3e (level %.0e), back end %s\n", what,
              sparse ? "sparse" : "dense", ok ? "ok" : "FAILED", counters.max_abs_P, level,
              solver.c_str());
  if (!error.empty() && flag < 0) std::printf("  %s\n", error.c_str());
  failures += ok ? 0 : 1;
}

void RunErk(const dlm::MechanicalSystem& model, bool sparse, SUNContext ctx) {
  N_Vector y = Start(model, ctx);
  void* mem = ERKStepCreate(FreeFall, 0.0, y, ctx);  // the program's set-up …
  ERKStepSetFixedStep(mem, 1e-3);
  ERKStepSetMaxNumSteps(mem, 100000);
  dlm::ErkPlugin plugin(model);  // … plus the dlm lines
  int flag = plugin.Attach(mem, FreeFall, nullptr, nullptr, 0.0, y, 1e-3);
  double t = 0.0;
  if (flag == 0) flag = ERKStepEvolve(mem, 1.0, y, &t, ARK_NORMAL);
  Report("ERKStep", sparse, flag, plugin.last_error(), plugin.counters(),
         plugin.rhs().LinearSolverDescription(), 1e-9);
  ERKStepFree(&mem);
  N_VDestroy(y);
}

void RunArk(const dlm::MechanicalSystem& model, bool sparse, SUNContext ctx) {
  N_Vector y = Start(model, ctx);
  void* mem = ARKStepCreate(FreeFall, nullptr, 0.0, y, ctx);
  ARKStepSStolerances(mem, 1e-8, 1e-10);
  ARKStepSetMaxNumSteps(mem, 100000);
  dlm::ArkStepPlugin plugin(model);
  int flag = plugin.Attach(mem, FreeFall, nullptr, nullptr, 0.0, y, 0.0);
  double t = 0.0;
  for (int k = 1; k <= 10 && flag >= 0; ++k) flag = ARKStepEvolve(mem, 0.1 * k, y, &t, ARK_NORMAL);
  Report("ARKStep", sparse, flag, plugin.last_error(), plugin.counters(),
         plugin.rhs().LinearSolverDescription(), 1e-9);
  ARKStepFree(&mem);
  N_VDestroy(y);
}

void RunCvode(const dlm::MechanicalSystem& model, bool sparse, SUNContext ctx) {
  N_Vector y = Start(model, ctx);
  void* mem = CVodeCreate(CV_ADAMS, ctx);
  dlm::CvodePlugin plugin(model);
  int flag = plugin.Init(mem, FreeFall, nullptr, 0.0, y);  // not CVodeInit
  SUNNonlinearSolver nls = SUNNonlinSol_FixedPoint(y, 0, ctx);
  CVodeSStolerances(mem, 1e-8, 1e-10);
  CVodeSetNonlinearSolver(mem, nls);
  CVodeSetMaxNumSteps(mem, 100000);
  double t = 0.0;
  for (int k = 1; k <= 10 && flag >= 0; ++k) flag = CVode(mem, 0.1 * k, y, &t, CV_NORMAL);
  Report("CVODE", sparse, flag, plugin.last_error(), plugin.counters(),
         plugin.rhs().LinearSolverDescription(), 1e-7);
  CVodeFree(&mem);
  SUNNonlinSolFree(nls);
  N_VDestroy(y);
}

}  // namespace

int main() {
  SUNContext ctx = nullptr;
  if (SUNContext_Create(DLM_SUN_COMM_NULL, &ctx) != 0) return 1;  // dlm_c.h
  Pendulum pendulum;
  Chain chain(50);
  for (bool sparse : {false, true}) {
    const dlm::MechanicalSystem& model =
        sparse ? static_cast<const dlm::MechanicalSystem&>(chain) : pendulum;
    RunErk(model, sparse, ctx);
    RunArk(model, sparse, ctx);
    RunCvode(model, sparse, ctx);
  }
  SUNContext_Free(&ctx);
  return failures == 0 ? 0 : 1;
}

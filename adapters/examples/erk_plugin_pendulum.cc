// SPDX-License-Identifier: BSD-3-Clause
// An ordinary ARKODE ERKStep program — a point mass in free fall, written as its users would
// write it — that gets the pendulum's rod constraint |x| = 1 through dlm in a few lines (the
// lines marked "dlm"). The program's own user data and post-process function keep working: the
// plugin chains them. Exits non-zero when the constraint is not held to 1e-8 over 10 s.
#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>

#include <cmath>
#include <cstdio>

#include "dlm/dlm_c.h"       // DLM_SUN_COMM_NULL
#include "dlm/erk_plugin.h"  // dlm

// SUNDIALS 7.1 moved the functions that every ARKODE stepper shares to ARKode* (ARKodeEvolve,
// ARKodeSetFixedStep, …) and deprecated the stepper forms this program is written with:
// on 7.x they are mapped to the new names (docs/sundials.md "SUNDIALS 7.1.1").
#if SUNDIALS_VERSION_MAJOR >= 7
#define ERKStepSetFixedStep ARKodeSetFixedStep
#define ERKStepSetUserData ARKodeSetUserData
#define ERKStepSetPostprocessStepFn ARKodeSetPostprocessStepFn
#define ERKStepEvolve ARKodeEvolve
#define ERKStepFree ARKodeFree
#endif

// The user's data and callbacks: free fall, and a step counter in the post-process function.
struct FreeFall {
  double g = 9.8;
  long steps = 0;
};

int FreeFallRhs(double, N_Vector y, N_Vector ydot, void* user_data) {
  const auto* p = static_cast<FreeFall*>(user_data);
  const double* s = N_VGetArrayPointer(y);
  double* d = N_VGetArrayPointer(ydot);
  d[0] = s[2];  // ẋ = y
  d[1] = s[3];
  d[2] = 0.0;   // ẏ = M⁻¹ (B + F), unit mass
  d[3] = -p->g;
  return 0;
}

int CountSteps(double, N_Vector, void* user_data) {
  ++static_cast<FreeFall*>(user_data)->steps;
  return 0;
}

// dlm: the constraint, with its derivatives (docs/method.md §1): P = |x|² − 1.
class Rod : public dlm::MechanicalSystem {
 public:
  int nq() const override { return 2; }
  int nc() const override { return 1; }
  void Mass(double, dlm::ConstVectorRef, dlm::MatrixRef M) const override { M.setIdentity(); }
  bool HasConstantMass() const override { return true; }
  // Not used with a plugin: the user's RHS supplies the free motion.
  void Forces(double, dlm::ConstVectorRef, dlm::ConstVectorRef, dlm::VectorRef f) const override {
    f.setZero();
  }
  void Constraint(double, dlm::ConstVectorRef x, dlm::VectorRef P) const override {
    P[0] = x.squaredNorm() - 1.0;
  }
  void ConstraintJacobian(double, dlm::ConstVectorRef x, dlm::MatrixRef C) const override {
    C = 2.0 * x.transpose();
  }
  void AccelerationTerm(double, dlm::ConstVectorRef, dlm::ConstVectorRef y,
                        dlm::VectorRef a) const override {
    a[0] = 2.0 * y.squaredNorm();
  }
};

int main() {
  SUNContext ctx;
  SUNContext_Create(DLM_SUN_COMM_NULL, &ctx);  // dlm_c.h: nullptr before SUNDIALS 7
  N_Vector y = N_VNew_Serial(4, ctx);
  double* s = N_VGetArrayPointer(y);
  s[0] = 1.0, s[1] = 0.0, s[2] = 0.0, s[3] = 0.0;
  FreeFall user;
  const double h = 0.01;

  void* mem = ERKStepCreate(FreeFallRhs, 0.0, y, ctx);
  ERKStepSetTableNum(mem, ARKODE_ZONNEVELD_5_3_4);
  ERKStepSetFixedStep(mem, h);
  ERKStepSetUserData(mem, &user);
  ERKStepSetPostprocessStepFn(mem, CountSteps);

  Rod rod;                                                       // dlm
  dlm::ErkPlugin plugin(rod);                                    // dlm
  if (plugin.Attach(mem, FreeFallRhs, &user, CountSteps, 0.0, y, h) != 0) {  // dlm
    std::fprintf(stderr, "dlm: %s\n", plugin.last_error().c_str());
    return 1;
  }

  double t = 0.0, max_abs_P = 0.0;
  for (int k = 1; k <= 100; ++k) {  // output every 0.1 s (ERKStep interpolates there)
    if (ERKStepEvolve(mem, k * 0.1, y, &t, ARK_NORMAL) < 0) {
      std::fprintf(stderr, "ERKStepEvolve failed at t = %g: %s\n", t, plugin.last_error().c_str());
      return 1;
    }
    max_abs_P = std::fmax(max_abs_P, std::fabs(s[0] * s[0] + s[1] * s[1] - 1.0));
  }
  std::printf("t = %g: x = (%.12f, %.12f), %ld steps counted by the user's post-process "
              "function, max |P| = %.3e\n",
              t, s[0], s[1], user.steps, max_abs_P);
  ERKStepFree(&mem);
  N_VDestroy(y);
  SUNContext_Free(&ctx);
  return (max_abs_P < 1e-8 && user.steps >= 1000) ? 0 : 1;
}

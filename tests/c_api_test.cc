// SPDX-License-Identifier: BSD-3-Clause
// Tests of the C API (dlm_c.h): every function refuses a NULL memory and bad values with the
// right flag and a message; callback failures map to DLM_RECOVERABLE / DLM_CALLBACK_FAIL and a
// singular C Y Cᵀ to DLM_SINGULAR_MATRIX; an integration through the C API is bit for bit the
// one of dlm::ErkPlugin with the same model in C++ (fixed and adaptive steps), and with the
// forces path (no free-motion RHS) bit for bit the stepping layer ErkFixedStepDriver. That the
// header compiles as C99 is shown by adapters/examples/c_pendulum.c (example.c_pendulum).
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "dlm/internal/butcher_tables.h"
#include "dlm/dlm_c.h"
#include "dlm/internal/erk_fixed_step_driver.h"
#include "dlm/erk_plugin.h"
#include "dlm/internal/mechanical_rhs.h"
#include "dlm/internal/sundials_compat.h"
#include "dlm/internal/sundials_handles.h"
#include "support/erk_program.h"

namespace dlm {
namespace {

// --- The pendulum's formulas, shared by the C callbacks and the C++ model below, so that the
// two integrations evaluate identical floating-point expressions. ---------------------------

struct Rod {
  double m = 1.0, l = 1.0, g = 9.8;
  int fail_after_t_flag = 0;  // nonzero: the Jacobian callback returns it once t > 0.052
};

void RodConstraint(const Rod& r, const double* x, double* P) {
  P[0] = x[0] * x[0] + x[1] * x[1] - r.l * r.l;
}
void RodJacobian(const double* x, double* C) {
  C[0] = 2.0 * x[0];
  C[1] = 2.0 * x[1];
}
void RodAcceleration(const double* y, double* a) { a[0] = 2.0 * (y[0] * y[0] + y[1] * y[1]); }
void RodForces(const Rod& r, double* f) {
  f[0] = 0.0;
  f[1] = -r.m * r.g;
}

// The C callbacks (user_data: a Rod).
int CMass(sunrealtype, const sunrealtype*, sunrealtype* M, void* user_data) {
  const double m = static_cast<Rod*>(user_data)->m;
  M[0] = m, M[1] = 0.0, M[2] = 0.0, M[3] = m;
  return 0;
}
int CForces(sunrealtype, const sunrealtype*, const sunrealtype*, sunrealtype* f, void* ud) {
  RodForces(*static_cast<Rod*>(ud), f);
  return 0;
}
int CConstraint(sunrealtype, const sunrealtype* x, sunrealtype* P, void* ud) {
  RodConstraint(*static_cast<Rod*>(ud), x, P);
  return 0;
}
int CJacobian(sunrealtype t, const sunrealtype* x, sunrealtype* C, void* ud) {
  const int fail = static_cast<Rod*>(ud)->fail_after_t_flag;
  if (fail != 0 && t > 0.052) return fail;
  RodJacobian(x, C);
  return 0;
}
int CAcceleration(sunrealtype, const sunrealtype*, const sunrealtype* y, sunrealtype* a, void*) {
  RodAcceleration(y, a);
  return 0;
}

// The same model in C++.
class CxxRod : public MechanicalSystem {
 public:
  explicit CxxRod(const Rod& r) : r_(r) {}
  int nq() const override { return 2; }
  int nc() const override { return 1; }
  void Mass(double, ConstVectorRef, MatrixRef M) const override {
    M << r_.m, 0.0, 0.0, r_.m;
  }
  bool HasConstantMass() const override { return constant_mass_; }
  void set_constant_mass(bool constant) { constant_mass_ = constant; }
  void Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const override {
    RodForces(r_, f.data());
  }
  void Constraint(double, ConstVectorRef x, VectorRef P) const override {
    RodConstraint(r_, x.data(), P.data());
  }
  void ConstraintJacobian(double, ConstVectorRef x, MatrixRef C) const override {
    RodJacobian(x.data(), C.data());
  }
  void AccelerationTerm(double, ConstVectorRef, ConstVectorRef y, VectorRef a) const override {
    RodAcceleration(y.data(), a.data());
  }

 private:
  Rod r_;
  bool constant_mass_ = true;
};

// The program's free-motion RHS (unit mass free fall), user data a Rod.
constexpr ARKRhsFn FreeFall = testing::FreeFall<Rod>;

// A program's ERKStep memory at the start x = (x1, 0), y = (0, y2); h = 0: adaptive, rtol 1e-8.
struct Program : testing::ErkProgram {
  Program(const std::string& method, double h, double x1 = 1.0, double y2 = 0.0)
      : ErkProgram(FreeFall, method, h, 1e-8, x1, y2) {}
  // Takes `steps` ERKStep steps; returns the states after each, stopping at a failure (*flag).
  std::vector<std::vector<double>> Steps(long steps, int* flag) {
    std::vector<std::vector<double>> states;
    double t = 0.0;
    *flag = 0;
    for (long k = 0; k < steps; ++k) {
      *flag = sun::erk::Evolve(mem.get(), 100.0, y.get(), &t, ARK_ONE_STEP);
      if (*flag < 0) break;
      states.emplace_back(state(), state() + 4);
    }
    return states;
  }
};

// Attaches `mem` to the program (FreeFall with `rod` as user data, fixed step h) and takes
// `steps` steps; fails the test when either fails.
void AttachAndStep(void* mem, Program* program, Rod* rod, double h, long steps) {
  ASSERT_EQ(
      DLMAttachERKStep(mem, program->mem.get(), FreeFall, rod, nullptr, 0.0, program->y.get(), h),
      DLM_SUCCESS);
  int flag = 0;
  program->Steps(steps, &flag);
  ASSERT_GE(flag, 0) << DLMGetLastErrorMessage(mem);
}

// A C memory with the rod's constraint callbacks set.
void* RodMemory(Rod* rod) {
  void* mem = nullptr;
  EXPECT_EQ(DLMCreate(2, 1, &mem), DLM_SUCCESS) << DLMGetLastErrorMessage(nullptr);
  EXPECT_EQ(DLMSetUserData(mem, rod), DLM_SUCCESS);
  EXPECT_EQ(DLMSetConstraintFn(mem, CConstraint), DLM_SUCCESS);
  EXPECT_EQ(DLMSetJacobianFn(mem, CJacobian), DLM_SUCCESS);
  EXPECT_EQ(DLMSetAccelerationTermFn(mem, CAcceleration), DLM_SUCCESS);
  return mem;
}

bool Contains(const char* text, const std::string& part) {
  return std::string(text).find(part) != std::string::npos;
}

TEST(CApi, EveryFunctionRefusesANullMemoryAndSaysWhich) {
  internal::ContextHandle ctx = internal::MakeContext();
  internal::NVectorHandle y(N_VNew_Serial(4, ctx.get()));
  long n = 0;
  double v = 0.0;
  int flag = 0;
  const std::vector<std::pair<const char*, std::function<int()>>> calls = {
      {"DLMSetUserData", [&] { return DLMSetUserData(nullptr, &n); }},
      {"DLMSetMassFn", [&] { return DLMSetMassFn(nullptr, CMass, 1); }},
      {"DLMSetForcesFn", [&] { return DLMSetForcesFn(nullptr, CForces); }},
      {"DLMSetConstraintFn", [&] { return DLMSetConstraintFn(nullptr, CConstraint); }},
      {"DLMSetJacobianFn", [&] { return DLMSetJacobianFn(nullptr, CJacobian); }},
      {"DLMSetConstraintTimeFn", [&] { return DLMSetConstraintTimeFn(nullptr, CConstraint); }},
      {"DLMSetAccelerationTermFn",
       [&] { return DLMSetAccelerationTermFn(nullptr, CAcceleration); }},
      {"DLMSetFormulation", [&] { return DLMSetFormulation(nullptr, DLM_CLASSICAL); }},
      {"DLMSetBaumgarteGains", [&] { return DLMSetBaumgarteGains(nullptr, 1.0, 1.0); }},
      {"DLMSetWeighting",
       [&] { return DLMSetWeighting(nullptr, DLM_WEIGHT_IDENTITY, DLM_WEIGHT_IDENTITY); }},
      {"DLMSetRankDeficient", [&] { return DLMSetRankDeficient(nullptr, DLM_RANK_ERROR); }},
      {"DLMAttachERKStep",
       [&] { return DLMAttachERKStep(nullptr, nullptr, FreeFall, nullptr, nullptr, 0.0, y.get(),
                                     0.01); }},
      {"DLMGetNumRhsEvals", [&] { return DLMGetNumRhsEvals(nullptr, &n); }},
      {"DLMGetNumFactorizations", [&] { return DLMGetNumFactorizations(nullptr, &n); }},
      {"DLMGetNumStepStarts", [&] { return DLMGetNumStepStarts(nullptr, &n); }},
      {"DLMGetMaxViolations", [&] { return DLMGetMaxViolations(nullptr, &v, &v); }},
      {"DLMComputeViolations",
       [&] { return DLMComputeViolations(nullptr, 0.0, y.get(), &v, &v); }},
      {"DLMGetLastErrorFlag", [&] { return DLMGetLastErrorFlag(nullptr, &flag); }},
  };
  for (const auto& [name, call] : calls) {
    EXPECT_EQ(call(), DLM_MEM_NULL) << name;
    const char* message = DLMGetLastErrorMessage(nullptr);
    EXPECT_TRUE(Contains(message, std::string(name) + ": dlm_mem is NULL")) << message;
  }
  void* mem = nullptr;
  DLMFree(&mem);  // no-op
  DLMFree(nullptr);
  EXPECT_STREQ(DLMGetReturnFlagName(DLM_MEM_NULL), "DLM_MEM_NULL");
}

TEST(CApi, CreateRefusesBadSizes) {
  for (const auto& [nq, nc] : std::vector<std::pair<int, int>>{{0, 0}, {2, -1}, {2, 3}}) {
    void* mem = &mem;
    EXPECT_EQ(DLMCreate(nq, nc, &mem), DLM_ILL_INPUT);
    EXPECT_EQ(mem, nullptr);
    const char* message = DLMGetLastErrorMessage(nullptr);
    EXPECT_TRUE(Contains(message, "expected nq > 0 positions and 0 <= nc <= nq")) << message;
  }
  EXPECT_EQ(DLMCreate(2, 1, nullptr), DLM_ILL_INPUT);
}

TEST(CApi, SettersRefuseBadValuesWithAMessage) {
  Rod rod;
  void* mem = RodMemory(&rod);
  struct Case {
    const char* function;
    std::function<int()> call;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"DLMSetFormulation", [&] { return DLMSetFormulation(mem, 3); }, "expected DLM_DISCRETE"},
      {"DLMSetBaumgarteGains", [&] { return DLMSetBaumgarteGains(mem, -1.0, 0.0); },
       "expected finite gains >= 0"},
      {"DLMSetBaumgarteGains", [&] { return DLMSetBaumgarteGains(mem, 1.0, NAN); },
       "expected finite gains >= 0"},
      {"DLMSetWeighting", [&] { return DLMSetWeighting(mem, 2, DLM_WEIGHT_IDENTITY); },
       "x_weight is 2"},
      {"DLMSetWeighting", [&] { return DLMSetWeighting(mem, DLM_WEIGHT_IDENTITY, -1); },
       "y_weight is -1"},
      {"DLMSetMassFn", [&] { return DLMSetMassFn(mem, nullptr, 1); }, "is NULL"},
      {"DLMSetForcesFn", [&] { return DLMSetForcesFn(mem, nullptr); }, "is NULL"},
      {"DLMSetConstraintFn", [&] { return DLMSetConstraintFn(mem, nullptr); }, "is NULL"},
      {"DLMSetJacobianFn", [&] { return DLMSetJacobianFn(mem, nullptr); }, "is NULL"},
      {"DLMSetConstraintTimeFn", [&] { return DLMSetConstraintTimeFn(mem, nullptr); },
       "is NULL"},
      {"DLMSetAccelerationTermFn", [&] { return DLMSetAccelerationTermFn(mem, nullptr); },
       "is NULL"},
      {"DLMGetNumRhsEvals", [&] { return DLMGetNumRhsEvals(mem, nullptr); }, "nfevals is NULL"},
      {"DLMGetNumRhsEvals", [&] { long n; return DLMGetNumRhsEvals(mem, &n); },
       "call DLMAttachERKStep first"},
      {"DLMGetMaxViolations", [&] { return DLMGetMaxViolations(mem, nullptr, nullptr); },
       "call DLMAttachERKStep first"},
      {"DLMGetLastErrorFlag", [&] { return DLMGetLastErrorFlag(mem, nullptr); },
       "flag is NULL"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(c.call(), DLM_ILL_INPUT) << c.function;
    int flag = 0;
    EXPECT_EQ(DLMGetLastErrorFlag(mem, &flag), DLM_SUCCESS);
    EXPECT_EQ(flag, DLM_ILL_INPUT);
    const char* message = DLMGetLastErrorMessage(mem);
    EXPECT_TRUE(Contains(message, std::string(c.function) + ": ")) << message;
    EXPECT_TRUE(Contains(message, c.message)) << message;
  }
  std::cout << "e.g. " << DLMGetLastErrorMessage(mem) << "\n";
  DLMFree(&mem);
  EXPECT_EQ(mem, nullptr);
}

TEST(CApi, AttachRefusesAnIncompleteModelOrBadArguments) {
  Program program("merson", 0.01);
  Rod rod;
  void* mem = nullptr;
  ASSERT_EQ(DLMCreate(2, 1, &mem), DLM_SUCCESS);
  DLMSetConstraintFn(mem, CConstraint);
  EXPECT_EQ(DLMAttachERKStep(mem, program.mem.get(), FreeFall, &rod, nullptr, 0.0,
                             program.y.get(), 0.01),
            DLM_ILL_INPUT);
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(mem), "DLMSetJacobianFn (C), "
                                                    "DLMSetAccelerationTermFn"))
      << DLMGetLastErrorMessage(mem);
  DLMFree(&mem);

  mem = RodMemory(&rod);
  EXPECT_EQ(DLMAttachERKStep(mem, program.mem.get(), nullptr, &rod, nullptr, 0.0,
                             program.y.get(), 0.01),
            DLM_ILL_INPUT);
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(mem), "DLMSetForcesFn")) << DLMGetLastErrorMessage(mem);
  EXPECT_EQ(DLMAttachERKStep(mem, nullptr, FreeFall, &rod, nullptr, 0.0, program.y.get(), 0.01),
            DLM_ILL_INPUT);
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(mem), "arkode_mem is NULL"));
  EXPECT_EQ(DLMAttachERKStep(mem, program.mem.get(), FreeFall, &rod, nullptr, 0.0,
                             program.y.get(), -0.01),
            DLM_ILL_INPUT);
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(mem), "h = -0.01"));
  internal::NVectorHandle short_y(N_VNew_Serial(3, program.ctx.get()));
  EXPECT_EQ(DLMAttachERKStep(mem, program.mem.get(), FreeFall, &rod, nullptr, 0.0,
                             short_y.get(), 0.01),
            DLM_ILL_INPUT);
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(mem), "has 3 components"))
      << DLMGetLastErrorMessage(mem);

  // Once attached, the model and options are fixed; the user data is not.
  ASSERT_EQ(DLMAttachERKStep(mem, program.mem.get(), FreeFall, &rod, nullptr, 0.0,
                             program.y.get(), 0.01),
            DLM_SUCCESS)
      << DLMGetLastErrorMessage(mem);
  EXPECT_EQ(DLMSetFormulation(mem, DLM_CLASSICAL), DLM_ILL_INPUT);
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(mem), "fixed once DLMAttachERKStep"));
  EXPECT_EQ(DLMSetJacobianFn(mem, CJacobian), DLM_ILL_INPUT);
  EXPECT_EQ(DLMSetUserData(mem, &rod), DLM_SUCCESS);
  long starts = 0;
  EXPECT_EQ(DLMGetNumStepStarts(mem, &starts), DLM_SUCCESS);
  EXPECT_EQ(starts, 1);
  // A second attachment (a new start) keeps the model and counts on.
  ASSERT_EQ(DLMAttachERKStep(mem, program.mem.get(), FreeFall, &rod, nullptr, 0.0,
                             program.y.get(), 0.01),
            DLM_SUCCESS);
  EXPECT_EQ(DLMGetNumStepStarts(mem, &starts), DLM_SUCCESS);
  EXPECT_EQ(starts, 2);
  DLMFree(&mem);
}

// A callback's > 0 (recoverable) and < 0 (fatal) reach the program as an ERKStep RHS failure,
// with dlm's flag and a message naming the callback and t.
TEST(CApi, CallbackFailuresMapToRecoverableAndFatal) {
  for (const auto& [returned, expected] :
       std::vector<std::pair<int, int>>{{2, DLM_RECOVERABLE}, {-3, DLM_CALLBACK_FAIL}}) {
    Program program("merson", 0.01);
    Rod rod;
    rod.fail_after_t_flag = returned;
    void* mem = RodMemory(&rod);
    ASSERT_EQ(DLMAttachERKStep(mem, program.mem.get(), FreeFall, &rod, nullptr, 0.0,
                               program.y.get(), 0.01),
              DLM_SUCCESS);
    int erk_flag = 0;
    const auto states = program.Steps(100, &erk_flag);
    int flag = 0;
    ASSERT_EQ(DLMGetLastErrorFlag(mem, &flag), DLM_SUCCESS);
    const char* message = DLMGetLastErrorMessage(mem);
    std::cout << "callback returned " << returned << ": ERKStepEvolve " << erk_flag << " after "
              << states.size() << " steps; dlm " << DLMGetReturnFlagName(flag) << ": " << message
              << "\n";
    EXPECT_LT(erk_flag, 0) << "the integration stops (ERKStep does not retry an RHS failure)";
    EXPECT_EQ(states.size(), 5u) << "steps to t = 0.05 succeed; the second stage of the next fails";
    EXPECT_EQ(flag, expected);
    EXPECT_TRUE(Contains(message, "the Jacobian function C (DLMSetJacobianFn) returned " +
                                      std::to_string(returned)))
        << message;
    EXPECT_TRUE(Contains(message, "at t = 0.0533")) << message;
    DLMFree(&mem);
  }
}

// Attaches `mem` to the program's ERKStep with the rod's free fall and takes one step, which
// must fail with DLM_SINGULAR_MATRIX (ERKStep's flag negative); prints the message.
void ExpectSingularInTheFirstStep(void* mem, Program& program, Rod* rod) {
  ASSERT_EQ(DLMAttachERKStep(mem, program.mem.get(), FreeFall, rod, nullptr, 0.0,
                             program.y.get(), 0.01),
            DLM_SUCCESS);
  int erk_flag = 0;
  program.Steps(1, &erk_flag);
  int flag = 0;
  DLMGetLastErrorFlag(mem, &flag);
  std::cout << DLMGetReturnFlagName(flag) << ": " << DLMGetLastErrorMessage(mem) << "\n";
  EXPECT_LT(erk_flag, 0);
  EXPECT_EQ(flag, DLM_SINGULAR_MATRIX);
}

// DLMSetRankDeficient reaches the multiplier solve: at the origin C = 0 (rank 0) while P = −l²,
// an inconsistent set that least squares reports with its residual instead of averaging.
TEST(CApi, RankDeficientLeastSquaresReachesTheMultiplierSolve) {
  Program program("merson", 0.01, /*x1=*/0.0);
  Rod rod;
  void* mem = RodMemory(&rod);
  EXPECT_EQ(DLMSetRankDeficient(mem, 7), DLM_ILL_INPUT);
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(mem), "DLM_RANK_LEAST_SQUARES"));
  ASSERT_EQ(DLMSetRankDeficient(mem, DLM_RANK_LEAST_SQUARES), DLM_SUCCESS);
  ExpectSingularInTheFirstStep(mem, program, &rod);
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(mem), "inconsistent"));
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(mem), "numerical rank 0"));
  DLMFree(&mem);
}

TEST(CApi, SingularConstraintMatrixIsReportedAsSuch) {
  Program program("merson", 0.01, /*x1=*/0.0);  // at the origin C = 0
  Rod rod;
  void* mem = RodMemory(&rod);
  ExpectSingularInTheFirstStep(mem, program, &rod);
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(mem), "C M⁻¹ Cᵀ"));
  DLMFree(&mem);
}

// The C layer adds nothing numerically: the same model through the C API and through
// dlm::ErkPlugin in C++ gives identical states at every step, fixed steps from an inconsistent
// start (radius 1.1) and adaptive ones from a consistent start (ERKStep's first adaptive step
// has no compensation term, and its error test does not accept the jump to the circle).
TEST(CApi, MatchesTheCxxPluginBitForBit) {
  const long steps = 300;
  for (const auto& [method, h] : std::vector<std::pair<const char*, double>>{
           {"merson", 0.01}, {"rk4", 0.02}, {"ARKODE_DORMAND_PRINCE_7_4_5", 0.0}}) {
    Rod rod;
    const double x1 = h > 0.0 ? 1.1 : 1.0;
    Program c_program(method, h, x1, 0.2);
    void* mem = RodMemory(&rod);
    ASSERT_EQ(DLMSetWeighting(mem, DLM_WEIGHT_IDENTITY, DLM_WEIGHT_INVERSE_MASS), DLM_SUCCESS);
    ASSERT_EQ(DLMAttachERKStep(mem, c_program.mem.get(), FreeFall, &rod, nullptr, 0.0,
                               c_program.y.get(), h),
              DLM_SUCCESS);
    int flag = 0;
    const auto c_states = c_program.Steps(steps, &flag);
    ASSERT_GE(flag, 0) << DLMGetLastErrorMessage(mem);

    Program cxx_program(method, h, x1, 0.2);
    CxxRod cxx_rod(rod);
    MultiplierOptions options;
    options.x_weight = Weighting::kIdentity;
    ErkPlugin plugin(cxx_rod, options);
    ASSERT_EQ(plugin.Attach(cxx_program.mem.get(), FreeFall, &rod, nullptr, 0.0,
                            cxx_program.y.get(), h),
              0);
    const auto cxx_states = cxx_program.Steps(steps, &flag);
    ASSERT_GE(flag, 0) << plugin.last_error();

    long mismatches = 0;
    for (long k = 0; k < steps; ++k) mismatches += c_states[k] != cxx_states[k];
    long evals = 0, factorizations = 0, starts = 0;
    double max_P = 0.0, max_V = 0.0;
    DLMGetNumRhsEvals(mem, &evals);
    DLMGetNumFactorizations(mem, &factorizations);
    DLMGetNumStepStarts(mem, &starts);
    DLMGetMaxViolations(mem, &max_P, &max_V);
    std::cout << method << (h > 0 ? " fixed" : " adaptive") << ": " << mismatches << " of "
              << steps << " states differ from ErkPlugin; " << evals << " evaluations, "
              << factorizations << " factorisations, max |P| at step starts " << max_P << "\n";
    EXPECT_EQ(mismatches, 0) << method;
    EXPECT_EQ(evals, plugin.counters().rhs_evals);
    EXPECT_EQ(factorizations, plugin.counters().factorizations);
    EXPECT_EQ(starts, plugin.counters().step_starts);
    EXPECT_EQ(max_P, plugin.counters().max_abs_P);
    EXPECT_EQ(max_V, plugin.counters().max_abs_V);
    DLMFree(&mem);
  }
}

// Without a free-motion RHS dlm computes ẋ = y, ẏ = M⁻¹ (B + F) from the forces and mass
// callbacks: bit for bit the stepping layer with the same model (mass 2, declared varying so
// that it is evaluated and factorised in every evaluation).
TEST(CApi, ForcesPathMatchesTheSteppingLayerBitForBit) {
  const double h = 0.01;
  const long steps = 200;
  Rod rod;
  rod.m = 2.0;
  Program program("merson", h, 1.1, 0.2);
  void* mem = RodMemory(&rod);
  ASSERT_EQ(DLMSetMassFn(mem, CMass, /*constant=*/0), DLM_SUCCESS);
  ASSERT_EQ(DLMSetForcesFn(mem, CForces), DLM_SUCCESS);
  ASSERT_EQ(DLMAttachERKStep(mem, program.mem.get(), nullptr, nullptr, nullptr, 0.0,
                             program.y.get(), h),
            DLM_SUCCESS);
  int flag = 0;
  const auto c_states = program.Steps(steps, &flag);
  ASSERT_GE(flag, 0) << DLMGetLastErrorMessage(mem);

  CxxRod cxx_rod(rod);
  cxx_rod.set_constant_mass(false);
  MechanicalRhs rhs(cxx_rod, MultiplierOptions());
  FixedStepOptions options;
  options.method = "merson";
  options.h = h;
  ErkFixedStepDriver driver(&rhs, options);
  Vector start(4);
  start << 1.1, 0.0, 0.0, 0.2;
  long mismatches = 0;
  driver.Run(0.0, start, steps, 1, [&](long step, double, const double* s) {
    if (step > 0) mismatches += std::vector<double>(s, s + 4) != c_states[step - 1];
  });
  long factorizations = 0;
  DLMGetNumFactorizations(mem, &factorizations);
  std::cout << "forces path: " << mismatches << " of " << steps
            << " states differ from ErkFixedStepDriver; " << factorizations
            << " factorisations (M and C M⁻¹ Cᵀ per evaluation)\n";
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(factorizations, rhs.counters().factorizations);
  DLMFree(&mem);
}

// The formulation setter takes effect: from radius 1.1 the discrete multiplier returns to the
// circle, the classical one keeps the start's violation, Baumgarte damps it.
TEST(CApi, FormulationSetterSelectsTheMultiplier) {
  const double h = 0.01;
  std::vector<double> final_P;
  for (int formulation : {DLM_DISCRETE, DLM_CLASSICAL, DLM_BAUMGARTE}) {
    Rod rod;
    Program program("merson", h, 1.1);
    void* mem = RodMemory(&rod);
    ASSERT_EQ(DLMSetFormulation(mem, formulation), DLM_SUCCESS);
    ASSERT_EQ(DLMSetBaumgarteGains(mem, 5.0, 5.0), DLM_SUCCESS);
    ASSERT_NO_FATAL_FAILURE(AttachAndStep(mem, &program, &rod, h, 200));
    double abs_P = 0.0;
    ASSERT_EQ(DLMComputeViolations(mem, 2.0, program.y.get(), &abs_P, nullptr), DLM_SUCCESS);
    final_P.push_back(abs_P);
    DLMFree(&mem);
  }
  std::cout << "|P| at t = 2 from |P| = 0.21: discrete " << final_P[0] << ", classical "
            << final_P[1] << ", Baumgarte (5, 5) " << final_P[2] << "\n";
  EXPECT_LT(final_P[0], 1e-8);
  EXPECT_GT(final_P[1], 0.1);
  EXPECT_LT(final_P[2], 0.1 * final_P[1]);
  EXPECT_GT(final_P[2], final_P[0]);
}

// A rheonomic rod of length l(t) = 1 + 0.1 sin t: P = |x|² − l², d = −P_t = 2 l l',
// Ċy − ḋ = 2 |y|² − 2 (l'² + l l'').
double RodLength(double t) { return 1.0 + 0.1 * std::sin(t); }
int CMovingConstraint(sunrealtype t, const sunrealtype* x, sunrealtype* P, void*) {
  P[0] = x[0] * x[0] + x[1] * x[1] - RodLength(t) * RodLength(t);
  return 0;
}
int CMovingTimeTerm(sunrealtype t, const sunrealtype*, sunrealtype* d, void*) {
  d[0] = 2.0 * RodLength(t) * 0.1 * std::cos(t);
  return 0;
}
int CMovingAcceleration(sunrealtype t, const sunrealtype*, const sunrealtype* y, sunrealtype* a,
                        void*) {
  const double dl = 0.1 * std::cos(t), ddl = -0.1 * std::sin(t);
  a[0] = 2.0 * (y[0] * y[0] + y[1] * y[1]) - 2.0 * (dl * dl + RodLength(t) * ddl);
  return 0;
}

// The time term reaches the multipliers: the moving rod's constraint is held to the level of a
// fixed rod (1e-8 over 2 s with merson, h = 0.01) only when d is used.
TEST(CApi, ConstraintTimeTermHoldsAMovingConstraint) {
  const double h = 0.01;
  std::vector<double> max_P;
  for (bool with_time_term : {true, false}) {
    Rod rod;
    Program program("merson", h, 1.0, 0.0);
    N_VGetArrayPointer(program.y.get())[2] = 0.1;  // C y = d at t = 0: y = (l'(0), 0)
    void* mem = nullptr;
    ASSERT_EQ(DLMCreate(2, 1, &mem), DLM_SUCCESS);
    DLMSetUserData(mem, &rod);
    DLMSetConstraintFn(mem, CMovingConstraint);
    DLMSetJacobianFn(mem, CJacobian);
    DLMSetAccelerationTermFn(mem, CMovingAcceleration);
    if (with_time_term) {
      ASSERT_EQ(DLMSetConstraintTimeFn(mem, CMovingTimeTerm), DLM_SUCCESS);
    }
    ASSERT_NO_FATAL_FAILURE(AttachAndStep(mem, &program, &rod, h, 200));
    max_P.push_back(0.0);
    DLMGetMaxViolations(mem, &max_P.back(), nullptr);
    DLMFree(&mem);
  }
  std::cout << "moving rod, max |P| at step starts over 2 s: with d " << max_P[0]
            << ", without d " << max_P[1] << "\n";
  EXPECT_LT(max_P[0], 1e-8);
  EXPECT_GT(max_P[1], 1e-4);
}

TEST(CApi, ReturnFlagNamesAreDistinct) {
  const std::vector<int> flags = {DLM_SUCCESS,         DLM_RECOVERABLE,   DLM_ILL_INPUT,
                                  DLM_SINGULAR_MATRIX, DLM_NON_FINITE,    DLM_CALLBACK_FAIL,
                                  DLM_INTEGRATOR_FAIL, DLM_MEM_NULL,      DLM_INTERNAL};
  std::vector<std::string> names;
  for (int flag : flags) {
    names.emplace_back(DLMGetReturnFlagName(flag));
    EXPECT_EQ(names.back().rfind("DLM_", 0), 0u);
    EXPECT_NE(names.back(), "DLM_UNKNOWN_FLAG") << flag;
    for (size_t i = 0; i + 1 < names.size(); ++i) EXPECT_NE(names[i], names.back());
  }
  EXPECT_STREQ(DLMGetReturnFlagName(12345), "DLM_UNKNOWN_FLAG");
  EXPECT_STREQ(DLMGetReturnFlagName(DLM_SINGULAR_MATRIX), "DLM_SINGULAR_MATRIX");
}

// The one-pass callback (DLMSetEvaluateFn) of the rod: every output it is asked for; counts its
// calls in a global.
long g_evaluate_calls = 0;
int CEvaluate(sunrealtype, const sunrealtype* x, const sunrealtype* y, const DLMEvaluation* out,
              void* ud) {
  const Rod& rod = *static_cast<Rod*>(ud);
  ++g_evaluate_calls;
  if (out->M) out->M[0] = rod.m, out->M[1] = 0.0, out->M[2] = 0.0, out->M[3] = rod.m;
  if (out->f) RodForces(rod, out->f);
  if (out->P) RodConstraint(rod, x, out->P);
  if (out->C) out->C[0] = 2.0 * x[0], out->C[out->ld_C] = 2.0 * x[1];
  if (out->d) out->d[0] = 0.0;
  if (out->acc) RodAcceleration(y, out->acc);
  return 0;
}

// With DLMSetEvaluateFn every RHS evaluation and every step start (P_n, V_n) makes one
// callback, and the run is the same as with one callback per quantity, bit for bit.
TEST(CApi, OnePassEvaluationMatchesPerQuantityCallbacksBitForBit) {
  const double h = 0.01;
  const long steps = 100;
  std::vector<std::vector<double>> runs[2];
  for (int one_pass = 0; one_pass < 2; ++one_pass) {
    Rod rod;
    rod.m = 2.0;
    Program program("rk4", h, 1.1, 0.2);
    void* mem = RodMemory(&rod);
    ASSERT_EQ(DLMSetMassFn(mem, CMass, /*constant=*/0), DLM_SUCCESS);
    ASSERT_EQ(DLMSetForcesFn(mem, CForces), DLM_SUCCESS);
    if (one_pass) {
      ASSERT_EQ(DLMSetEvaluateFn(mem, CEvaluate), DLM_SUCCESS);
    }
    ASSERT_EQ(DLMAttachERKStep(mem, program.mem.get(), nullptr, nullptr, nullptr, 0.0,
                               program.y.get(), h),
              DLM_SUCCESS);
    g_evaluate_calls = 0;
    int flag = 0;
    runs[one_pass] = program.Steps(steps, &flag);
    ASSERT_GE(flag, 0) << DLMGetLastErrorMessage(mem);
    std::cout << (one_pass ? "one pass" : "per quantity") << ": " << g_evaluate_calls
              << " one-pass callbacks in " << steps << " rk4 steps (expected 5 per step)\n";
    if (one_pass) {
      EXPECT_GE(g_evaluate_calls, 5 * steps);      // every stage and every step start
      EXPECT_LE(g_evaluate_calls, 5 * steps + 2);  // and the integrator's start-up calls
    } else {
      EXPECT_EQ(g_evaluate_calls, 0);
    }
    DLMFree(&mem);
  }
  EXPECT_TRUE(runs[0] == runs[1]);
}

}  // namespace
}  // namespace dlm

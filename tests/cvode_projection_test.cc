// SPDX-License-Identifier: BSD-3-Clause
// Tests of the baseline cvode-projection (comparisons/baselines/cvode_projection.h): CVODE BDF on
// the classical mechanical ODE with CVodeSetProjFn. On the planar pendulum (m = 1, l = 1,
// g = 9.8; docs/method.md §5) against the exact libration PendulumExact: motion and λ agree at a
// level set by rtol, and it falls with rtol (not in proportion); P and V stay at round-off over
// 240 s (about 100 periods) and do not grow; without the projection the same classical ODE
// drifts; an inconsistent start x = (2, 0) is pulled to the circle by the first projection. A
// sphere with a velocity-level row and an anisotropic mass checks every metric on nc = nv = 1, a
// tied knife edge the rheonomic and configuration-dependent-mass paths; a run's heap allocations do
// not depend on its number of steps. Every test prints what it measured.
#include "baselines/cvode_projection.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <initializer_list>
#include <string>
#include <vector>

#include "dlm/error.h"
#include "problems/pendulum.h"
#include "problems/pendulum_exact.h"
#include "support/test_models.h"

// Allocation counting (the projection must not allocate): malloc, calloc and realloc are
// interposed while a flag is set, as in no_allocation_test.cc, and each call is attributed by
// its caller's shared object: SUNDIALS' own (libsundials_*), or everything else (dlm, Eigen,
// the C++ library). Not with AddressSanitizer or ThreadSanitizer, which interpose malloc.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define DLM_COUNT_ALLOCATIONS 0
#else
#define DLM_COUNT_ALLOCATIONS 1
#include <dlfcn.h>

#include <cstring>

extern "C" void* __libc_malloc(size_t size);
extern "C" void* __libc_calloc(size_t count, size_t size);
extern "C" void* __libc_realloc(void* p, size_t size);
namespace {
bool g_counting = false;
bool g_in_hook = false;
long g_allocations = 0;           // callers outside SUNDIALS
long g_sundials_allocations = 0;  // callers in a libsundials_* shared object
void CountAllocation(void* caller) {
  if (!g_counting || g_in_hook) return;
  g_in_hook = true;
  Dl_info info;
  if (dladdr(caller, &info) != 0 && info.dli_fname != nullptr &&
      std::strstr(info.dli_fname, "libsundials") != nullptr) {
    ++g_sundials_allocations;
  } else {
    ++g_allocations;
  }
  g_in_hook = false;
}
}  // namespace
extern "C" void* malloc(size_t size) {
  CountAllocation(__builtin_return_address(0));
  return __libc_malloc(size);
}
extern "C" void* calloc(size_t count, size_t size) {
  CountAllocation(__builtin_return_address(0));
  return __libc_calloc(count, size);
}
extern "C" void* realloc(void* p, size_t size) {
  CountAllocation(__builtin_return_address(0));
  return __libc_realloc(p, size);
}
#endif

namespace dlm {
namespace {

constexpr double kMass = 1.0;
constexpr double kLength = 1.0;
constexpr double kGravity = 9.8;

Vector Vec(std::initializer_list<double> values) {
  Vector v(static_cast<Eigen::Index>(values.size()));
  int i = 0;
  for (double value : values) v[i++] = value;
  return v;
}

// The classical λ of the pendulum at an exact state (docs/method.md §3 with Y = M⁻¹):
// λ = −(C M⁻¹ Cᵀ)⁻¹ (C M⁻¹ B + Ċ y) = −(−2 g x₂ + 2 |y|²) m / (4 |x|²).
double ExactLambda(const PendulumExactState& s) {
  return -(-2.0 * kGravity * s.x[1] + 2.0 * s.y.squaredNorm()) * kMass / (4.0 * s.x.squaredNorm());
}

void PrintSummary(const char* what, const RunSummary& r, const CvodeProjectionStats& s) {
  std::printf(
      "%s: status %s, t_final %.6g, steps %ld, rhs %ld, setups %ld, rejected %ld (etf %ld, "
      "ncf %ld, projf %ld), projections %ld, max GN iters %d, max |P| %.3e, max |V| %.3e, "
      "max |dx| %.3e, max |dy| %.3e\n",
      what, ToString(r.status), r.t_final, r.steps, r.rhs_evals, r.factorizations, r.rejected_steps,
      s.error_test_failures, s.convergence_failures, s.projection_failures, s.projections,
      s.max_gauss_newton_iters, r.max_abs_P, r.max_abs_V, s.max_position_correction,
      s.max_velocity_correction);
  if (!r.ok()) std::printf("  message: %s\n", r.message.c_str());
}

// Largest deviations of a pendulum run from the exact solution over its outputs.
struct MotionError {
  double x = 0.0;       // max ‖x − x_exact‖∞
  double y = 0.0;       // max ‖y − y_exact‖∞
  double lambda = 0.0;  // max |λ − λ_exact|
  double P = 0.0;       // max |P| at the outputs
  double V = 0.0;       // max |V| at the outputs
  long outputs = 0;
};

MotionError PendulumMotionError(const CvodeProjectionOptions& options, double t_end,
                                double output_every, RunSummary* summary = nullptr,
                                CvodeProjectionStats* stats = nullptr) {
  const Pendulum pendulum(kMass, kLength, kGravity);
  const PendulumExact exact(kGravity, kLength, Eigen::Vector2d(1.0, 0.0),
                            Eigen::Vector2d(0.0, 0.0));
  CvodeProjection solver(pendulum, options);
  MotionError e;
  const RunSummary r =
      solver.Run(0.0, Vec({1.0, 0.0}), Vec({0.0, 0.0}), t_end, output_every,
                 [&](double t, ConstVectorRef x, ConstVectorRef y, ConstVectorRef lambda) {
                   const PendulumExactState s = exact.At(t);
                   e.x = std::max(e.x, (x - s.x).cwiseAbs().maxCoeff());
                   e.y = std::max(e.y, (y - s.y).cwiseAbs().maxCoeff());
                   e.lambda = std::max(e.lambda, std::abs(lambda[0] - ExactLambda(s)));
                   e.P = std::max(e.P, std::abs(x.squaredNorm() - kLength * kLength));
                   e.V = std::max(e.V, std::abs(2.0 * x.dot(y)));
                   ++e.outputs;
                 });
  EXPECT_TRUE(r.ok()) << r.message;
  if (summary != nullptr) *summary = r;
  if (stats != nullptr) *stats = solver.stats();
  return e;
}

TEST(CvodeProjectionOptionsTest, DefaultsAreValidAndBadValuesAreNamed) {
  std::string why;
  EXPECT_TRUE(CvodeProjectionOptions().IsValid(&why)) << why;
  CvodeProjectionOptions o;
  o.rtol = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("rtol"), std::string::npos) << why;
  o = CvodeProjectionOptions();
  o.atol_velocity = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("atol_velocity"), std::string::npos) << why;
  o = CvodeProjectionOptions();
  o.max_order = 6;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_order"), std::string::npos) << why;
  o = CvodeProjectionOptions();
  o.projection_tolerance = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  const Pendulum pendulum(kMass, kLength, kGravity);
  EXPECT_THROW(CvodeProjection(pendulum, o), Error);
}

TEST(CvodeProjectionTest, BadArgumentsThrowIllInput) {
  const Pendulum pendulum(kMass, kLength, kGravity);
  CvodeProjection solver(pendulum, CvodeProjectionOptions());
  EXPECT_THROW(solver.Run(0.0, Vec({1.0}), Vec({0.0, 0.0}), 1.0, 0.1, nullptr), Error);
  EXPECT_THROW(solver.Run(0.0, Vec({1.0, 0.0}), Vec({0.0, 0.0}), 0.0, 0.1, nullptr), Error);
  EXPECT_THROW(solver.Run(0.0, Vec({1.0, 0.0}), Vec({0.0, 0.0}), 1.0, -0.1, nullptr), Error);
}

// The largest speed of the swing from rest at x = (1, 0): √(2 g l), the velocity scale.
const double kSpeedScale = std::sqrt(2.0 * kGravity * kLength);
// The largest |λ| of that swing (at the bottom): 3 m g / (2 l).
const double kLambdaScale = 1.5 * kMass * kGravity / kLength;

// Output after every step on [0, 2] at rtol = 1e-6, 1e-8, 1e-10 (atol = rtol/100 for positions
// and velocities): the motion and λ against the exact libration, and P, V at every step end.
// Measured: max |x − x_exact| = 8.8, 14.4, 149 rtol; the y errors, over the speed scale 4.43,
// 8.2, 12.7, 150 rtol; the error does not fall in proportion to rtol (factors 61 and 9.7 per
// factor 100), as is usual for CVODE's local error control. P ≈ 1e-14 at 1e-6 (the square of
// the last Gauss–Newton update, about 1e-7), round-off below.
TEST(CvodeProjectionTest, PendulumMotionAgreesWithExactSolution) {
  const std::vector<double> rtols = {1e-6, 1e-8, 1e-10};
  std::vector<MotionError> errors;
  for (double rtol : rtols) {
    CvodeProjectionOptions o;
    o.rtol = rtol;
    o.atol = 1e-2 * rtol;
    o.atol_velocity = 1e-2 * rtol;
    RunSummary r;
    CvodeProjectionStats s;
    const MotionError e = PendulumMotionError(o, 2.0, 0.0, &r, &s);
    char what[64];
    std::snprintf(what, sizeof(what), "rtol %.0e, [0, 2]", rtol);
    PrintSummary(what, r, s);
    std::printf(
        "  outputs %ld: max |x - x_exact| %.3e (%.1f rtol), max |y - y_exact| %.3e "
        "(%.1f rtol x speed scale), max |lambda - lambda_exact| %.3e (%.1f rtol x "
        "lambda scale), max |P| %.3e, max |V| %.3e\n",
        e.outputs, e.x, e.x / rtol, e.y, e.y / (rtol * kSpeedScale), e.lambda,
        e.lambda / (rtol * kLambdaScale), e.P, e.V);
    EXPECT_EQ(e.outputs, r.steps + 1);  // the start and every accepted step
    EXPECT_EQ(r.rhs_evals, s.cvode_rhs_evals);
    EXPECT_EQ(s.projections, r.steps + s.error_test_failures + s.projection_failures);
    // Within 300 rtol everywhere (measured up to 150), within 30 rtol at rtol = 1e-8.
    const double level = rtol == 1e-8 ? 30.0 : 300.0;
    EXPECT_LT(e.x, level * rtol);
    EXPECT_LT(e.y, level * rtol * kSpeedScale);
    EXPECT_LT(e.lambda, level * rtol * kLambdaScale);
    EXPECT_LT(e.P, rtol == 1e-6 ? 1e-12 : 1e-14);
    EXPECT_LT(e.V, 1e-13);
    errors.push_back(e);
  }
  std::printf("  error quotients per factor 100 in rtol: x %.1f, %.1f; y %.1f, %.1f\n",
              errors[0].x / errors[1].x, errors[1].x / errors[2].x, errors[0].y / errors[1].y,
              errors[1].y / errors[2].y);
  // Tighter tolerances give smaller errors: at least 5× per factor 100 in rtol (measured 9.7–65).
  for (size_t i = 0; i + 1 < errors.size(); ++i) {
    EXPECT_GT(errors[i].x, 5.0 * errors[i + 1].x);
    EXPECT_GT(errors[i].y, 5.0 * errors[i + 1].y);
  }
}

// Outputs at t = 0.25 k are CVODE stop times: reached exactly, and each one a projected state.
TEST(CvodeProjectionTest, OutputTimesAreReachedExactly) {
  const Pendulum pendulum(kMass, kLength, kGravity);
  CvodeProjection solver(pendulum, CvodeProjectionOptions());
  std::vector<double> times;
  double max_P = 0.0;
  const RunSummary r = solver.Run(0.0, Vec({1.0, 0.0}), Vec({0.0, 0.0}), 2.0, 0.25,
                                  [&](double t, ConstVectorRef x, ConstVectorRef, ConstVectorRef) {
                                    times.push_back(t);
                                    max_P = std::max(max_P, std::abs(x.squaredNorm() - 1.0));
                                  });
  PrintSummary("outputs every 0.25 on [0, 2]", r, solver.stats());
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(times.size(), 9u);
  for (size_t k = 0; k < times.size(); ++k) EXPECT_EQ(times[k], 0.25 * static_cast<double>(k));
  EXPECT_EQ(r.t_final, 2.0);
  EXPECT_LT(max_P, 1e-14);
}

// 240 s, about 100 periods, defaults (rtol 1e-8), with and without the projection. Measured:
// projected, max |P| 2.2e-16 over the first 10 periods and 4.4e-16 over the last 10, max |V|
// 8.9e-16 in both; the bare classical ODE drifts from max |P| 4.5e-5 (first 10 periods) to
// 2.2e-3 (last 10), |V| from 3.6e-6 to 2.0e-5.
TEST(CvodeProjectionTest, ConstraintsStayAtRoundOffOverALongRunWithoutGrowth) {
  struct Blocks {
    double first_P = 0.0, last_P = 0.0, first_V = 0.0, last_V = 0.0, end_P = 0.0;
    RunSummary summary;
  };
  const double period =
      PendulumExact(kGravity, kLength, Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0.0, 0.0))
          .Period();
  auto run = [&](bool project) {
    CvodeProjectionOptions o;
    o.project = project;
    const Pendulum pendulum(kMass, kLength, kGravity);
    CvodeProjection solver(pendulum, o);
    Blocks b;
    b.summary = solver.Run(0.0, Vec({1.0, 0.0}), Vec({0.0, 0.0}), 240.0, 0.0,
                           [&](double t, ConstVectorRef x, ConstVectorRef y, ConstVectorRef) {
                             const double P = std::abs(x.squaredNorm() - 1.0);
                             const double V = std::abs(2.0 * x.dot(y));
                             if (t <= 10.0 * period) {
                               b.first_P = std::max(b.first_P, P);
                               b.first_V = std::max(b.first_V, V);
                             }
                             if (t >= 240.0 - 10.0 * period) {
                               b.last_P = std::max(b.last_P, P);
                               b.last_V = std::max(b.last_V, V);
                             }
                             b.end_P = P;
                           });
    PrintSummary(project ? "projected, [0, 240]" : "not projected, [0, 240]", b.summary,
                 solver.stats());
    std::printf(
        "  max |P| first 10 periods %.3e, last 10 periods %.3e, |P(240)| %.3e; max |V| "
        "first %.3e, last %.3e\n",
        b.first_P, b.last_P, b.end_P, b.first_V, b.last_V);
    return b;
  };
  const Blocks on = run(true);
  const Blocks off = run(false);
  ASSERT_TRUE(on.summary.ok()) << on.summary.message;
  ASSERT_TRUE(off.summary.ok()) << off.summary.message;
  // Projected: round-off in the first and in the last 10 periods alike.
  EXPECT_LT(on.summary.max_abs_P, 1e-14);
  EXPECT_LT(on.summary.max_abs_V, 1e-13);
  EXPECT_LT(on.last_P, 1e-14);
  EXPECT_LT(on.last_V, 1e-13);
  // Not projected: the same classical ODE drifts, and the drift grows.
  EXPECT_GT(off.end_P, 1e-4);
  EXPECT_GT(off.last_P, 10.0 * off.first_P);
  EXPECT_GT(off.summary.max_abs_P, 1e6 * on.summary.max_abs_P);
}

// x = (2, 0), y = 0: CVODE projects only after its first step. Measured with the defaults: the
// first step (h ≈ 1e-12) is projected onto the circle in 6 Gauss–Newton iterations (correction
// |Δx| = 1), after which the run is the pendulum from (1, 0) at rest; with at most 5 iterations
// every retry (h shrinks 4× each time) fails the same way and CVODE stops with
// CV_REPTD_PROJFUNC_ERR, reported in the summary.
TEST(CvodeProjectionTest, InconsistentStartIsProjectedAfterTheFirstStep) {
  const Pendulum pendulum(kMass, kLength, kGravity);
  const PendulumExact exact(kGravity, kLength, Eigen::Vector2d(1.0, 0.0),
                            Eigen::Vector2d(0.0, 0.0));
  CvodeProjection solver(pendulum, CvodeProjectionOptions());
  std::vector<double> ts, radii;
  double max_P_after_start = 0.0, max_x_error = 0.0;
  const RunSummary r = solver.Run(
      0.0, Vec({2.0, 0.0}), Vec({0.0, 0.0}), 2.0, 0.0,
      [&](double t, ConstVectorRef x, ConstVectorRef, ConstVectorRef) {
        ts.push_back(t);
        radii.push_back(x.norm());
        if (t > 0.0) {
          max_P_after_start = std::max(max_P_after_start, std::abs(x.squaredNorm() - 1.0));
          max_x_error = std::max(max_x_error, (x - exact.At(t).x).cwiseAbs().maxCoeff());
        }
      });
  PrintSummary("start x = (2, 0)", r, solver.stats());
  for (size_t i = 0; i < std::min<size_t>(ts.size(), 4); ++i) {
    std::printf("  output %zu: t = %.3e, |x| = %.17g\n", i, ts[i], radii[i]);
  }
  std::printf(
      "  first correction |dx| %.3e; after the start max |P| %.3e, max |x - x_exact "
      "from (1, 0)| %.3e (%.1f rtol)\n",
      solver.stats().first_position_correction, max_P_after_start, max_x_error, max_x_error / 1e-8);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_GE(ts.size(), 2u);
  EXPECT_EQ(r.max_abs_P, 3.0);  // the start itself: P = 2² − 1
  EXPECT_NEAR(solver.stats().first_position_correction, 1.0, 1e-6);
  EXPECT_LT(ts[1], 1e-6);  // the first accepted step is short
  EXPECT_NEAR(radii[1], 1.0, 1e-15);
  EXPECT_LT(max_P_after_start, 1e-14);
  // The rest of the run follows the swing from (1, 0) at rest (30 rtol, as for a consistent
  // start; the projected first state is (1, −g h²/2)-ish with h ≈ 1e-12).
  EXPECT_LT(max_x_error, 30.0 * 1e-8);

  CvodeProjectionOptions few;
  few.max_projection_iters = 5;
  CvodeProjection limited(pendulum, few);
  RunSummary failed;
  EXPECT_NO_THROW(failed = limited.Run(0.0, Vec({2.0, 0.0}), Vec({0.0, 0.0}), 2.0, 0.0, nullptr));
  PrintSummary("start x = (2, 0), max_projection_iters 5", failed, limited.stats());
  EXPECT_EQ(failed.status, ReturnCode::kIntegratorFailure);
  EXPECT_NE(failed.message.find("CV_REPTD_PROJFUNC_ERR"), std::string::npos) << failed.message;
  EXPECT_EQ(failed.t_final, 0.0);
  EXPECT_GT(limited.stats().projection_failures, 0);
}

// A point mass on the unit sphere with an anisotropic mass M = diag(1, 2, 3), gravity −m₂ g e₂
// and the velocity-level row A y = y₃ = 0 (nc = nv = 1): P = |x|² − 1, C = 2xᵀ, Ċy = 2|y|²,
// A = (0, 0, 1), b = 0, Ȧy − ḃ = 0. From x = (0.8, 0, 0.6), y = (0, 0.5, 0) it swings on the
// circle x₃ = 0.6.
class AnisotropicSphere : public MechanicalSystem {
 public:
  int nq() const override { return 3; }
  int nc() const override { return 1; }
  int nv() const override { return 1; }
  void Mass(double, ConstVectorRef, MatrixRef M) const override {
    M.setZero();
    M.diagonal() << 1.0, 2.0, 3.0;
  }
  bool HasConstantMass() const override { return true; }
  void Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const override {
    f << 0.0, -2.0 * kGravity, 0.0;
  }
  void Constraint(double, ConstVectorRef x, VectorRef P) const override {
    P[0] = x.squaredNorm() - 1.0;
  }
  void ConstraintJacobian(double, ConstVectorRef x, MatrixRef C) const override {
    C = 2.0 * x.transpose();
  }
  void AccelerationTerm(double, ConstVectorRef, ConstVectorRef y, VectorRef a) const override {
    a[0] = 2.0 * y.squaredNorm();
  }
  void VelocityConstraintMatrix(double, ConstVectorRef, MatrixRef A) const override {
    A << 0.0, 0.0, 1.0;
  }
  void VelocityConstraintRhs(double, ConstVectorRef, VectorRef b) const override { b[0] = 0.0; }
  void VelocityAccelerationTerm(double, ConstVectorRef, ConstVectorRef,
                                VectorRef a) const override {
    a[0] = 0.0;
  }
};

// Every metric keeps P, C y and A y at round-off on [0, 10] at rtol 1e-8 and converges to the
// same motion: each final state is compared with a reference run at rtol 1e-13 (two such
// references, inverse-mass with and identity without error projection, agree to 6e-10).
// Measured final-state errors: inverse-mass 1.7e-4, identity 8.8e-5, error-weights 3.0e-5 —
// larger than the pendulum's because the swing is beyond 90° (its period depends strongly on
// the energy, which BDF damps) and lasts about 7 periods. x₃ is not a position constraint: only
// y₃ is projected, so x₃ = 0.6 drifts at the tolerance level (measured up to 4.4e-7).
TEST(CvodeProjectionTest, EveryMetricKeepsHolonomicAndVelocityRows) {
  const AnisotropicSphere sphere;
  auto run = [&](const CvodeProjectionOptions& o, const char* label, double* max_x3_drift) {
    CvodeProjection solver(sphere, o);
    Vector final_state(6);
    double drift = 0.0;
    const RunSummary r =
        solver.Run(0.0, Vec({0.8, 0.0, 0.6}), Vec({0.0, 0.5, 0.0}), 10.0, 0.0,
                   [&](double, ConstVectorRef x, ConstVectorRef y, ConstVectorRef) {
                     final_state << x, y;
                     drift = std::max(drift, std::abs(x[2] - 0.6));
                   });
    PrintSummary(label, r, solver.stats());
    EXPECT_TRUE(r.ok()) << r.message;
    EXPECT_LT(r.max_abs_P, 1e-14);
    EXPECT_LT(r.max_abs_V, 1e-13);
    if (max_x3_drift != nullptr) *max_x3_drift = drift;
    return final_state;
  };
  CvodeProjectionOptions tight;
  tight.rtol = 1e-13;
  tight.atol = 1e-15;
  tight.atol_velocity = 1e-15;
  const Vector reference = run(tight, "reference (inverse-mass, rtol 1e-13)", nullptr);
  for (ProjectionMetric metric : {ProjectionMetric::kInverseMass, ProjectionMetric::kIdentity,
                                  ProjectionMetric::kErrorWeights}) {
    CvodeProjectionOptions o;
    o.metric = metric;
    double drift = 0.0;
    const double error = (run(o, ToString(metric), &drift) - reference).cwiseAbs().maxCoeff();
    std::printf("  final-state error against rtol 1e-13: %.3e, max |x3 - 0.6| %.3e\n", error,
                drift);
    EXPECT_LT(error, 1e-3);
    EXPECT_LT(drift, 1e-5);
  }
}

// The error projection (CVODE's default) against none, rtol 1e-8 on [0, 2]. Measured: both
// within 15 rtol of the exact motion (1.44e-7 and 1.32e-7) in 400 and 391 steps; with the error
// projected the corrections are 50× larger (max |Δy| 1.1e-6 against 2.1e-9, max |Δx| 1.6e-8
// against 2.9e-10), since the error test no longer sees the error normal to the manifold.
TEST(CvodeProjectionTest, ErrorProjectionOnAndOff) {
  std::vector<double> corrections;
  for (bool project_error : {true, false}) {
    CvodeProjectionOptions o;
    o.project_error = project_error;
    RunSummary r;
    CvodeProjectionStats s;
    const MotionError e = PendulumMotionError(o, 2.0, 0.0, &r, &s);
    PrintSummary(project_error ? "error projected" : "error not projected", r, s);
    std::printf("  max |x - x_exact| %.3e, max |y - y_exact| %.3e\n", e.x, e.y);
    EXPECT_LT(e.x, 30.0 * o.rtol);
    EXPECT_LT(e.y, 30.0 * o.rtol * kSpeedScale);
    EXPECT_LT(e.P, 1e-14);
    corrections.push_back(s.max_velocity_correction);
  }
  EXPECT_GT(corrections[0], 10.0 * corrections[1]);
}

// The tied knife edge (tests/support/test_models.h): a rheonomic holonomic row z = ε sin ωt, a
// nonholonomic row sin θ Ẋ − cos θ Ẏ = 0 and a configuration-dependent mass, from the
// consistent start x = 0, y = (0.5, 0, 0.2, εω) on [0, 5]: P and V at round-off for every
// metric. The linear position row is met exactly by the first Gauss–Newton update; a second
// iteration, with a zero update, is only the convergence test when the first update exceeds
// eps_proj.
TEST(CvodeProjectionTest, RheonomicAndNonholonomicRowsWithVariableMass) {
  const testing::TiedKnifeEdge knife;
  const double eps_omega = testing::TiedKnifeEdge::kEps * testing::TiedKnifeEdge::kOmega;
  for (ProjectionMetric metric : {ProjectionMetric::kInverseMass, ProjectionMetric::kIdentity,
                                  ProjectionMetric::kErrorWeights}) {
    CvodeProjectionOptions o;
    o.metric = metric;
    CvodeProjection solver(knife, o);
    const RunSummary r = solver.Run(0.0, Vec({0.0, 0.0, 0.0, 0.0}), Vec({0.5, 0.0, 0.2, eps_omega}),
                                    5.0, 0.0, nullptr);
    PrintSummary(ToString(metric), r, solver.stats());
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LT(r.max_abs_P, 1e-14);
    EXPECT_LT(r.max_abs_V, 1e-13);
    EXPECT_LE(solver.stats().max_gauss_newton_iters, 2);
  }
}

// Runs on [0, 1] and [0, 2] make the same number of heap allocations outside SUNDIALS: steps,
// right-hand sides, projections, error projections and outputs allocate nothing. For the
// pendulum with a variable-mass declaration (M factorised in every projection), the sphere with
// its velocity row, and every metric. SUNDIALS itself allocates per Jacobian: in 6.4.1
// cvLsDenseDQJac clones an empty N_Vector (3 mallocs) at every difference-quotient Jacobian;
// measured, the extra SUNDIALS allocations of the longer run are exactly 3 per extra Jacobian.
TEST(CvodeProjectionTest, StepsAllocateNothing) {
#if !DLM_COUNT_ALLOCATIONS
  GTEST_SKIP() << "malloc is interposed by the sanitizer";
#else
  // Control: an allocation made here (outside SUNDIALS) is seen and attributed.
  g_allocations = 0;
  g_counting = true;
  {
    std::vector<double> v(100);
    volatile double keep = v[7];
    (void)keep;
  }
  g_counting = false;
  EXPECT_GT(g_allocations, 0);

  const testing::PendulumWithVariableMass pendulum(kMass, kLength, kGravity);
  const AnisotropicSphere sphere;
  struct Case {
    const MechanicalSystem* system;
    Vector x0, y0;
  };
  const std::vector<Case> cases = {{&pendulum, Vec({1.0, 0.0}), Vec({0.0, 0.0})},
                                   {&sphere, Vec({0.8, 0.0, 0.6}), Vec({0.0, 0.5, 0.0})}};
  for (const Case& c : cases) {
    for (ProjectionMetric metric : {ProjectionMetric::kInverseMass, ProjectionMetric::kIdentity,
                                    ProjectionMetric::kErrorWeights}) {
      CvodeProjectionOptions o;
      o.metric = metric;
      CvodeProjection solver(*c.system, o);
      double sink = 0.0;
      const CvodeProjection::OutputFn output = [&](double t, ConstVectorRef x, ConstVectorRef,
                                                   ConstVectorRef lambda) {
        sink += t + x[0] + lambda[0];
      };
      long allocations[2] = {0, 0}, sundials[2] = {0, 0}, steps[2] = {0, 0}, jacobians[2] = {0, 0};
      for (int k = 0; k < 2; ++k) {
        g_allocations = 0;
        g_sundials_allocations = 0;
        g_counting = true;
        const RunSummary r = solver.Run(0.0, c.x0, c.y0, 1.0 + k, 0.0, output);
        g_counting = false;
        allocations[k] = g_allocations;
        sundials[k] = g_sundials_allocations;
        steps[k] = r.steps;
        jacobians[k] = solver.stats().jacobian_evals;
        EXPECT_TRUE(r.ok()) << r.message;
      }
      std::printf(
          "nq = %d, %s: outside SUNDIALS %ld and %ld allocations in %ld and %ld steps; "
          "SUNDIALS %ld and %ld, Jacobians %ld and %ld\n",
          c.system->nq(), ToString(metric), allocations[0], allocations[1], steps[0], steps[1],
          sundials[0], sundials[1], jacobians[0], jacobians[1]);
      EXPECT_GT(steps[1], steps[0] + 50);
      EXPECT_GT(sundials[0], 0);  // the counter works: CVODE's set-up allocates
      EXPECT_EQ(allocations[0], allocations[1]);
      EXPECT_EQ(sundials[1] - sundials[0], 3 * (jacobians[1] - jacobians[0]));  // SUNDIALS 6.4.1
      EXPECT_NE(sink, 0.0);
    }
  }
#endif
}

}  // namespace
}  // namespace dlm

// SPDX-License-Identifier: BSD-3-Clause
// InstallEigenSerialOps: each replaced operation gives what SUNDIALS' own serial operation gives
// (to round-off: the sums may associate differently), clones inherit the replacements, and
// linearcombination tolerates z aliasing X[0] and skips only terms whose coefficient is zero.
#include "dlm/internal/serial_vector_ops.h"
#include "dlm/internal/sundials_compat.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <random>

#include <sundials/sundials_context.h>

namespace dlm {
namespace {

struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
using Handle = std::unique_ptr<_generic_N_Vector, VectorDeleter>;

class SerialVectorOps : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_EQ(sun::CreateContext(&ctx_), 0); }
  void TearDown() override { SUNContext_Free(&ctx_); }
  // A serial vector of n (not a multiple of the chunk size) random entries.
  Handle Random(bool eigen_ops) {
    Handle v(N_VNew_Serial(kN, ctx_));
    for (int i = 0; i < kN; ++i) NV_Ith_S(v.get(), i) = dist_(rng_);
    if (eigen_ops) internal::InstallEigenSerialOps(v.get());
    return v;
  }
  static double MaxDiff(N_Vector a, N_Vector b) {
    double d = 0.0;
    for (int i = 0; i < kN; ++i) d = std::max(d, std::abs(NV_Ith_S(a, i) - NV_Ith_S(b, i)));
    return d;
  }
  static constexpr int kN = 1300;
  SUNContext ctx_ = nullptr;
  std::mt19937 rng_{7};
  std::uniform_real_distribution<double> dist_{-2.0, 2.0};
};

TEST_F(SerialVectorOps, SameResultsAsSundials) {
  Handle x = Random(true), y = Random(true), w = Random(true);
  Handle ours(N_VClone(x.get()));  // a clone: must carry the replaced operations
  Handle theirs(N_VNew_Serial(kN, ctx_));
  ASSERT_EQ(ours->ops->nvlinearsum, x->ops->nvlinearsum);
  ASSERT_NE(ours->ops->nvlinearsum, theirs->ops->nvlinearsum);

  N_VLinearSum(0.3, x.get(), -1.7, y.get(), ours.get());
  N_VLinearSum_Serial(0.3, x.get(), -1.7, y.get(), theirs.get());
  EXPECT_LT(MaxDiff(ours.get(), theirs.get()), 1e-15);
  N_VScale(2.5, x.get(), ours.get());
  N_VScale_Serial(2.5, x.get(), theirs.get());
  EXPECT_EQ(MaxDiff(ours.get(), theirs.get()), 0.0);
  N_VConst(4.0, ours.get());
  N_VConst_Serial(4.0, theirs.get());
  EXPECT_EQ(MaxDiff(ours.get(), theirs.get()), 0.0);
  const double norm = N_VWrmsNorm(x.get(), w.get());
  const double expected = N_VWrmsNorm_Serial(x.get(), w.get());
  std::cout << "wrms norm " << norm << " against " << expected << "\n";
  EXPECT_NEAR(norm, expected, 1e-14 * expected);
  EXPECT_NEAR(N_VWSqrSumLocal(x.get(), w.get()), N_VWSqrSumLocal_Serial(x.get(), w.get()),
              1e-12 * N_VWSqrSumLocal_Serial(x.get(), w.get()));
}

TEST_F(SerialVectorOps, LinearCombinationWithAliasAndZeroCoefficients) {
  Handle a = Random(true), b = Random(true), c = Random(true), d = Random(true);
  double coefficients[4] = {1.0, 0.5, 0.0, -2.0};
  Handle expected(N_VNew_Serial(kN, ctx_));
  N_Vector X[4] = {a.get(), b.get(), c.get(), d.get()};
  ASSERT_EQ(N_VLinearCombination_Serial(4, coefficients, X, expected.get()), 0);
  Handle z(N_VClone(a.get()));
  ASSERT_EQ(N_VLinearCombination(4, coefficients, X, z.get()), 0);
  const double separate = MaxDiff(z.get(), expected.get());
  ASSERT_EQ(N_VLinearCombination(4, coefficients, X, a.get()), 0);  // z = X[0]
  const double aliased = MaxDiff(a.get(), expected.get());
  std::cout << "linear combination: |Δ| " << separate << ", aliased |Δ| " << aliased << "\n";
  EXPECT_LT(separate, 1e-14);
  EXPECT_LT(aliased, 1e-14);
  EXPECT_EQ(N_VLinearCombination(0, coefficients, X, z.get()), -1);
}

// UseEigenSerialOps, what the drivers call, replaces the table exactly when the build option
// DLM_EIGEN_VECTOR_OPS is on, and leaves SUNDIALS' operations otherwise.
TEST_F(SerialVectorOps, UseFollowsTheBuildOption) {
  Handle v(N_VNew_Serial(kN, ctx_));
  Handle plain(N_VNew_Serial(kN, ctx_));
  internal::UseEigenSerialOps(v.get());
  std::cout << "DLM_EIGEN_VECTOR_OPS " << (internal::EigenSerialOpsEnabled() ? "ON" : "OFF")
            << "\n";
  if (internal::EigenSerialOpsEnabled()) {
    EXPECT_NE(v->ops->nvlinearsum, plain->ops->nvlinearsum);
    EXPECT_NE(v->ops->nvlinearcombination, plain->ops->nvlinearcombination);
  } else {
    EXPECT_EQ(v->ops->nvlinearsum, plain->ops->nvlinearsum);
    EXPECT_EQ(v->ops->nvlinearcombination, plain->ops->nvlinearcombination);
  }
}

}  // namespace
}  // namespace dlm

// SPDX-License-Identifier: BSD-3-Clause
// Proves that the RHS hot path allocates nothing (docs/style.md): malloc, calloc and realloc are
// interposed for this test program and count while a flag is set; BeginStep and Evaluate are
// then called many times for every formulation and weighting. A control shows the counter
// works. Not built with sanitizers, which interpose malloc themselves.
#include <gtest/gtest.h>

#include <cstddef>
#include <iostream>
#include <vector>

#include "dlm/internal/first_order_rhs.h"
#include "dlm/internal/mechanical_rhs.h"
#include "problems/pendulum.h"
#include "support/allocation_counter.h"
#include "support/test_models.h"


namespace dlm {
namespace {

using testing::CountAllocations;

TEST(NoAllocation, CounterSeesAllocations) {
  const long n = CountAllocations([] {
    std::vector<double> v(100);
    volatile double sink = v[7];
    (void)sink;
  });
  EXPECT_GT(n, 0);
}

TEST(NoAllocation, RhsEvaluationAllocatesNothing) {
  Pendulum constant_mass(1.0, 1.0, 9.8);
  testing::PendulumWithVariableMass variable_mass(1.0, 1.0, 9.8);
  for (const MechanicalSystem* system :
       {static_cast<const MechanicalSystem*>(&constant_mass),
        static_cast<const MechanicalSystem*>(&variable_mass)}) {
    for (Formulation f : {Formulation::kDiscrete, Formulation::kClassical}) {
      for (Weighting w : {Weighting::kInverseMass, Weighting::kIdentity}) {
        MultiplierOptions options;
        options.formulation = f;
        options.x_weight = w;
        MechanicalRhs rhs(*system, options);
        Vector s(4), s_dot(4), P(1), V(1);
        s << 0.6, -0.8, 0.8, 0.6;
        const long n = CountAllocations([&] {
          for (int i = 0; i < 1000; ++i) {
            rhs.BeginStep(0.01 * i, s.data(), 0.01);
            rhs.Evaluate(0.01 * i, s.data(), s_dot.data());
            rhs.EvaluateForOutput(0.01 * i, s.data());
            rhs.Violations(0.01 * i, s.data(), P, V);
          }
        });
        std::cout << ToString(f) << ", X = " << ToString(w)
                  << (system->HasConstantMass() ? ", constant M" : ", variable M") << ": " << n
                  << " allocations in 1000 steps\n";
        EXPECT_EQ(n, 0);
      }
    }
  }
}

void UserWeight(double, ConstVectorRef, MatrixRef W) {
  W.setIdentity();
  W *= 2.0;
}

// Velocity-level rows, a rheonomic holonomic row, variable mass, every formulation and
// weighting, user weights included.
TEST(NoAllocation, GeneralMechanicalEvaluationAllocatesNothing) {
  testing::TiedKnifeEdge knife_edge;
  for (Formulation f : {Formulation::kDiscrete, Formulation::kClassical,
                        Formulation::kBaumgarte}) {
    for (Weighting w : {Weighting::kInverseMass, Weighting::kIdentity, Weighting::kUser}) {
      MultiplierOptions options;
      options.formulation = f;
      options.x_weight = w;
      options.y_weight = w;
      options.x_matrix = UserWeight;
      options.y_matrix = UserWeight;
      MechanicalRhs rhs(knife_edge, options);
      Vector s(8), s_dot(8), P(1), V(2);
      s << 0.1, 0.2, 0.3, 0.05, 1.0, 0.5, 0.4, -0.2;
      const long n = CountAllocations([&] {
        for (int i = 0; i < 500; ++i) {
          rhs.BeginStep(0.01 * i, s.data(), 0.01);
          rhs.Evaluate(0.01 * i, s.data(), s_dot.data());
          rhs.Violations(0.01 * i, s.data(), P, V);
        }
      });
      std::cout << "knife edge, " << ToString(f) << ", X = Y = " << ToString(w) << ": " << n
                << " allocations\n";
      EXPECT_EQ(n, 0);
    }
  }
}

TEST(NoAllocation, FirstOrderEvaluationAllocatesNothing) {
  testing::CircleFlow flow;
  for (Weighting w : {Weighting::kInverseMass, Weighting::kIdentity, Weighting::kUser}) {
    MultiplierOptions options;
    options.z_weight = w;
    options.z_matrix = UserWeight;
    FirstOrderRhs rhs(flow, options);
    Vector x(2), x_dot(2), P(1), V(0);
    x << 0.6, 0.9;
    const long n = CountAllocations([&] {
      for (int i = 0; i < 500; ++i) {
        rhs.BeginStep(0.01 * i, x.data(), 0.01);
        rhs.Evaluate(0.01 * i, x.data(), x_dot.data());
        rhs.Violations(0.01 * i, x.data(), P, V);
      }
    });
    std::cout << "first-order, Z = " << ToString(w) << ": " << n << " allocations\n";
    EXPECT_EQ(n, 0);
  }
}

}  // namespace
}  // namespace dlm

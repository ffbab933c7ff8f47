// SPDX-License-Identifier: BSD-3-Clause
// Tests of PendulumExact, the exact elliptic-function solution of the planar
// pendulum: against an independent classical RK4 integration of
// theta'' = -(g/l) sin(theta) written here, against the arithmetic-geometric
// mean formula for the period and its small-amplitude series, for consistency
// at t = 0, after whole periods and in energy, and for rejection of bad input.

#include "problems/pendulum_exact.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace dlm {
namespace {

constexpr double kPi = 3.14159265358979323846;

// One start of the pendulum: gravity, rod length, start angle from the downward
// vertical and signed tangential start speed (y0 = speed (cos, sin)(theta0)).
struct Start {
  std::string name;
  double g;
  double l;
  double theta0;
  double speed;

  Eigen::Vector2d X0() const {
    return l * Eigen::Vector2d(std::sin(theta0), -std::cos(theta0));
  }
  Eigen::Vector2d Y0() const {
    return speed * Eigen::Vector2d(std::cos(theta0), std::sin(theta0));
  }
};

// The paper's default start, x0 = (1, 0), y0 = (0, 0), written out directly.
const Start kDefault{"default x0=(1,0) y0=(0,0)", 9.8, 1.0, kPi / 2, 0.0};
const Start kMovingPositive{"theta0=0.3 speed=+1.5", 9.8, 1.0, 0.3, 1.5};
const Start kMovingNegative{"theta0=0.3 speed=-1.5", 9.8, 1.0, 0.3, -1.5};
const Start kOtherScales{"g=3.7 l=0.6 theta0=-1 speed=+0.8", 3.7, 0.6, -1.0,
                         0.8};

// Energy per unit mass, |y|^2/2 + g x2.
double Energy(double g, const Eigen::Vector2d& x, const Eigen::Vector2d& y) {
  return 0.5 * y.squaredNorm() + g * x(1);
}

// Maximum deviations of PendulumExact::At from the RK4 reference.
struct Deviation {
  double theta = 0.0;
  double theta_dot = 0.0;
  double x = 0.0;
  double y = 0.0;
  int samples = 0;
};

// Integrates theta'' = -(g/l) sin(theta) with classical RK4, step h = 1e-4, to
// t = 3 and compares with PendulumExact::At every 100 steps (every 0.01 s).
Deviation CompareWithRk4(const Start& start) {
  const PendulumExact exact(start.g, start.l, start.X0(), start.Y0());
  const double w2 = start.g / start.l;
  const double h = 1e-4;
  const int steps = 30000;
  double theta = start.theta0;
  double omega = start.speed / start.l;
  Deviation dev;
  for (int n = 0; n <= steps; ++n) {
    if (n % 100 == 0) {
      const double t = n * h;
      const PendulumExactState s = exact.At(t);
      const Eigen::Vector2d x =
          start.l * Eigen::Vector2d(std::sin(theta), -std::cos(theta));
      const Eigen::Vector2d y =
          start.l * omega * Eigen::Vector2d(std::cos(theta), std::sin(theta));
      dev.theta = std::max(dev.theta, std::abs(s.theta - theta));
      dev.theta_dot = std::max(dev.theta_dot, std::abs(s.theta_dot - omega));
      dev.x = std::max(dev.x, (s.x - x).norm());
      dev.y = std::max(dev.y, (s.y - y).norm());
      ++dev.samples;
    }
    if (n == steps) break;
    const double k1t = omega;
    const double k1w = -w2 * std::sin(theta);
    const double k2t = omega + 0.5 * h * k1w;
    const double k2w = -w2 * std::sin(theta + 0.5 * h * k1t);
    const double k3t = omega + 0.5 * h * k2w;
    const double k3w = -w2 * std::sin(theta + 0.5 * h * k2t);
    const double k4t = omega + h * k3w;
    const double k4w = -w2 * std::sin(theta + h * k3t);
    theta += h / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
    omega += h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
  }
  return dev;
}

void ExpectAgreesWithRk4(const Start& start) {
  const Deviation dev = CompareWithRk4(start);
  std::cout << "[" << start.name << "] max |exact - RK4(h=1e-4)| over "
            << dev.samples << " times in [0,3]: theta " << dev.theta
            << ", theta_dot " << dev.theta_dot << ", x " << dev.x << ", y "
            << dev.y << "\n";
  EXPECT_EQ(dev.samples, 301);
  EXPECT_LT(dev.theta, 1e-9);
  EXPECT_LT(dev.theta_dot, 1e-9);
  EXPECT_LT(dev.x, 1e-9);
  EXPECT_LT(dev.y, 1e-9);
}

TEST(PendulumExactTest, DefaultStartMatchesRk4Integration) {
  ExpectAgreesWithRk4(kDefault);
}

TEST(PendulumExactTest, PositiveVelocityStartMatchesRk4Integration) {
  ExpectAgreesWithRk4(kMovingPositive);
}

TEST(PendulumExactTest, NegativeVelocityStartMatchesRk4Integration) {
  ExpectAgreesWithRk4(kMovingNegative);
}

TEST(PendulumExactTest, OtherGravityAndLengthMatchRk4Integration) {
  ExpectAgreesWithRk4(kOtherScales);
}

// K(k) = pi / (2 AGM(1, sqrt(1 - k^2))), so the period is
// 2 pi / (omega0 AGM(1, sqrt(1 - k^2))).
double AgmPeriod(double g, double l, double k) {
  double a = 1.0;
  double b = std::sqrt(1.0 - k * k);
  for (int i = 0; i < 40 && std::abs(a - b) > 1e-17 * a; ++i) {
    const double next_a = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = next_a;
  }
  return 2.0 * kPi / (std::sqrt(g / l) * a);
}

TEST(PendulumExactTest, DefaultPeriodMatchesAgmFormulaAndPaperValue) {
  const PendulumExact exact(9.8, 1.0, Eigen::Vector2d(1.0, 0.0),
                            Eigen::Vector2d(0.0, 0.0));
  // Released at rest from the horizontal, the amplitude is pi/2, so
  // k = sin(pi/4) = 1/sqrt(2).
  const double k_expected = 1.0 / std::sqrt(2.0);
  const double agm_period = AgmPeriod(9.8, 1.0, k_expected);
  std::cout << std::setprecision(16) << "default: k = " << exact.Modulus()
            << " (1/sqrt2 = " << k_expected << "), period = " << exact.Period()
            << ", AGM period = " << agm_period << ", relative difference "
            << std::abs(exact.Period() - agm_period) / agm_period << "\n"
            << std::setprecision(6);
  EXPECT_NEAR(exact.Modulus(), k_expected, 1e-15);
  EXPECT_NEAR(exact.Period(), agm_period, 1e-14 * agm_period);
  EXPECT_NEAR(exact.Period(), 2.369, 5e-4);
}

TEST(PendulumExactTest, MovingStartPeriodMatchesAgmFormula) {
  for (const Start& start : {kMovingPositive, kMovingNegative, kOtherScales}) {
    const PendulumExact exact(start.g, start.l, start.X0(), start.Y0());
    const double w0 = std::sqrt(start.g / start.l);
    const double omega = start.speed / start.l;
    const double k = std::sqrt(std::pow(std::sin(0.5 * start.theta0), 2) +
                               omega * omega / (4.0 * w0 * w0));
    const double agm_period = AgmPeriod(start.g, start.l, k);
    std::cout << "[" << start.name << "] k = " << exact.Modulus()
              << ", period = " << exact.Period() << ", relative difference to AGM "
              << std::abs(exact.Period() - agm_period) / agm_period << "\n";
    EXPECT_NEAR(exact.Modulus(), k, 1e-15);
    EXPECT_NEAR(exact.Period(), agm_period, 1e-14 * agm_period);
  }
}

TEST(PendulumExactTest, SmallAmplitudePeriodMatchesSeries) {
  // T = (2 pi / omega0) (1 + a^2/16 + 11 a^4/3072 + O(a^6)) for amplitude a.
  const double g = 9.8;
  const double l = 1.0;
  const double a = 0.01;
  const PendulumExact exact(
      g, l, l * Eigen::Vector2d(std::sin(a), -std::cos(a)), Eigen::Vector2d(0, 0));
  const double series = 2.0 * kPi / std::sqrt(g / l) *
                        (1.0 + a * a / 16.0 + 11.0 * std::pow(a, 4) / 3072.0);
  const double rel = std::abs(exact.Period() - series) / series;
  std::cout << "amplitude 0.01: period " << exact.Period() << ", series "
            << series << ", relative difference " << rel << "\n";
  EXPECT_LT(rel, 1e-13);
}

TEST(PendulumExactTest, AtZeroReproducesStart) {
  for (const Start& start :
       {kDefault, kMovingPositive, kMovingNegative, kOtherScales}) {
    const PendulumExact exact(start.g, start.l, start.X0(), start.Y0());
    const PendulumExactState s = exact.At(0.0);
    const double dx = (s.x - start.X0()).norm();
    const double dy = (s.y - start.Y0()).norm();
    const double dtheta = std::abs(s.theta - start.theta0);
    const double dtheta_dot = std::abs(s.theta_dot - start.speed / start.l);
    std::cout << "[" << start.name << "] At(0) - start: |dx| " << dx
              << ", |dy| " << dy << ", dtheta " << dtheta << ", dtheta_dot "
              << dtheta_dot << "\n";
    EXPECT_LT(dx, 1e-14);
    EXPECT_LT(dy, 1e-14);
    EXPECT_LT(dtheta, 1e-14);
    EXPECT_LT(dtheta_dot, 1e-14);
  }
}

TEST(PendulumExactTest, ReturnsToStartAfterWholePeriods) {
  for (const Start& start :
       {kDefault, kMovingPositive, kMovingNegative, kOtherScales}) {
    const PendulumExact exact(start.g, start.l, start.X0(), start.Y0());
    for (int periods : {1, 10, 100}) {
      const PendulumExactState s = exact.At(periods * exact.Period());
      const double dx = (s.x - start.X0()).norm();
      const double dy = (s.y - start.Y0()).norm();
      std::cout << "[" << start.name << "] At(" << periods
                << " T) - start: |dx| " << dx << ", |dy| " << dy << "\n";
      EXPECT_LT(dx, 1e-10);
      EXPECT_LT(dy, 1e-10);
    }
    // Half a period later the pendulum is at the mirror state of the start:
    // theta -> -theta and theta_dot -> -theta_dot.
    const PendulumExactState half = exact.At(0.5 * exact.Period());
    const double mirror = std::abs(half.theta + start.theta0) +
                          std::abs(half.theta_dot + start.speed / start.l);
    std::cout << "[" << start.name << "] At(T/2) mirror deviation " << mirror
              << "\n";
    EXPECT_LT(mirror, 1e-12);
  }
}

TEST(PendulumExactTest, EnergyIsConstantAlongSolution) {
  for (const Start& start :
       {kDefault, kMovingPositive, kMovingNegative, kOtherScales}) {
    const PendulumExact exact(start.g, start.l, start.X0(), start.Y0());
    const double e0 = Energy(start.g, start.X0(), start.Y0());
    double max_de = 0.0;
    double max_radius_error = 0.0;
    double max_radial_velocity = 0.0;
    for (int i = 0; i <= 2000; ++i) {
      const double t = 5.0 * exact.Period() * i / 2000.0 + 1e-3 * i;
      const PendulumExactState s = exact.At(t);
      max_de = std::max(max_de, std::abs(Energy(start.g, s.x, s.y) - e0));
      max_radius_error = std::max(max_radius_error, std::abs(s.x.norm() - start.l));
      max_radial_velocity = std::max(max_radial_velocity, std::abs(s.x.dot(s.y)));
    }
    std::cout << "[" << start.name << "] energy " << e0
              << ", max |E(t) - E(0)| " << max_de << ", max ||x| - l| "
              << max_radius_error << ", max |x . y| " << max_radial_velocity
              << "\n";
    EXPECT_LT(max_de, 1e-12);
    EXPECT_LT(max_radius_error, 1e-14);
    EXPECT_LT(max_radial_velocity, 1e-13);
  }
}

TEST(PendulumExactTest, RestAtBottomStaysPut) {
  const PendulumExact exact(9.8, 1.0, Eigen::Vector2d(0.0, -1.0),
                            Eigen::Vector2d(0.0, 0.0));
  double max_dev = 0.0;
  for (double t : {0.0, 0.7, 3.3, 100.0}) {
    const PendulumExactState s = exact.At(t);
    max_dev = std::max({max_dev, std::abs(s.theta), std::abs(s.theta_dot),
                        (s.x - Eigen::Vector2d(0.0, -1.0)).norm(), s.y.norm()});
  }
  std::cout << "rest at bottom: k = " << exact.Modulus() << ", max deviation "
            << max_dev << ", period " << exact.Period() << " (2 pi/omega0 = "
            << 2.0 * kPi / std::sqrt(9.8) << ")\n";
  EXPECT_EQ(exact.Modulus(), 0.0);
  EXPECT_EQ(max_dev, 0.0);
  EXPECT_NEAR(exact.Period(), 2.0 * kPi / std::sqrt(9.8), 1e-14);
}

// Returns the message of the std::invalid_argument thrown by the constructor,
// or "" if it did not throw that.
std::string ConstructionError(double g, double l, const Eigen::Vector2d& x0,
                              const Eigen::Vector2d& y0) {
  try {
    PendulumExact exact(g, l, x0, y0);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(PendulumExactTest, RejectsBadInput) {
  const Eigen::Vector2d x0(1.0, 0.0);
  const Eigen::Vector2d rest(0.0, 0.0);
  struct Case {
    std::string what;
    std::string message;
    std::string expected_word;
  };
  const Case cases[] = {
      {"g = 0", ConstructionError(0.0, 1.0, x0, rest), "g"},
      {"g = -9.8", ConstructionError(-9.8, 1.0, x0, rest), "g"},
      {"l = 0", ConstructionError(9.8, 0.0, Eigen::Vector2d(0, 0), rest), "l"},
      {"l = -1", ConstructionError(9.8, -1.0, x0, rest), "l"},
      {"off circle |x0| = 1.1",
       ConstructionError(9.8, 1.0, Eigen::Vector2d(1.1, 0.0), rest), "circle"},
      {"off circle by 1e-10",
       ConstructionError(9.8, 1.0, Eigen::Vector2d(1.0 + 1e-10, 0.0), rest),
       "circle"},
      {"radial velocity",
       ConstructionError(9.8, 1.0, x0, Eigen::Vector2d(0.5, 0.0)),
       "tangential"},
      {"slightly radial velocity",
       ConstructionError(9.8, 1.0, x0, Eigen::Vector2d(1e-9, 1.0)),
       "tangential"},
      {"rotation from the bottom, speed 10",
       ConstructionError(9.8, 1.0, Eigen::Vector2d(0.0, -1.0),
                         Eigen::Vector2d(10.0, 0.0)),
       "rotation"},
      {"separatrix: at rest upside down",
       ConstructionError(9.8, 1.0, Eigen::Vector2d(0.0, 1.0), rest),
       "separatrix"},
      {"NaN velocity",
       ConstructionError(9.8, 1.0, x0, Eigen::Vector2d(0.0, std::nan(""))),
       "y0"},
  };
  for (const Case& c : cases) {
    std::cout << c.what << " -> \"" << c.message << "\"\n";
    EXPECT_NE(c.message, "") << c.what << " did not throw";
    EXPECT_NE(c.message.find(c.expected_word), std::string::npos)
        << c.what << ": message does not mention " << c.expected_word;
  }
  // Just inside the libration region is accepted: speed 0.999 of the
  // separatrix speed 2 sqrt(g l) at the bottom.
  const double near_speed = 0.999 * 2.0 * std::sqrt(9.8);
  EXPECT_EQ(ConstructionError(9.8, 1.0, Eigen::Vector2d(0.0, -1.0),
                              Eigen::Vector2d(near_speed, 0.0)),
            "");
}

}  // namespace
}  // namespace dlm

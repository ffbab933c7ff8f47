// SPDX-License-Identifier: BSD-3-Clause
// Finite-difference checks of hand-written constraint derivatives (derivative_check.h). Not a hot
// path: it allocates freely.
#include "dlm/derivative_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <sstream>

#include "dlm/error.h"

namespace dlm {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// f(s), a vector function of one variable.
using Path = std::function<Vector(double s)>;

// f'(0) by central differences with one Richardson step: (4 D(h/2) − D(h)) / 3, with
// D(h) = (f(h) − f(−h)) / (2h). Error O(h⁴) + O(ε/h).
Vector FirstDerivative(const Path& f, double h) {
  const Vector d_h = (f(h) - f(-h)) / (2.0 * h);
  const Vector d_half = (f(0.5 * h) - f(-0.5 * h)) / h;
  return (4.0 * d_half - d_h) / 3.0;
}

// f''(0) by second central differences with one Richardson step: (4 D₂(h/2) − D₂(h)) / 3, with
// D₂(h) = (f(h) − 2 f(0) + f(−h)) / h². Error O(h⁴) + O(ε/h²).
Vector SecondDerivative(const Path& f, double h) {
  const Vector f0 = f(0.0);
  const Vector d_h = (f(h) - 2.0 * f0 + f(-h)) / (h * h);
  const double half = 0.5 * h;
  const Vector d_half = (f(half) - 2.0 * f0 + f(-half)) / (half * half);
  return (4.0 * d_half - d_h) / 3.0;
}

// "%.10g" of v.
std::string Number(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%.10g", v);
  return buffer;
}

// Compares model with fd entry by entry (the error measure of DerivativeCheck).
DerivativeCheck Compare(const std::string& quantity, const Matrix& model, const Matrix& fd,
                        bool is_vector, double scale_floor) {
  DerivativeCheck check;
  check.quantity = quantity;
  check.rows = static_cast<int>(model.rows());
  check.cols = static_cast<int>(model.cols());
  double scale = scale_floor;
  for (int i = 0; i < model.rows(); ++i) {
    for (int j = 0; j < model.cols(); ++j) {
      scale = std::max({scale, std::abs(model(i, j)), std::abs(fd(i, j))});
    }
  }
  for (int i = 0; i < model.rows(); ++i) {
    for (int j = 0; j < model.cols(); ++j) {
      const double a = model(i, j);
      const double b = fd(i, j);
      double abs_error = std::abs(a - b);
      double rel_error = abs_error / std::max({std::abs(a), std::abs(b), scale});
      if (std::isnan(abs_error)) abs_error = kInfinity;
      if (std::isnan(rel_error)) rel_error = kInfinity;
      check.max_abs_error = std::max(check.max_abs_error, abs_error);
      if (check.worst_row < 0 || rel_error > check.max_rel_error) {
        check.max_rel_error = rel_error;
        check.worst_row = i;
        check.worst_col = j;
        check.worst_model = a;
        check.worst_finite_difference = b;
      }
    }
  }
  if (check.worst_row >= 0) {
    char error[32];
    std::snprintf(error, sizeof(error), "%.1e", check.max_rel_error);
    std::ostringstream os;
    os << quantity << "(" << check.worst_row;
    if (!is_vector) os << "," << check.worst_col;
    os << "): model " << Number(check.worst_model) << ", finite difference "
       << Number(check.worst_finite_difference) << " (relative error " << error << ")";
    check.worst = os.str();
  }
  return check;
}

void ThrowIfInvalid(const DerivativeCheckOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw Error(ReturnCode::kIllInput, "CheckDerivatives: " + why);
}

// Step s along the direction (y, 1): s = step · min(time_scale, max(1, ‖x‖∞) / ‖y‖∞).
double PathStep(ConstVectorRef x, ConstVectorRef y, double step, double time_scale) {
  const double y_norm = y.size() > 0 ? y.lpNorm<Eigen::Infinity>() : 0.0;
  const double x_scale = std::max(1.0, x.size() > 0 ? x.lpNorm<Eigen::Infinity>() : 0.0);
  double s = time_scale;
  if (y_norm > 0.0) s = std::min(s, x_scale / y_norm);
  return step * s;
}

// C (m×n) by differences of P in each x_j, and d = −P_t by the difference in t; P(t, x) → m.
void ConstraintDifferences(const std::function<Vector(double, const Vector&)>& P, double t,
                           const Vector& x, const DerivativeCheckOptions& options, Matrix* C,
                           Vector* d) {
  const int n = static_cast<int>(x.size());
  for (int j = 0; j < n; ++j) {
    const double h = options.first_step * std::max(1.0, std::abs(x[j]));
    C->col(j) = FirstDerivative(
        [&](double s) {
          Vector xs = x;
          xs[j] += s;
          return P(t, xs);
        },
        h);
  }
  *d = -FirstDerivative([&](double s) { return P(t + s, x); },
                        options.first_step * options.time_scale);
}

}  // namespace

bool DerivativeCheckOptions::IsValid(std::string* why) const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  std::string message;
  if (!positive(first_step)) {
    message = "first_step must be finite and positive; got " + Number(first_step);
  } else if (!positive(second_step)) {
    message = "second_step must be finite and positive; got " + Number(second_step);
  } else if (!positive(time_scale)) {
    message = "time_scale must be finite and positive; got " + Number(time_scale);
  } else if (!positive(scale_floor)) {
    message = "scale_floor must be finite and positive; got " + Number(scale_floor);
  }
  if (why != nullptr) *why = message;
  return message.empty();
}

bool DerivativeReport::ok(double tol) const {
  for (const DerivativeCheck& check : checks) {
    if (!(check.max_rel_error <= tol)) return false;
  }
  return true;
}

const DerivativeCheck* DerivativeReport::Worst() const {
  const DerivativeCheck* worst = nullptr;
  for (const DerivativeCheck& check : checks) {
    if (worst == nullptr || check.max_rel_error > worst->max_rel_error) worst = &check;
  }
  return worst;
}

std::string DerivativeReport::ToString() const {
  std::ostringstream os;
  for (const DerivativeCheck& check : checks) {
    char errors[96];
    std::snprintf(errors, sizeof(errors), "max abs error %.1e, max relative error %.1e",
                  check.max_abs_error, check.max_rel_error);
    os << check.quantity << " (" << check.rows << "x" << check.cols << "): " << errors;
    if (!check.worst.empty()) os << "; worst " << check.worst;
    os << "\n";
  }
  return os.str();
}

DerivativeReport CheckDerivatives(const MechanicalSystem& system, double t, ConstVectorRef x,
                                  ConstVectorRef y, const DerivativeCheckOptions& options) {
  ThrowIfInvalid(options);
  CheckState(system, x, y, "CheckDerivatives");
  const int n = system.nq();
  const int m = system.nc();
  const int nv = system.nv();
  const Vector x0 = x;
  const Vector y0 = y;
  auto P = [&](double ts, const Vector& xs) {
    Vector p(m);
    system.Constraint(ts, xs, p);
    return p;
  };

  DerivativeReport report;
  Matrix C_model(m, n), C_fd(m, n);
  Vector d_model(m), d_fd(m), acc_model(m);
  system.ConstraintJacobian(t, x0, C_model);
  system.ConstraintTimeTerm(t, x0, d_model);
  system.AccelerationTerm(t, x0, y0, acc_model);
  ConstraintDifferences(P, t, x0, options, &C_fd, &d_fd);
  const double s = PathStep(x0, y0, options.second_step, options.time_scale);
  // Ċy − ḋ = φ''(0), φ(s) = P(x + s y, t + s) (docs/method.md §3).
  const Vector acc_fd = SecondDerivative([&](double u) { return P(t + u, x0 + u * y0); }, s);
  report.checks.push_back(Compare("C", C_model, C_fd, false, options.scale_floor));
  report.checks.push_back(Compare("d", d_model, d_fd, true, options.scale_floor));
  report.checks.push_back(Compare("Cdot*y-ddot", acc_model, acc_fd, true, options.scale_floor));

  if (nv > 0) {
    // Ȧy − ḃ = ψ'(0), ψ(s) = A(x + s y, t + s) y − b(x + s y, t + s), y held fixed.
    auto psi = [&](double u) {
      const Vector xs = x0 + u * y0;
      Matrix A(nv, n);
      Vector b(nv);
      system.VelocityConstraintMatrix(t + u, xs, A);
      system.VelocityConstraintRhs(t + u, xs, b);
      return Vector(A * y0 - b);
    };
    Vector vacc_model(nv);
    system.VelocityAccelerationTerm(t, x0, y0, vacc_model);
    const Vector vacc_fd = FirstDerivative(psi, s);
    report.checks.push_back(
        Compare("Adot*y-bdot", vacc_model, vacc_fd, true, options.scale_floor));
  }
  return report;
}

DerivativeReport CheckDerivatives(const FirstOrderSystem& system, double t, ConstVectorRef x,
                                  const DerivativeCheckOptions& options) {
  ThrowIfInvalid(options);
  const int n = system.nx();
  const int m = system.nc();
  if (x.size() != n || !x.allFinite()) {
    std::ostringstream os;
    os << "CheckDerivatives: x must have " << n << " finite components; got " << x.size()
       << (x.allFinite() ? "" : " (not all finite)");
    throw Error(ReturnCode::kIllInput, os.str());
  }
  const Vector x0 = x;
  auto P = [&](double ts, const Vector& xs) {
    Vector p(m);
    system.Constraint(ts, xs, p);
    return p;
  };
  Matrix C_model(m, n), C_fd(m, n);
  Vector d_model(m), d_fd(m);
  system.ConstraintJacobian(t, x0, C_model);
  system.ConstraintTimeTerm(t, x0, d_model);
  ConstraintDifferences(P, t, x0, options, &C_fd, &d_fd);
  DerivativeReport report;
  report.checks.push_back(Compare("C", C_model, C_fd, false, options.scale_floor));
  report.checks.push_back(Compare("d", d_model, d_fd, true, options.scale_floor));
  return report;
}

}  // namespace dlm

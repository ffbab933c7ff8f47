// SPDX-License-Identifier: BSD-3-Clause
// The CSV rows and the JSON summary of an ensemble.
#include "apps/dlm/ensemble_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>

#include "apps/cli/text_escape.h"
#include "dlm/formulation.h"

namespace dlm {
namespace {

// %.17g: the shortest form that reads back to the same double.
std::string Num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

// A JSON number, or null for NaN and Inf (which JSON cannot hold).
std::string JsonNum(double v) { return std::isfinite(v) ? Num(v) : "null"; }

template <typename Values>
std::string JsonArray(const Values& values) {
  std::string s = "[";
  for (long i = 0; i < static_cast<long>(values.size()); ++i) {
    s += (i == 0 ? "" : ", ") + JsonNum(static_cast<double>(values[i]));
  }
  return s + "]";
}

}  // namespace

std::vector<std::string> EnsembleColumns(int nx, int ny) {
  std::vector<std::string> columns = {"member", "status", "t_end"};
  for (int i = 0; i < nx; ++i) columns.push_back("x" + std::to_string(i));
  for (int i = 0; i < ny; ++i) columns.push_back("y" + std::to_string(i));
  for (const char* c : {"max_abs_P", "max_abs_V", "steps", "message"}) columns.emplace_back(c);
  return columns;
}

std::string EnsembleCsvRow(const MemberResult& r, int nx, int ny) {
  std::string row = std::to_string(r.member) + (r.ok() ? ",ok," : ",failed,") + Num(r.t_end);
  for (int i = 0; i < nx; ++i) row += "," + (r.ok() ? Num(r.x[i]) : std::string());
  for (int i = 0; i < ny; ++i) row += "," + (r.ok() ? Num(r.y[i]) : std::string());
  row += "," + Num(r.max_abs_P) + "," + Num(r.max_abs_V) + "," + std::to_string(r.steps) + ",";
  if (!r.ok()) row += CsvQuote(std::string(ToString(r.status)) + ": " + r.message);
  return row;
}

std::vector<double> Percentiles(std::vector<double> values, const std::vector<double>& p) {
  std::vector<double> result(p.size(), std::nan(""));
  if (values.empty()) return result;
  std::sort(values.begin(), values.end());
  for (size_t i = 0; i < p.size(); ++i) {
    const double position = p[i] / 100.0 * static_cast<double>(values.size() - 1);
    const size_t below = static_cast<size_t>(std::floor(position));
    const size_t above = std::min(below + 1, values.size() - 1);
    const double fraction = position - static_cast<double>(below);
    result[i] = values[below] + fraction * (values[above] - values[below]);
  }
  return result;
}

double Percentile(std::vector<double> values, double p) {
  return Percentiles(std::move(values), {p})[0];
}

EnsembleSummary SummariseEnsemble(const std::vector<MemberResult>& results, int nx, int ny,
                                  const std::vector<double>& percentiles) {
  EnsembleSummary s;
  s.percentiles = percentiles;
  std::vector<const MemberResult*> ok;
  for (const MemberResult& r : results) {
    if (r.ok()) {
      ok.push_back(&r);
    } else {
      s.failed_members.push_back(r.member);
    }
  }
  std::sort(s.failed_members.begin(), s.failed_members.end());
  s.ok = static_cast<long>(ok.size());
  s.failed = static_cast<long>(s.failed_members.size());

  // Final states as rows of X (n × nx) and Y (n × ny).
  const long n = s.ok;
  Matrix X(n, nx), Y(n, ny);
  std::vector<double> P(n), V(n), dx(n), dy(n);
  for (long k = 0; k < n; ++k) {
    X.row(k) = ok[k]->x.transpose();
    Y.row(k) = ok[k]->y.transpose();
    P[k] = ok[k]->max_abs_P;
    V[k] = ok[k]->max_abs_V;
  }
  const double nan = std::nan("");
  s.x_mean = n > 0 ? Vector(X.colwise().mean().transpose()) : Vector::Constant(nx, nan);
  s.y_mean = n > 0 ? Vector(Y.colwise().mean().transpose()) : Vector::Constant(ny, nan);
  const Matrix Xc = X.rowwise() - s.x_mean.transpose();
  const Matrix Yc = Y.rowwise() - s.y_mean.transpose();
  const double dof = static_cast<double>(n - 1);
  s.x_std = n > 1 ? Vector((Xc.colwise().squaredNorm() / dof).cwiseSqrt().transpose())
                  : Vector::Constant(nx, nan);
  s.y_std = n > 1 ? Vector((Yc.colwise().squaredNorm() / dof).cwiseSqrt().transpose())
                  : Vector::Constant(ny, nan);
  for (long k = 0; k < n; ++k) {
    dx[k] = Xc.row(k).norm();
    dy[k] = Yc.row(k).norm();
  }
  s.max_abs_P = Percentiles(std::move(P), percentiles);
  s.max_abs_V = Percentiles(std::move(V), percentiles);
  s.position_distance = Percentiles(std::move(dx), percentiles);
  s.velocity_distance = Percentiles(std::move(dy), percentiles);
  return s;
}

std::string EnsembleSummaryJson(const EnsembleSummary& s, const EnsembleOptions& o) {
  const SimulationRequest& r = o.request;
  std::ostringstream j;
  j << "{\n  \"problem\": " << JsonString(r.problem) << ",\n  \"solver\": " << JsonString(r.solver)
    << ",\n  \"formulation\": " << JsonString(ToString(r.multipliers.formulation))
    << ",\n  \"method\": " << JsonString(r.stepping.method)
    << ",\n  \"step\": " << JsonNum(r.stepping.h) << ",\n  \"rtol\": " << JsonNum(r.rtol)
    << ",\n  \"atol\": " << JsonNum(r.atol) << ",\n  \"t_end\": " << JsonNum(r.t_end)
    << ",\n  \"members\": " << o.members << ",\n  \"seed\": " << o.seed
    << ",\n  \"sigma_x\": " << JsonNum(o.sigma_x) << ",\n  \"sigma_y\": " << JsonNum(o.sigma_y)
    << ",\n  \"ok\": " << s.ok << ",\n  \"failed\": " << s.failed
    << ",\n  \"failed_members\": " << JsonArray(s.failed_members)
    << ",\n  \"percentiles\": " << JsonArray(s.percentiles)
    << ",\n  \"max_abs_P\": " << JsonArray(s.max_abs_P)
    << ",\n  \"max_abs_V\": " << JsonArray(s.max_abs_V)
    << ",\n  \"position_distance_from_mean\": " << JsonArray(s.position_distance)
    << ",\n  \"velocity_distance_from_mean\": " << JsonArray(s.velocity_distance)
    << ",\n  \"final_mean\": {\"x\": " << JsonArray(s.x_mean) << ", \"y\": " << JsonArray(s.y_mean)
    << "},\n  \"final_std\": {\"x\": " << JsonArray(s.x_std) << ", \"y\": " << JsonArray(s.y_std)
    << "}\n}";
  return j.str();
}

}  // namespace dlm

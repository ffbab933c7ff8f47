// SPDX-License-Identifier: BSD-3-Clause
// The ratio tables of `dlm compare` (compare_ratios.h).
#include "drivers/compare_ratios.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>

#include "apps/cli/csv_file.h"

namespace dlm {
namespace {

std::string Label(const MethodSpec& s) {
  return s.solver + "/" + s.formulation + "/" + s.method + "/" + s.knob;
}

// The rows grouped by method (Label), each in sweep order; *order: the labels as first met.
std::map<std::string, std::vector<const Row*>> Sweeps(const std::vector<Row>& rows,
                                                      std::vector<std::string>* order) {
  std::map<std::string, std::vector<const Row*>> sweeps;
  for (const Row& r : rows) {
    const std::string label = Label(r.spec);
    if (!sweeps.count(label)) order->push_back(label);
    sweeps[label].push_back(&r);
  }
  return sweeps;
}

// The time at which one method's sweep reaches `target` (see the top of the header), or NaN.
double TimeAt(const std::vector<const Row*>& sweep, double target, MatchOn match) {
  std::vector<ErrorTime> points;
  for (const Row* r : sweep) {
    if (!r->summary.ok()) continue;
    const double error = match == MatchOn::kPositions        ? r->err_x
                         : match == MatchOn::kFinalPositions ? r->err_final_x
                                                             : r->err_xy();
    points.push_back({error, r->wall_min});
  }
  return LowerEnvelopeAt(points, target).seconds;
}

void Keep(double t, const std::string& label, double* best, std::string* best_label) {
  if (std::isfinite(t) && (!std::isfinite(*best) || t < *best)) {
    *best = t;
    *best_label = label;
  }
}

std::string Num(double v) {
  if (!std::isfinite(v)) return "nan";
  char b[64];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

}  // namespace

double InterpolatedTime(const std::vector<ErrorTime>& sweep, double target) {
  const ErrorTime* before = nullptr;
  for (const ErrorTime& p : sweep) {
    if (!(p.error >= 0.0) || !std::isfinite(p.error) || !(p.seconds > 0.0) ||
        !std::isfinite(p.seconds)) {
      continue;
    }
    if (p.error <= target) {
      if (before == nullptr || p.error == 0.0 || !(before->error > p.error)) return p.seconds;
      const double s = (std::log(target) - std::log(before->error)) /
                       (std::log(p.error) - std::log(before->error));
      return std::exp(std::log(before->seconds) +
                      s * (std::log(p.seconds) - std::log(before->seconds)));
    }
    before = &p;
  }
  return NAN;
}

double EnvelopeAt::Interpolate(double v_below, double v_above) const {
  if (above < 0 || fraction == 1.0) return v_below;
  return std::exp((1.0 - fraction) * std::log(v_above) + fraction * std::log(v_below));
}

EnvelopeAt LowerEnvelopeAt(const std::vector<ErrorTime>& sweep, double target) {
  std::vector<int> usable;
  for (size_t i = 0; i < sweep.size(); ++i) {
    const ErrorTime& p = sweep[i];
    if (p.error >= 0.0 && std::isfinite(p.error) && p.seconds > 0.0 && std::isfinite(p.seconds)) {
      usable.push_back(static_cast<int>(i));
    }
  }
  std::sort(usable.begin(), usable.end(), [&](int a, int b) {
    return sweep[a].error < sweep[b].error ||
           (sweep[a].error == sweep[b].error && sweep[a].seconds < sweep[b].seconds);
  });
  // The envelope: each point faster than every point of smaller error.
  std::vector<int> envelope;
  for (int i : usable) {
    if (envelope.empty() || sweep[i].seconds < sweep[envelope.back()].seconds) {
      envelope.push_back(i);
    }
  }
  EnvelopeAt at;
  for (size_t k = 0; k < envelope.size(); ++k) {
    if (sweep[envelope[k]].error > target) {
      if (k == 0) return at;  // nothing at or below the target
      at.above = envelope[k];
      break;
    }
    at.below = envelope[k];
  }
  if (at.below < 0) return at;
  const ErrorTime& lo = sweep[at.below];
  at.seconds = lo.seconds;
  if (at.above < 0 || lo.error == 0.0) {
    at.above = -1;
    return at;
  }
  const ErrorTime& hi = sweep[at.above];
  // Weight of `below` in log-log: 0 at the error of `above`, 1 at that of `below`.
  at.fraction = (std::log(target) - std::log(hi.error)) / (std::log(lo.error) - std::log(hi.error));
  at.seconds = at.Interpolate(lo.seconds, hi.seconds);
  return at;
}

std::vector<RatioLine> RatioTables(const std::vector<Row>& rows) {
  std::vector<std::string> order;
  std::map<std::string, std::vector<const Row*>> sweeps = Sweeps(rows, &order);
  std::vector<RatioLine> lines;
  for (MatchOn match : {MatchOn::kPositions, MatchOn::kPositionsAndVelocities}) {
    for (double target : {1e-4, 1e-5, 1e-6, 1e-7, 1e-8}) {
      RatioLine line;
      line.match = match;
      line.target = target;
      for (const std::string& label : order) {
        const std::vector<const Row*>& sweep = sweeps[label];
        const MethodSpec& spec = sweep.front()->spec;
        const double t = TimeAt(sweep, target, match);
        if (spec.solver == "dlm" && spec.formulation == "discrete") {
          Keep(t, label, &line.best_dlm, &line.best_dlm_config);
          if (IsToleranceOnlyDlm(spec))
            Keep(t, label, &line.adaptive_dlm, &line.adaptive_dlm_config);
        } else if (spec.solver == "cvode-projection") {
          Keep(t, label, &line.fastest_cvode, &line.fastest_cvode_config);
        } else if (spec.solver.rfind("ida-", 0) == 0) {
          Keep(t, label, &line.fastest_ida, &line.fastest_ida_config);
        }
      }
      lines.push_back(line);
    }
  }
  return lines;
}

void WriteRatios(const std::string& problem, const std::vector<RatioLine>& lines,
                 const std::string& path) {
  CsvFile csv(path);
  csv.WriteLine(
      "problem,matched_on,target_error,best_dlm_seconds,best_dlm_config,adaptive_dlm_seconds,"
      "adaptive_dlm_config,fastest_ida_seconds,fastest_ida_config,fastest_cvode_seconds,"
      "fastest_cvode_config,ida_over_best_dlm,ida_over_adaptive_dlm,cvode_over_best_dlm,"
      "cvode_over_adaptive_dlm,adaptive_over_best_dlm");
  std::cout << "speed ratios at matched error (time of the baseline / time of dlm; "
               "interpolated, compare_ratios.h):\n";
  MatchOn shown = MatchOn::kPositionsAndVelocities;
  for (const RatioLine& l : lines) {
    const char* on = l.match == MatchOn::kPositions ? "positions" : "positions+velocities";
    if (l.match != shown || &l == &lines.front()) {
      shown = l.match;
      std::printf("  matched on %s error:\n  %-8s %12s %12s %12s %12s %12s\n", on, "target",
                  "IDA/best", "IDA/adapt", "CVODE/best", "CVODE/adapt", "adapt/best");
    }
    const double r[5] = {l.fastest_ida / l.best_dlm, l.fastest_ida / l.adaptive_dlm,
                         l.fastest_cvode / l.best_dlm, l.fastest_cvode / l.adaptive_dlm,
                         l.adaptive_dlm / l.best_dlm};
    std::printf("  %-8.0e %12s %12s %12s %12s %12s\n", l.target, Num(r[0]).c_str(),
                Num(r[1]).c_str(), Num(r[2]).c_str(), Num(r[3]).c_str(), Num(r[4]).c_str());
    std::ostringstream os;
    os << problem << ',' << on << ',' << Num(l.target) << ',' << Num(l.best_dlm) << ','
       << l.best_dlm_config << ',' << Num(l.adaptive_dlm) << ',' << l.adaptive_dlm_config << ','
       << Num(l.fastest_ida) << ',' << l.fastest_ida_config << ',' << Num(l.fastest_cvode) << ','
       << l.fastest_cvode_config;
    for (double v : r) os << ',' << Num(v);
    csv.WriteLine(os.str());
  }
  csv.Commit();
}

std::vector<PeerLine> SimbodyRatioTables(const std::vector<Row>& rows) {
  std::vector<std::string> order;
  std::map<std::string, std::vector<const Row*>> sweeps = Sweeps(rows, &order);
  const bool any = std::any_of(rows.begin(), rows.end(), [](const Row& r) {
    return r.spec.solver.rfind("simbody-", 0) == 0;
  });
  std::vector<PeerLine> lines;
  if (!any) return lines;
  for (MatchOn match : {MatchOn::kFinalPositions, MatchOn::kPositions}) {
    for (double target : {1e-4, 1e-5, 1e-6, 1e-7, 1e-8}) {
      PeerLine line;
      line.match = match;
      line.target = target;
      std::string unused;
      for (const std::string& label : order) {
        const std::vector<const Row*>& sweep = sweeps[label];
        const MethodSpec& spec = sweep.front()->spec;
        const double t = TimeAt(sweep, target, match);
        if (label == "dlm/discrete/merson/rtol") line.dlm_merson = t;
        if (IsToleranceOnlyDlm(spec)) Keep(t, label, &line.adaptive_dlm, &line.adaptive_dlm_config);
        if (spec.solver == "simbody-pin") Keep(t, label, &line.simbody_pin, &unused);
        if (spec.solver == "simbody-cartesian") Keep(t, label, &line.simbody_cartesian, &unused);
      }
      lines.push_back(line);
    }
  }
  return lines;
}

void WriteSimbodyRatios(const std::string& problem, const std::vector<PeerLine>& lines,
                        const std::string& path) {
  CsvFile csv(path);
  csv.WriteLine(
      "problem,matched_on,target_error,dlm_merson_seconds,adaptive_dlm_seconds,"
      "adaptive_dlm_config,simbody_pin_seconds,simbody_cartesian_seconds,pin_over_dlm_merson,"
      "cartesian_over_dlm_merson,pin_over_adaptive_dlm,cartesian_over_adaptive_dlm");
  std::cout << "Simbody against dlm at matched error (time of Simbody / time of dlm; "
               "interpolated, compare_ratios.h):\n";
  for (const PeerLine& l : lines) {
    const char* on = l.match == MatchOn::kFinalPositions ? "final-positions" : "positions";
    if (&l == &lines.front() || l.match != (&l - 1)->match) {
      std::printf("  matched on the %s error:\n  %-8s %12s %12s %12s %12s\n",
                  l.match == MatchOn::kFinalPositions ? "final position" : "grid position",
                  "target", "pin/merson", "cart/merson", "pin/adapt", "cart/adapt");
    }
    const double r[4] = {l.simbody_pin / l.dlm_merson, l.simbody_cartesian / l.dlm_merson,
                         l.simbody_pin / l.adaptive_dlm, l.simbody_cartesian / l.adaptive_dlm};
    std::printf("  %-8.0e %12s %12s %12s %12s\n", l.target, Num(r[0]).c_str(), Num(r[1]).c_str(),
                Num(r[2]).c_str(), Num(r[3]).c_str());
    std::ostringstream os;
    os << problem << ',' << on << ',' << Num(l.target) << ',' << Num(l.dlm_merson) << ','
       << Num(l.adaptive_dlm) << ',' << l.adaptive_dlm_config << ',' << Num(l.simbody_pin) << ','
       << Num(l.simbody_cartesian);
    for (double v : r) os << ',' << Num(v);
    csv.WriteLine(os.str());
  }
  csv.Commit();
}

void WriteRequirement(const std::string& problem, const std::vector<Row>& rows, double requirement,
                      const std::string& path) {
  std::map<std::string, const Row*> loosest;
  std::vector<std::string> order;
  for (const Row& r : rows) {
    const std::string label = Label(r.spec);
    if (!loosest.count(label)) {
      order.push_back(label);
      loosest[label] = nullptr;
    }
    const bool meets = r.summary.ok() && r.err_x <= requirement;
    if (meets && (loosest[label] == nullptr || r.knob_value > loosest[label]->knob_value)) {
      loosest[label] = &r;
    }
  }
  CsvFile csv(path);
  csv.WriteLine(
      "problem,requirement,solver,formulation,method,knob,loosest_knob_meeting,error_positions,"
      "error_velocities,steps,wall_min_seconds");
  std::cout << "loosest knob value meeting the requirement " << Num(requirement)
            << " on the position error (step h or rtol):\n";
  for (const std::string& label : order) {
    const Row* r = loosest[label];
    std::printf("  %-58s %10s  error %-10s\n", label.c_str(),
                r ? Num(r->knob_value).c_str() : "none", r ? Num(r->err_x).c_str() : "-");
    const Row& any = *std::find_if(rows.begin(), rows.end(),
                                   [&](const Row& x) { return Label(x.spec) == label; });
    std::ostringstream os;
    os << problem << ',' << Num(requirement) << ',' << any.spec.solver << ','
       << any.spec.formulation << ',' << any.spec.method << ',' << any.spec.knob << ','
       << (r ? Num(r->knob_value) : "nan") << ',' << (r ? Num(r->err_x) : "nan") << ','
       << (r ? Num(r->err_y) : "nan") << ',' << (r ? std::to_string(r->summary.steps) : "nan")
       << ',' << (r ? Num(r->wall_min) : "nan");
    csv.WriteLine(os.str());
  }
  csv.Commit();
}

}  // namespace dlm

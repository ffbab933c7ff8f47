// SPDX-License-Identifier: BSD-3-Clause
// The plan of `dlm compare` for each problem (compare_setup.h).
#include "drivers/compare_setup.h"

#include <cmath>

#include "baselines/baseline_setup.h"
#include "drivers/simulation.h"

namespace dlm {
namespace {

std::vector<double> Geometric(double loose, double tight, int per_decade) {
  std::vector<double> v;
  const double decades = std::log10(loose / tight);
  const int n = static_cast<int>(std::lround(decades * per_decade));
  for (int i = 0; i <= n; ++i) {
    v.push_back(loose * std::pow(10.0, -static_cast<double>(i) / per_decade));
  }
  return v;
}

// Tolerances per decade of every tolerance sweep (the fixed steps are 1-2-5 grids: 3 too).
constexpr int kPerDecade = 3;

std::vector<double> EveryNth(const std::vector<double>& v, size_t n) {
  std::vector<double> r;
  for (size_t i = 0; i < v.size(); i += n) r.push_back(v[i]);
  return r;
}

}  // namespace

ProblemSetup SetupFor(const std::string& name, const ParameterValues& overrides, bool quick) {
  ProblemSetup s;
  s.name = name;
  s.params = overrides;
  if (name == "pendulum") {
    s.t_end = 10.0;
    s.hs = {0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001};
    s.rtols = Geometric(1e-3, 1e-11, kPerDecade);
    s.alpha = s.beta = 5.0;  // ω0 = 3.1 rad/s; β h ≤ 0.5 over the sweep
  } else if (name == "andrews") {
    s.t_end = 0.03;
    s.hs = {1e-3, 5e-4, 2e-4, 1e-4, 5e-5, 2e-5, 1e-5};
    s.rtols = Geometric(1e-3, 1e-11, kPerDecade);
    s.alpha = s.beta = 1000.0;  // the motion's time scale ~1e-3 s; β h ≤ 1 over the sweep
  } else if (name == "caraxis") {
    s.t_end = 3.0;
    s.hs = {0.05, 0.02, 0.01, 5e-3, 2e-3, 1e-3, 5e-4, 2e-4, 1e-4};
    s.rtols = Geometric(1e-3, 1e-11, kPerDecade);
    s.alpha = s.beta = 20.0;  // springs near 45 rad/s; β h ≤ 1 over the sweep
  } else if (name == "chain") {
    if (!s.params.count("links")) s.params["links"] = 100;
    s.t_end = 2.0;
    s.hs = {1e-2, 5e-3, 2e-3, 1e-3, 5e-4, 2e-4};
    s.rtols = Geometric(1e-3, 1e-10, kPerDecade);
    s.base_rtols = Geometric(1e-3, 1e-11, kPerDecade);
    s.alpha = s.beta = 20.0;
  } else if (name == "n-four-bar") {
    // IFToMM A02: 400 outputs on [0, 20], B0 within 1e-3 at each; the flat start is singular.
    s.t_end = 20.0;
    s.grid_intervals = 400;
    s.hs = {0.05, 0.025, 0.05 / 3.0, 0.0125, 0.01, 5e-3, 2.5e-3, 1e-3};
    s.rtols = Geometric(1e-3, 1e-10, kPerDecade);
    s.base_rtols = Geometric(1e-3, 1e-10, kPerDecade);
    s.alpha = s.beta = 10.0;  // ω₀ = 3.3 rad/s, peak crank rate 6.7 rad/s; β h ≤ 0.5
    s.point = {0, 1};
    s.requirement = 1e-3;
    if (s.params.count("flat") && s.params.at("flat") != 0.0) {
      s.rank_deficient = RankDeficient::kLeastSquares;
    }
  } else {
    // Any other mechanical problem: a generic sweep on [0, 1].
    s.t_end = 1.0;
    s.hs = {0.01, 5e-3, 2e-3, 1e-3, 5e-4};
    s.rtols = Geometric(1e-3, 1e-10, kPerDecade);
    s.alpha = s.beta = 10.0;
  }
  if (s.base_rtols.empty()) s.base_rtols = Geometric(1e-3, 1e-12, kPerDecade);
  if (quick) {
    s.hs = EveryNth(s.hs, 3);
    s.rtols = EveryNth(s.rtols, 3 * kPerDecade);  // one per three decades
    s.base_rtols = EveryNth(s.base_rtols, 3 * kPerDecade);
  }
  return s;
}

Vector ProblemSetup::Scored(ConstVectorRef v) const {
  if (point.empty()) return v;
  Vector s(point.size());
  for (size_t i = 0; i < point.size(); ++i) s[i] = v[point[i]];
  return s;
}

std::vector<MethodSpec> MethodsFor(const ProblemSetup& s) {
  std::vector<MethodSpec> m;
  const std::vector<std::string> fixed = {"rk4", "ARKODE_DORMAND_PRINCE_7_4_5",
                                          "ARKODE_VERNER_8_5_6"};
  const std::vector<std::string> adaptive = {"merson", "ARKODE_DORMAND_PRINCE_7_4_5",
                                             "ARKODE_VERNER_8_5_6"};
  for (const std::string& t : fixed) m.push_back({"dlm", "discrete", t, "h", s.hs});
  for (const std::string& t : adaptive) m.push_back({"dlm", "discrete", t, "rtol", s.rtols});
  m.push_back({"dlm", "discrete", kCvodeAdamsMethod, "rtol", s.rtols});
  // Simbody (simbody_stepper.h; SimbodySolverNames() from drivers/simulation.h), when built with
  // it, beside dlm's adaptive merson: RungeKuttaMerson on the pin-joint tree, and on the
  // Cartesian DAE up to 100 links (it factors G M⁻¹ Gᵀ densely: 0.57 s per evaluation at 1000).
  if (!SimbodySolverNames().empty() && (s.name == "pendulum" || s.name == "chain")) {
    m.push_back({"simbody-pin", "pin", "merson", "rtol", s.rtols});
    const double links = s.params.count("links") ? s.params.at("links") : 1.0;
    if (links <= kSimbodyCartesianMaxLinks) {
      m.push_back({"simbody-cartesian", "rod", "merson", "rtol", s.rtols});
    }
  }
  for (const char* f : {"classical", "baumgarte"}) {
    m.push_back({"dlm", f, "rk4", "h", s.hs});
    m.push_back({"dlm", f, "ARKODE_DORMAND_PRINCE_7_4_5", "rtol", s.rtols});
  }
  // The explicit alternative: the classical multiplier projected after every step, with the
  // tables of the classical rows (fixed rk4; DP5 under ERKStep's own step control).
  m.push_back({"erk-projection", "projection", "rk4", "h", s.hs});
  m.push_back({"erk-projection", "projection", "ARKODE_DORMAND_PRINCE_7_4_5", "rtol", s.rtols});
  m.push_back({"cvode-projection", "projection", "bdf-newton", "rtol", s.base_rtols});
  m.push_back({"cvode-projection", "projection", "bdf-fixed-point", "rtol", s.base_rtols});
  // IDA: each formulation with each variant of the error weights (baseline_setup.h), IDA's
  // defaults first under the plain method name "bdf".
  for (const char* f : {"index3", "index2", "ggl"}) {
    for (IdaWeights w : AllIdaWeights()) {
      m.push_back({std::string("ida-") + f, f, MethodName(w), "rtol", s.base_rtols});
    }
  }
  return m;
}

bool IsToleranceOnlyDlm(const MethodSpec& spec) {
  return spec.solver == "dlm" && spec.formulation == "discrete" && spec.knob == "rtol";
}

}  // namespace dlm

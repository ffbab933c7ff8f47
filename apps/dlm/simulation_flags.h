// SPDX-License-Identifier: BSD-3-Clause
// The command-line flags that describe one simulation — problem, parameters, start, solver,
// multiplier formulation and weightings, method, step or tolerances, end time — registered on a
// CLI11 subcommand and turned into a SimulationRequest. `dlm run` and `dlm ensemble` both use
// them, so the two commands accept the same flags with the same checks and messages.
#ifndef DLM_APPS_DLM_SIMULATION_FLAGS_H_
#define DLM_APPS_DLM_SIMULATION_FLAGS_H_

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "drivers/simulation.h"

namespace dlm {

// The values of the simulation flags as parsed, before they are checked.
struct SimulationFlags {
  std::string solver = "dlm";             // --solver
  std::string simbody_integrator = "merson";  // --simbody-integrator
  std::string problem = "pendulum";       // --problem
  std::vector<std::string> params;        // --param NAME=VALUE, repeatable
  std::vector<double> x0, y0;             // --x0, --y0 (empty: the problem's defaults)
  std::string formulation = "discrete";   // --formulation
  std::string x_weight = "inverse-mass";  // --x-weight
  std::string y_weight = "inverse-mass";  // --y-weight
  std::string z_weight = "inverse-mass";  // --z-weight
  std::string linear_solver = "auto";     // --linear-solver
  std::string rank_deficient = "error";   // --rank-deficient
  std::optional<double> inconsistency_tolerance;  // --inconsistency-tolerance (unset: the default)
  std::optional<double> alpha, beta;      // --alpha, --beta (Baumgarte gains)
  std::string method = "merson";          // --method
  double step = 0.0;                      // --step H (0: not given)
  double rtol = 0.0;                      // --rtol R (0: not given)
  double atol = 0.0;                      // --atol A
  double t_end = 0.0;                     // --t-end T (required, > 0)
  std::string baseline_linear_solver = "auto";  // --baseline-linear-solver
  std::string ida_weights = "auto";          // --ida-weights
};

// Registers the simulation flags on `cmd`, writing into `*flags` (which must outlive `cmd`).
void AddSimulationFlags(CLI::App* cmd, SimulationFlags* flags);

// Checks the parsed flags and builds the request (output_every left at 0). `cmd` is the
// subcommand they were registered on; it tells which flags were given, so that flags of
// --solver dlm given with a baseline are refused by name. Throws Error(kIllInput) with a
// message naming the flag and what it expects.
SimulationRequest BuildSimulationRequest(const SimulationFlags& flags, const CLI::App& cmd);

}  // namespace dlm

#endif  // DLM_APPS_DLM_SIMULATION_FLAGS_H_

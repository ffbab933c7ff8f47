// SPDX-License-Identifier: BSD-3-Clause
// dlm bench rhs: the cost of ONE right-hand side evaluation of a small dense model, dlm's
// MechanicalRhs beside the hand-written floor (drivers/small_floor.h), and ERKStep's own
// overhead per stage, in an isolated loop:
//
//   dlm bench rhs [--problem andrews|caraxis|pendulum] [--evaluations N] [--csv FILE|-]
//                 [--no-instructions]
//
// CSV columns: problem,variant,ns_per_rhs,instructions_per_rhs. Variants: `dlm` (the RHS that
// `dlm run` uses for the problem: MechanicalRhs, discrete multiplier, X = Y = M⁻¹), `floor`,
// and `erkstep-stage` (ERKStep rk4 in fixed steps with an RHS that writes zeros: ARKODE's work
// per stage — vector operations and bookkeeping — on the SUNDIALS it is linked with).
// ns_per_rhs is the wall time of the loop over the evaluations (steady_clock, the fastest of
// three loops). instructions_per_rhs is from callgrind: the program runs itself twice under
// `valgrind --tool=callgrind` with the hidden flag --count-only (2000 and 4000 evaluations of
// one variant, nothing else timed) and divides the difference of the "Collected" totals by
// 2000, which removes start-up and set-up; empty when valgrind is not on PATH or with
// --no-instructions. The figures and their commands: docs/notes/small_systems.md.
#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <regex>
#include <sstream>
#include <string>

#include "dlm/internal/erk_setup.h"
#include "dlm/error.h"
#include "dlm/internal/sundials_compat.h"
#include "drivers/commands.h"
#include "drivers/small_floor.h"
#include "problems/andrews.h"
#include "problems/caraxis.h"
#include "problems/pendulum.h"
#include "problems/problem_registry.h"

namespace dlm {
namespace {

struct BenchRhsFlags {
  std::string problem = "andrews";
  long evaluations = 200000;
  std::string csv = "-";
  bool no_instructions = false;
  std::string count_only_variant;  // hidden: run `count_only` evaluations of one variant
  long count_only = 0;
};

constexpr const char* kVariants[] = {"dlm", "floor", "erkstep-stage"};

// The floor for the problem's model (its sizes at compile time).
std::unique_ptr<SteppedRhs> MakeFloor(const std::string& problem, const MechanicalSystem& m) {
  if (problem == "andrews") {
    return std::make_unique<SmallFloorRhs<Andrews, 7, 6>>(dynamic_cast<const Andrews&>(m));
  }
  if (problem == "caraxis") {
    return std::make_unique<SmallFloorRhs<CarAxis, 4, 2>>(dynamic_cast<const CarAxis&>(m));
  }
  return std::make_unique<SmallFloorRhs<Pendulum, 2, 1>>(dynamic_cast<const Pendulum&>(m));
}

// An RHS that writes zeros: what ERKStep does around it is its own work.
int ZeroRhs(sunrealtype, N_Vector, N_Vector ydot, void*) {
  N_VConst(0.0, ydot);
  return 0;
}

// Runs `evaluations` evaluations (or ERKStep stages) of `variant` and returns the seconds the
// loop took.
double RunLoop(const BenchRhsFlags& flags, const std::string& variant, long evaluations) {
  const ProblemInstance p = MakeProblem(FindProblem(flags.problem), {});
  Vector state(2 * p.x0.size());
  state << p.x0, p.y0;
  const double h = flags.problem == "caraxis" ? 1e-3 : flags.problem == "andrews" ? 1e-5 : 1e-3;
  if (variant == "erkstep-stage") {
    internal::ErkStepMemory erk =
        internal::CreateFixedStepErk("rk4", ZeroRhs, nullptr, nullptr, 0.0, state, h);
    internal::CheckArk(sun::erk::SetMaxNumSteps(erk.mem.get(), evaluations), "ERKStepSetMaxNumSteps");
    double t = 0.0;
    const auto evolve = std::chrono::steady_clock::now();
    for (long s = 0; s < evaluations / 4; ++s) {
      internal::CheckArk(sun::erk::Evolve(erk.mem.get(), 1e30, erk.y.get(), &t, ARK_ONE_STEP),
                         "ERKStepEvolve");
    }
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - evolve).count();
  }
  MultiplierOptions options;
  std::unique_ptr<SteppedRhs> rhs =
      variant == "floor" ? MakeFloor(flags.problem, *p.mechanical) : p.MakeRhs(options);
  Vector dot(state.size());
  rhs->BeginStep(0.0, state.data(), h);
  const auto loop = std::chrono::steady_clock::now();
  for (long e = 0; e < evaluations; ++e) rhs->Evaluate(0.0, state.data(), dot.data());
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - loop).count();
}

// Instructions per evaluation of `variant` from two callgrind runs of this program; NaN when
// they cannot be had.
double CallgrindInstructions(const BenchRhsFlags& flags, const std::string& variant) {
  char self[4096];
  const ssize_t len = readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (len <= 0) return NAN;
  self[len] = '\0';
  const long counts[2] = {2000, 4000};
  double collected[2];
  for (int i = 0; i < 2; ++i) {
    const std::string command = "valgrind --tool=callgrind --callgrind-out-file=/dev/null '" +
                                std::string(self) + "' bench rhs --problem " + flags.problem +
                                " --count-only-variant " + variant + " --count-only " +
                                std::to_string(counts[i]) + " 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return NAN;
    std::string output;
    char buffer[512];
    while (fgets(buffer, sizeof(buffer), pipe)) output += buffer;
    if (pclose(pipe) != 0) return NAN;
    std::smatch match;
    if (!std::regex_search(output, match, std::regex("Collected : ([0-9]+)"))) return NAN;
    collected[i] = std::stod(match[1]);
  }
  return (collected[1] - collected[0]) / static_cast<double>(counts[1] - counts[0]);
}

bool HaveValgrind() { return std::system("valgrind --version > /dev/null 2>&1") == 0; }

int BenchRhs(const BenchRhsFlags& flags) {
  if (flags.problem != "andrews" && flags.problem != "caraxis" && flags.problem != "pendulum") {
    std::cerr << "dlm bench rhs: error: --problem " << flags.problem
              << " is not one of andrews, caraxis, pendulum\n";
    return kExitBadInput;
  }
  if (!flags.count_only_variant.empty()) {
    RunLoop(flags, flags.count_only_variant, flags.count_only);
    return kExitOk;
  }
  if (flags.evaluations < 8) {
    std::cerr << "dlm bench rhs: error: --evaluations " << flags.evaluations
              << " is too small; give at least 8\n";
    return kExitBadInput;
  }
  const bool instructions = !flags.no_instructions && HaveValgrind();
  std::ostringstream csv;
  csv << "problem,variant,ns_per_rhs,instructions_per_rhs\n";
  for (const char* variant : kVariants) {
    double best = INFINITY;
    for (int r = 0; r < 3; ++r) best = std::min(best, RunLoop(flags, variant, flags.evaluations));
    const long done =
        std::string(variant) == "erkstep-stage" ? flags.evaluations / 4 * 4 : flags.evaluations;
    csv << flags.problem << ',' << variant << ',' << 1e9 * best / static_cast<double>(done) << ',';
    if (instructions) {
      const double per = CallgrindInstructions(flags, variant);
      if (std::isfinite(per)) csv << per;
    }
    csv << '\n';
  }
  if (flags.csv == "-") {
    std::cout << csv.str();
  } else {
    std::ofstream out(flags.csv);
    out << csv.str();
    if (!out) {
      std::cerr << "dlm bench rhs: error: cannot write " << flags.csv << "\n";
      return kExitRunFailed;
    }
  }
  return kExitOk;
}

}  // namespace

CommandFn AddBenchRhsCommand(CLI::App& bench) {
  auto flags = std::make_shared<BenchRhsFlags>();
  CLI::App* cmd = bench.add_subcommand(
      "rhs",
      "Cost of one RHS evaluation of a small model: dlm beside the hand-written floor and "
      "ERKStep's own work per stage (ns and callgrind instructions)");
  cmd->add_option("--problem", flags->problem, "andrews, caraxis or pendulum")
      ->capture_default_str();
  cmd->add_option("--evaluations", flags->evaluations, "Evaluations per timed loop")
      ->capture_default_str();
  cmd->add_option("--csv", flags->csv, "Result CSV file, or - for standard output")
      ->capture_default_str();
  cmd->add_flag("--no-instructions", flags->no_instructions,
                "Do not run callgrind for instructions_per_rhs");
  cmd->add_option("--count-only-variant", flags->count_only_variant)->group("");
  cmd->add_option("--count-only", flags->count_only)->group("");
  return [flags] { return BenchRhs(*flags); };
}

}  // namespace dlm

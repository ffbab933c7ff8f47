// SPDX-License-Identifier: BSD-3-Clause
// c_api_chain_cost: cost per step of the N-link chain given to a C program's ERKStep through the
// C API (dlm_c.h) against `dlm run` on the same chain, measured in one run:
//
//   c_api_chain_cost [N=2000] [STEPS=500] [REPEATS=5] [DLM=the dlm of this build]
//
// C API: the chain of adapters/examples/c_chain_model.h as a sparse model — CSR pattern and
// values, NO mass call (M = I), f = NULL — attached to the program's ERKStep with classical RK4
// (an ARKodeButcherTable) in fixed steps h = 0.002; the time of STEPS ERKStepEvolve(ARK_ONE_STEP)
// calls, divided by STEPS. dlm run: `dlm run --problem chain --param links=N --param
// theta0=pi/2 --method rk4 --step 0.002 --t-end STEPS*0.002 --stats-csv F` (the same chain and
// start, straight along +x at rest), its wall_seconds divided by its steps. The two alternate
// REPEATS times; the minimum of each is kept. Prints both, their ratio (the target: within 1.3)
// and the load average before and after (the machine may be shared).
#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "c_chain_model.h"
#include "dlm/dlm_c.h"
#include "dlm/internal/sundials_compat.h"  // ERKStep* on 6.4, ARKode* on 7.x (inline only)

namespace {

namespace sun = dlm::internal::sun;
using Clock = std::chrono::steady_clock;
constexpr double kStep = 0.002;

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

// Seconds per step of STEPS steps through the C API, or a negative value on failure.
double CApiSecondsPerStep(int links, long steps, std::string* solver) {
  ChainModel chain = {links, 9.81};
  const int n = 2 * links;
  SUNContext ctx = nullptr;
  if (sun::CreateContext(&ctx) != 0) return -1.0;
  N_Vector y = N_VNew_Serial(2 * n, ctx);
  ChainStart(links, N_VGetArrayPointer(y));
  const double c[] = {0.0, 0.5, 0.5, 1.0};
  const double A[] = {0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0,
                      0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0};
  const double b[] = {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6};
  ARKodeButcherTable rk4 = ARKodeButcherTable_Create(
      4, 4, 0, const_cast<double*>(c), const_cast<double*>(A), const_cast<double*>(b), nullptr);
  void* arkode_mem = ERKStepCreate(ChainFreeFall, 0.0, y, ctx);
  ERKStepSetTable(arkode_mem, rk4);
  sun::erk::SetFixedStep(arkode_mem, kStep);
  sun::erk::SetMaxNumSteps(arkode_mem, steps + 10);
  std::vector<sunindextype> row_ptr(links + 1), col_idx(ChainNnz(links));
  ChainPattern(links, row_ptr.data(), col_idx.data());
  void* dlm_mem = nullptr;
  int flag = DLMCreate(n, links, &dlm_mem);
  if (flag == DLM_SUCCESS) flag = DLMSetUserData(dlm_mem, &chain);
  if (flag == DLM_SUCCESS) flag = DLMSetConstraintFn(dlm_mem, ChainP);
  if (flag == DLM_SUCCESS) {
    flag = DLMSetJacobianSparsity(dlm_mem, ChainNnz(links), row_ptr.data(), col_idx.data());
  }
  if (flag == DLM_SUCCESS) flag = DLMSetSparseJacobianFn(dlm_mem, ChainCvals);
  if (flag == DLM_SUCCESS) flag = DLMSetAccelerationTermFn(dlm_mem, ChainCdotY);
  if (flag == DLM_SUCCESS) flag = DLMSetForcesFn(dlm_mem, ChainForces);
  if (flag == DLM_SUCCESS) {
    flag = DLMAttachERKStep(dlm_mem, arkode_mem, nullptr, nullptr, nullptr, 0.0, y, kStep);
  }
  double seconds = -1.0;
  if (flag == DLM_SUCCESS) {
    *solver = DLMGetLinearSolverName(dlm_mem);
    double t = 0.0;
    const Clock::time_point start = Clock::now();
    long k = 0;
    for (; k < steps && flag >= 0; ++k) {
      flag = sun::erk::Evolve(arkode_mem, 1e9, y, &t, ARK_ONE_STEP);
    }
    seconds = std::chrono::duration<double>(Clock::now() - start).count() / steps;
    if (flag < 0) seconds = -1.0;
  }
  if (seconds < 0.0) std::fprintf(stderr, "C API: %s\n", DLMGetLastErrorMessage(dlm_mem));
  DLMFree(&dlm_mem);
  sun::erk::Free(&arkode_mem);
  ARKodeButcherTable_Free(rk4);
  N_VDestroy(y);
  SUNContext_Free(&ctx);
  return seconds;
}

// Seconds per step of `dlm run` (its wall_seconds over its steps), or a negative value.
double DlmRunSecondsPerStep(const std::string& dlm, int links, long steps) {
  char path[] = "/tmp/c_api_chain_cost-XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) return -1.0;
  close(fd);
  char t_end[32];
  std::snprintf(t_end, sizeof t_end, "%.17g", static_cast<double>(steps) * kStep);
  const std::string command =
      "'" + dlm + "' run --quiet --problem chain --param links=" + std::to_string(links) +
      " --param theta0=1.5707963267948966 --method rk4 --step 0.002 "
      "--t-end " +
      t_end + " --stats-csv " + path + " >/dev/null";
  double seconds = -1.0;
  if (std::system(command.c_str()) == 0) {
    std::ifstream in(path);
    std::string header, row;
    std::getline(in, header);
    std::getline(in, row);
    // steps is the first column, wall_seconds the last (dlm run --help).
    const long ran = std::atol(row.substr(0, row.find(',')).c_str());
    const double wall = std::atof(row.substr(row.rfind(',') + 1).c_str());
    if (ran == steps && wall > 0.0) seconds = wall / static_cast<double>(ran);
  }
  if (seconds < 0.0) std::fprintf(stderr, "dlm run failed: %s\n", command.c_str());
  std::remove(path);
  return seconds;
}

}  // namespace

int main(int argc, char** argv) {
  const int links = argc > 1 ? std::atoi(argv[1]) : 2000;
  const long steps = argc > 2 ? std::atol(argv[2]) : 500;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 5;
  const std::string dlm = argc > 4 ? argv[4] : DLM_EXECUTABLE;
  const std::string load_before = LoadAverage();
  double best_c = 1e300, best_run = 1e300;
  std::string solver;
  for (int r = 0; r < repeats; ++r) {
    const double run = DlmRunSecondsPerStep(dlm, links, steps);
    const double c = CApiSecondsPerStep(links, steps, &solver);
    if (run < 0.0 || c < 0.0) return 1;
    best_run = std::min(best_run, run);
    best_c = std::min(best_c, c);
  }
  std::printf("chain, %d links, rk4 h = %g, %ld steps, best of %d (interleaved)\n", links, kStep,
              steps, repeats);
  std::printf("  C API (CSR, no mass call, f = NULL)  %9.1f us/step  back end %s\n", 1e6 * best_c,
              solver.c_str());
  std::printf("  dlm run                              %9.1f us/step\n", 1e6 * best_run);
  std::printf("  ratio C API / dlm run %.3f (target <= 1.3)\n", best_c / best_run);
  std::printf("  load average before %s, after %s\n", load_before.c_str(), LoadAverage().c_str());
  return 0;
}

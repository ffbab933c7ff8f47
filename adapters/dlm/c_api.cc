// SPDX-License-Identifier: BSD-3-Clause
// The C API of dlm_c.h over the C++ library: the memory holds the C callbacks, the options and,
// once attached, the plugin of the integrator (ErkPlugin, ArkStepPlugin, CvodePlugin). Every
// function body runs through GuardCallback, so no exception leaves it; a failure's code and message
// are kept in the memory (or, without one, per thread) for DLMGetLastErrorFlag and
// DLMGetLastErrorMessage.
#include <nvector/nvector_serial.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>

#include "dlm/arkstep_plugin.h"
#include "dlm/internal/c_callback_system.h"
#include "dlm/internal/c_messages.h"
#include "dlm/internal/plugin_access.h"
#include "dlm/internal/callback_guard.h"
#include "dlm/internal/user_data_registry.h"
#include "dlm/cvode_plugin.h"
#include "dlm/dlm_c.h"
#include "dlm/erk_plugin.h"
#include "dlm/error.h"

static_assert(std::is_same<sunrealtype, double>::value,
              "dlm needs SUNDIALS built with double precision (sunrealtype = double)");
static_assert(DLM_SUCCESS == static_cast<int>(dlm::ReturnCode::kSuccess), "flag values");
static_assert(DLM_RECOVERABLE == static_cast<int>(dlm::ReturnCode::kRecoverable), "flag values");
static_assert(DLM_ILL_INPUT == static_cast<int>(dlm::ReturnCode::kIllInput), "flag values");
static_assert(DLM_SINGULAR_MATRIX == static_cast<int>(dlm::ReturnCode::kSingularMatrix),
              "flag values");
static_assert(DLM_NON_FINITE == static_cast<int>(dlm::ReturnCode::kNonFinite), "flag values");
static_assert(DLM_CALLBACK_FAIL == static_cast<int>(dlm::ReturnCode::kCallbackFailed),
              "flag values");
static_assert(DLM_INTEGRATOR_FAIL == static_cast<int>(dlm::ReturnCode::kIntegratorFailure),
              "flag values");
static_assert(DLM_INTERNAL == static_cast<int>(dlm::ReturnCode::kInternal), "flag values");

namespace dlm {
namespace internal {
namespace {

// What a void* dlm_mem points to.
struct CMemory {
  CMemory(int nq_in, int nc_in)
      : nq(nq_in),
        nc(nc_in),
        system(nq_in, nc_in, &callbacks),
        C(Matrix::Zero(nc_in, nq_in)),
        d(Vector::Zero(nc_in)),
        b(Vector::Zero(0)),
        P(Vector::Zero(nc_in)),
        V(Vector::Zero(nc_in)) {}

  const int nq, nc;
  CCallbacks callbacks;
  MultiplierOptions options;
  CCallbackSystem system;
  // The plugins, each created by its first attachment; `active` is the last one attached.
  std::unique_ptr<ErkPlugin> erk;
  std::unique_ptr<ArkStepPlugin> ark;
  std::unique_ptr<CvodePlugin> cvode;
  PluginLink* active = nullptr;
  bool fixed = false;       // the model and options are fixed once a plugin holds them
  std::string solver_name;  // DLMGetLinearSolverName's string
  CallbackError api_error;  // the last failed call of the API on this memory (in C terms)
  std::string shown_error;  // DLMGetLastErrorMessage's string for a failure in the integration
  Matrix C;                 // nc×nq, DLMComputeViolations' scratch
  Vector d, b, P, V;
};

// The message of the last call without a memory (NULL dlm_mem, or DLMCreate) on this thread,
// and when it was recorded (user_data_registry.h orders it with the callbacks' records).
thread_local CallbackError null_memory_error;
thread_local unsigned long null_memory_sequence = 0;

// Runs body(*memory) for the API function `function`; returns DLM_SUCCESS or the flag of what
// body threw, recorded in the memory.
template <typename Body>
int Call(void* dlm_mem, const char* function, Body&& body) noexcept {
  if (dlm_mem == nullptr) {
    null_memory_error.Clear();  // the last call's message, not the first one's
    null_memory_sequence = NextFailureSequence();
    null_memory_error.Set(
        ReturnCode::kIllInput,
        (std::string(function) + ": dlm_mem is NULL; pass the memory created by DLMCreate")
            .c_str());
    return DLM_MEM_NULL;
  }
  auto* memory = static_cast<CMemory*>(dlm_mem);
  // This call's failure replaces the one recorded before (CallbackError keeps a first failure).
  CallbackError this_call;
  if (GuardCallback(&this_call, [&] { body(*memory); }) == 0) return DLM_SUCCESS;
  try {
    memory->api_error.Clear();
    memory->api_error.Set(this_call.code(), InCTerms(this_call.message()).c_str());
  } catch (...) {  // out of memory: the message as it came
    memory->api_error = std::move(this_call);
  }
  return static_cast<int>(memory->api_error.code());
}

[[noreturn]] void Fail(const char* function, const std::string& what) {
  throw Error(ReturnCode::kIllInput, std::string(function) + ": " + what);
}

// The model and the options are fixed once a plugin holds them.
void RequireNotAttached(const CMemory& memory, const char* function) {
  if (memory.fixed) {
    Fail(function,
         "the model and its options are fixed once DLMAttachERKStep, DLMAttachARKStep or "
         "DLMCVodeInit has been called; set them before attaching, or create another memory "
         "with DLMCreate");
  }
}

// Whether the active plugin is the CVODE one.
bool CvodeActive(const CMemory& memory) {
  return memory.cvode && memory.active == &PluginAccess::Link(*memory.cvode);
}

const PluginLink& RequireAttached(const CMemory& memory, const char* function) {
  if (memory.active == nullptr) {
    Fail(function,
         "nothing is attached yet; call DLMAttachERKStep first (or DLMAttachARKStep, "
         "DLMCVodeInit)");
  }
  // A misuse of the CVODE memory that CVODE hid from dlm's callbacks is said here.
  if (CvodeActive(memory)) {
    const std::string problem = PluginAccess::QueryProblem(*memory.cvode);
    if (!problem.empty()) {
      throw Error(ReturnCode::kIntegratorFailure, std::string(function) + ": " + problem);
    }
  }
  return *memory.active;
}

template <typename Fn>
void RequireFunction(Fn fn, const char* function, const char* what) {
  if (fn == nullptr) Fail(function, std::string(what) + " is NULL; pass the function");
}

template <typename T>
void RequireOutput(T* out, const char* function, const char* name) {
  if (out == nullptr) Fail(function, std::string(name) + " is NULL; pass where to write it");
}

// Sets one callback of the model: fn must not be NULL and the memory not attached.
template <typename Fn>
int SetCallback(void* dlm_mem, const char* function, const char* what, Fn fn,
                Fn CCallbacks::*slot) {
  return Call(dlm_mem, function, [&](CMemory& memory) {
    RequireNotAttached(memory, function);
    RequireFunction(fn, function, what);
    memory.callbacks.*slot = fn;
  });
}

Weighting WeightingOf(int weight, const char* function, const char* which) {
  switch (weight) {
    case DLM_WEIGHT_IDENTITY:
      return Weighting::kIdentity;
    case DLM_WEIGHT_INVERSE_MASS:
      return Weighting::kInverseMass;
    default:
      break;
  }
  std::ostringstream os;
  os << which << " is " << weight << "; expected DLM_WEIGHT_IDENTITY (" << DLM_WEIGHT_IDENTITY
     << ") or DLM_WEIGHT_INVERSE_MASS (" << DLM_WEIGHT_INVERSE_MASS << ")";
  Fail(function, os.str());
}

const double* StateOf(const CMemory& memory, N_Vector y, const char* function) {
  if (y == nullptr) Fail(function, "the state vector is NULL");
  const double* state = N_VGetArrayPointer(y);
  if (state == nullptr || N_VGetLength(y) != 2 * memory.nq) {
    std::ostringstream os;
    os << "the state vector has " << N_VGetLength(y) << " components (or no data array); "
       << "expected a serial vector of 2 nq = " << 2 * memory.nq << " (x, then y)";
    Fail(function, os.str());
  }
  return state;
}

// The multiplier options with the user weightings, for a plugin created now; fixes the model.
MultiplierOptions PluginOptions(CMemory& memory) {
  MultiplierOptions options = memory.options;
  const CCallbackSystem* system = &memory.system;
  if (memory.callbacks.x_matrix != nullptr) {
    options.x_weight = Weighting::kUser;
    options.x_matrix = [system, fn = memory.callbacks.x_matrix](double t, ConstVectorRef x,
                                                                MatrixRef W) {
      system->Weight(fn, "the weighting X (DLMSetWeightMatrixFns)", t, x, W);
    };
  }
  if (memory.callbacks.y_matrix != nullptr) {
    options.y_weight = Weighting::kUser;
    options.y_matrix = [system, fn = memory.callbacks.y_matrix](double t, ConstVectorRef x,
                                                                MatrixRef W) {
      system->Weight(fn, "the weighting Y (DLMSetWeightMatrixFns)", t, x, W);
    };
  }
  memory.system.Prepare();
  memory.system.ResolveMass();  // M = I and constant diagonal blocks: a diagonal mass
  return options;
}

// Checks what every attachment needs: the integrator memory, a finite t0, the state, a
// complete model (f == NULL: the forces too).
void CheckAttachment(const CMemory& memory, const char* function, const void* integrator_mem,
                     const char* integrator_name, bool have_f, double t0, N_Vector y0) {
  if (integrator_mem == nullptr) {
    Fail(function, std::string(integrator_name) + " is NULL; pass the integrator's memory");
  }
  if (!std::isfinite(t0)) Fail(function, "t0 is not finite");
  StateOf(memory, y0, function);
  const std::string missing = memory.system.Missing(have_f);
  if (!missing.empty()) {
    Fail(function, "the model is incomplete; call " + missing + " first" +
                       (have_f ? "" : " (f is NULL: dlm needs the forces)"));
  }
}

// Throws the plugin's failure when an attachment call returned nonzero; otherwise makes the
// plugin the active one.
template <typename Plugin>
void Activate(CMemory& memory, Plugin& plugin, int flag) {
  if (flag != 0) throw Error(plugin.last_error_code(), plugin.last_error());
  memory.active = &internal::PluginAccess::Link(plugin);
  memory.solver_name = plugin.rhs().LinearSolverDescription();
}

void CheckStepSize(const char* function, double h) {
  if (!(h >= 0.0) || !std::isfinite(h)) {
    std::ostringstream os;
    os << "h = " << h << "; expected the fixed step size (> 0) or 0 for adaptive steps";
    Fail(function, os.str());
  }
}

}  // namespace
}  // namespace internal
}  // namespace dlm

using dlm::internal::Call;
using dlm::internal::CMemory;

extern "C" {

int DLMCreate(int nq, int nc, void** dlm_mem) {
  auto& error = dlm::internal::null_memory_error;
  error.Clear();  // this call's message replaces the last one
  dlm::internal::null_memory_sequence = dlm::internal::NextFailureSequence();
  if (dlm_mem == nullptr) {
    error.Set(dlm::ReturnCode::kIllInput, "DLMCreate: dlm_mem is NULL; pass &mem, a void* mem");
    return DLM_ILL_INPUT;
  }
  *dlm_mem = nullptr;
  if (nq <= 0 || nc < 0 || nc > nq) {
    std::ostringstream os;
    os << "DLMCreate: nq = " << nq << ", nc = " << nc
       << "; expected nq > 0 positions and 0 <= nc <= nq holonomic constraints";
    error.Set(dlm::ReturnCode::kIllInput, os.str().c_str());
    return DLM_ILL_INPUT;
  }
  const int flag = dlm::GuardCallback(&error, [&] { *dlm_mem = new CMemory(nq, nc); });
  return flag == 0 ? DLM_SUCCESS : DLM_INTERNAL;
}

void DLMFree(void** dlm_mem) {
  if (dlm_mem == nullptr) return;
  delete static_cast<CMemory*>(*dlm_mem);
  *dlm_mem = nullptr;
}

int DLMSetUserData(void* dlm_mem, void* user_data) {
  return Call(dlm_mem, "DLMSetUserData",
              [&](CMemory& memory) { memory.callbacks.user_data = user_data; });
}

int DLMSetMassFn(void* dlm_mem, DLMMassFn mass, int constant) {
  const char* function = "DLMSetMassFn";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireNotAttached(memory, function);
    dlm::internal::RequireFunction(mass, function, "the mass function M");
    memory.callbacks.mass = mass;
    memory.callbacks.constant_mass = constant != 0;
  });
}

int DLMSetForcesFn(void* dlm_mem, DLMForcesFn forces) {
  return dlm::internal::SetCallback(dlm_mem, "DLMSetForcesFn", "the forces function B + F", forces,
                                    &dlm::internal::CCallbacks::forces);
}

int DLMSetConstraintFn(void* dlm_mem, DLMConstraintFn P) {
  return dlm::internal::SetCallback(dlm_mem, "DLMSetConstraintFn", "the constraint function P", P,
                                    &dlm::internal::CCallbacks::constraint);
}

int DLMSetJacobianFn(void* dlm_mem, DLMJacobianFn C) {
  return dlm::internal::SetCallback(dlm_mem, "DLMSetJacobianFn", "the Jacobian function C", C,
                                    &dlm::internal::CCallbacks::jacobian);
}

int DLMSetConstraintTimeFn(void* dlm_mem, DLMConstraintTimeFn d) {
  return dlm::internal::SetCallback(dlm_mem, "DLMSetConstraintTimeFn", "the constraint time term d",
                                    d, &dlm::internal::CCallbacks::time_term);
}

int DLMSetAccelerationTermFn(void* dlm_mem, DLMAccelerationTermFn a) {
  return dlm::internal::SetCallback(dlm_mem, "DLMSetAccelerationTermFn",
                                    "the acceleration term function", a,
                                    &dlm::internal::CCallbacks::acceleration);
}

int DLMSetJacobianSparsity(void* dlm_mem, sunindextype nnz, const sunindextype* row_ptr,
                           const sunindextype* col_idx) {
  const char* function = "DLMSetJacobianSparsity";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireNotAttached(memory, function);
    dlm::internal::CsrPattern pattern;
    dlm::internal::CheckCsrPattern(function, memory.nc, memory.nq, nnz, row_ptr, col_idx, &pattern);
    memory.callbacks.c_pattern = std::move(pattern);
  });
}

int DLMSetSparseJacobianFn(void* dlm_mem, DLMSparseJacobianFn Cvals) {
  return dlm::internal::SetCallback(dlm_mem, "DLMSetSparseJacobianFn",
                                    "the sparse Jacobian function Cvals", Cvals,
                                    &dlm::internal::CCallbacks::c_values);
}

int DLMSetMassBlocks(void* dlm_mem, int block_size, DLMMassBlocksFn blocks, int constant) {
  const char* function = "DLMSetMassBlocks";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireNotAttached(memory, function);
    dlm::internal::RequireFunction(blocks, function, "the mass blocks function");
    if (block_size < 1 || memory.nq % block_size != 0) {
      std::ostringstream os;
      os << "block_size = " << block_size << "; expected b >= 1 dividing nq = " << memory.nq;
      dlm::internal::Fail(function, os.str());
    }
    memory.callbacks.mass = nullptr;
    memory.callbacks.mass_block_size = block_size;
    memory.callbacks.mass_blocks = blocks;
    memory.callbacks.constant_mass = constant != 0;
  });
}

int DLMSetVelocityConstraintFns(void* dlm_mem, int nv, DLMVelocityMatrixFn A, DLMConstraintTimeFn b,
                                DLMAccelerationTermFn a) {
  const char* function = "DLMSetVelocityConstraintFns";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireNotAttached(memory, function);
    if (nv < 1 || memory.nc + nv > memory.nq) {
      std::ostringstream os;
      os << "nv = " << nv << "; expected 1 <= nv <= nq - nc = " << memory.nq - memory.nc
         << " (the stacked [C; A] needs full row rank)";
      dlm::internal::Fail(function, os.str());
    }
    dlm::internal::RequireFunction(a, function, "the acceleration term a (Ȧ y − ḃ)");
    memory.callbacks.nv = nv;
    memory.callbacks.velocity_matrix = A;
    memory.callbacks.velocity_rhs = b;
    memory.callbacks.velocity_acceleration = a;
    memory.V = dlm::Vector::Zero(memory.nc + nv);
    memory.C = dlm::Matrix::Zero(memory.nc + nv, memory.nq);
    memory.b = dlm::Vector::Zero(nv);
  });
}

int DLMSetVelocityConstraintSparsity(void* dlm_mem, sunindextype nnz, const sunindextype* row_ptr,
                                     const sunindextype* col_idx) {
  const char* function = "DLMSetVelocityConstraintSparsity";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireNotAttached(memory, function);
    if (memory.callbacks.nv == 0) {
      dlm::internal::Fail(function,
                          "no velocity-level constraints; call "
                          "DLMSetVelocityConstraintFns first (it sets nv)");
    }
    dlm::internal::CsrPattern pattern;
    dlm::internal::CheckCsrPattern(function, memory.callbacks.nv, memory.nq, nnz, row_ptr, col_idx,
                                   &pattern);
    memory.callbacks.a_pattern = std::move(pattern);
  });
}

int DLMSetSparseVelocityJacobianFn(void* dlm_mem, DLMSparseJacobianFn Avals) {
  return dlm::internal::SetCallback(dlm_mem, "DLMSetSparseVelocityJacobianFn",
                                    "the sparse velocity constraint function Avals", Avals,
                                    &dlm::internal::CCallbacks::a_values);
}

int DLMSetWeightMatrixFns(void* dlm_mem, DLMWeightFn X, DLMWeightFn Y) {
  const char* function = "DLMSetWeightMatrixFns";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireNotAttached(memory, function);
    if (X == nullptr && Y == nullptr) {
      dlm::internal::Fail(function, "X and Y are both NULL; pass at least one weighting");
    }
    memory.callbacks.x_matrix = X;
    memory.callbacks.y_matrix = Y;
  });
}

int DLMSetLinearSolver(void* dlm_mem, int solver) {
  const char* function = "DLMSetLinearSolver";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireNotAttached(memory, function);
    using dlm::LinearSolverKind;
    switch (solver) {
      case DLM_LINEAR_SOLVER_AUTO:
        memory.options.linear_solver.kind = LinearSolverKind::kAuto;
        return;
      case DLM_LINEAR_SOLVER_DENSE:
        memory.options.linear_solver.kind = LinearSolverKind::kDense;
        return;
      case DLM_LINEAR_SOLVER_KLU:
        memory.options.linear_solver.kind = LinearSolverKind::kKlu;
        return;
      case DLM_LINEAR_SOLVER_CHOLESKY:
        memory.options.linear_solver.kind = LinearSolverKind::kCholesky;
        return;
      case DLM_LINEAR_SOLVER_BANDED:
        memory.options.linear_solver.kind = LinearSolverKind::kBanded;
        return;
      default:
        break;
    }
    std::ostringstream os;
    os << "solver is " << solver << "; expected DLM_LINEAR_SOLVER_AUTO (0), _DENSE (1), _KLU (2), "
       << "_CHOLESKY (3) or _BANDED (4)";
    dlm::internal::Fail(function, os.str());
  });
}

int DLMSetRankDeficient(void* dlm_mem, int mode) {
  const char* function = "DLMSetRankDeficient";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireNotAttached(memory, function);
    if (mode != DLM_RANK_ERROR && mode != DLM_RANK_LEAST_SQUARES) {
      dlm::internal::Fail(function, "mode is " + std::to_string(mode) +
                                        "; expected DLM_RANK_ERROR (0) or "
                                        "DLM_RANK_LEAST_SQUARES (1)");
    }
    memory.options.rank_deficient = mode == DLM_RANK_LEAST_SQUARES
                                        ? dlm::RankDeficient::kLeastSquares
                                        : dlm::RankDeficient::kError;
  });
}

int DLMSetEvaluateFn(void* dlm_mem, DLMEvaluateFn evaluate) {
  return dlm::internal::SetCallback(dlm_mem, "DLMSetEvaluateFn", "the one-pass evaluation",
                                    evaluate, &dlm::internal::CCallbacks::evaluate);
}

int DLMSetFormulation(void* dlm_mem, int formulation) {
  const char* function = "DLMSetFormulation";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireNotAttached(memory, function);
    switch (formulation) {
      case DLM_DISCRETE:
        memory.options.formulation = dlm::Formulation::kDiscrete;
        return;
      case DLM_CLASSICAL:
        memory.options.formulation = dlm::Formulation::kClassical;
        return;
      case DLM_BAUMGARTE:
        memory.options.formulation = dlm::Formulation::kBaumgarte;
        return;
      default:
        break;
    }
    std::ostringstream os;
    os << "formulation is " << formulation << "; expected DLM_DISCRETE (" << DLM_DISCRETE
       << "), DLM_CLASSICAL (" << DLM_CLASSICAL << ") or DLM_BAUMGARTE (" << DLM_BAUMGARTE << ")";
    dlm::internal::Fail(function, os.str());
  });
}

int DLMSetBaumgarteGains(void* dlm_mem, sunrealtype alpha, sunrealtype beta) {
  const char* function = "DLMSetBaumgarteGains";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireNotAttached(memory, function);
    if (!(alpha >= 0.0) || !(beta >= 0.0) || !std::isfinite(alpha) || !std::isfinite(beta)) {
      std::ostringstream os;
      os << "alpha = " << alpha << ", beta = " << beta
         << "; expected finite gains >= 0 (P'' + 2 alpha P' + beta^2 P = 0)";
      dlm::internal::Fail(function, os.str());
    }
    memory.options.alpha = alpha;
    memory.options.beta = beta;
  });
}

int DLMSetWeighting(void* dlm_mem, int x_weight, int y_weight) {
  const char* function = "DLMSetWeighting";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireNotAttached(memory, function);
    const dlm::Weighting x = dlm::internal::WeightingOf(x_weight, function, "x_weight");
    const dlm::Weighting y = dlm::internal::WeightingOf(y_weight, function, "y_weight");
    memory.options.x_weight = x;
    memory.options.y_weight = y;
  });
}

}  // extern "C"

namespace dlm {
namespace internal {
namespace {

// DLMAttachERKStep and DLMAttachARKStep: the checks, the plugin in `slot` (created at the
// first attachment, which fixes the model) and its Attach.
template <typename Plugin, typename Rhs>
int AttachStepper(void* dlm_mem, const char* function, std::unique_ptr<Plugin> CMemory::*slot,
                  void* arkode_mem, Rhs f, void* user_data, ARKPostProcessFn postprocess,
                  sunrealtype t0, N_Vector y0, sunrealtype h) {
  return Call(dlm_mem, function, [&](CMemory& memory) {
    if (arkode_mem == nullptr) {
      Fail(function, "arkode_mem is NULL; pass the memory from the integrator's Create");
    }
    CheckStepSize(function, h);
    CheckAttachment(memory, function, arkode_mem, "arkode_mem", f != nullptr, t0, y0);
    std::unique_ptr<Plugin>& plugin = memory.*slot;
    if (!plugin) {
      plugin = std::make_unique<Plugin>(memory.system, PluginOptions(memory));
      memory.fixed = true;
    }
    Activate(memory, *plugin, plugin->Attach(arkode_mem, f, user_data, postprocess, t0, y0, h));
  });
}

// DLMDetachERKStep and DLMDetachARKStep: the plugin in `slot` gives the memory back at (t, y).
template <typename Plugin>
int DetachStepper(void* dlm_mem, const char* function, std::unique_ptr<Plugin> CMemory::*slot,
                  const char* attach_function, sunrealtype t, N_Vector y) {
  return Call(dlm_mem, function, [&](CMemory& memory) {
    const std::unique_ptr<Plugin>& plugin = memory.*slot;
    if (!plugin) Fail(function, std::string("nothing was attached by ") + attach_function);
    StateOf(memory, y, function);
    if (plugin->Detach(t, y) != 0) throw Error(plugin->last_error_code(), plugin->last_error());
  });
}

}  // namespace
}  // namespace internal
}  // namespace dlm

extern "C" {

int DLMAttachERKStep(void* dlm_mem, void* arkode_mem, ARKRhsFn f, void* f_data,
                     ARKPostProcessFn postprocess, sunrealtype t0, N_Vector y0, sunrealtype h) {
  return dlm::internal::AttachStepper(dlm_mem, "DLMAttachERKStep", &CMemory::erk, arkode_mem, f,
                                      f_data, postprocess, t0, y0, h);
}

int DLMDetachERKStep(void* dlm_mem, sunrealtype t, N_Vector y) {
  return dlm::internal::DetachStepper(dlm_mem, "DLMDetachERKStep", &CMemory::erk,
                                      "DLMAttachERKStep", t, y);
}

int DLMAttachARKStep(void* dlm_mem, void* arkode_mem, ARKRhsFn fe, void* user_data,
                     ARKPostProcessFn postprocess, sunrealtype t0, N_Vector y0, sunrealtype h) {
  return dlm::internal::AttachStepper(dlm_mem, "DLMAttachARKStep", &CMemory::ark, arkode_mem, fe,
                                      user_data, postprocess, t0, y0, h);
}

int DLMDetachARKStep(void* dlm_mem, sunrealtype t, N_Vector y) {
  return dlm::internal::DetachStepper(dlm_mem, "DLMDetachARKStep", &CMemory::ark,
                                      "DLMAttachARKStep", t, y);
}

int DLMCVodeInit(void* dlm_mem, void* cvode_mem, CVRhsFn f, void* user_data, sunrealtype t0,
                 N_Vector y0) {
  const char* function = "DLMCVodeInit";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    using namespace dlm::internal;
    if (cvode_mem == nullptr) Fail(function, "cvode_mem is NULL; pass the memory from CVodeCreate");
    CheckAttachment(memory, function, cvode_mem, "cvode_mem", f != nullptr, t0, y0);
    if (!memory.cvode) {
      memory.cvode = std::make_unique<dlm::CvodePlugin>(memory.system, PluginOptions(memory));
      memory.fixed = true;
    }
    if (memory.cvode->Init(cvode_mem, f, user_data, t0, y0) != 0) {
      throw dlm::Error(memory.cvode->last_error_code(), memory.cvode->last_error());
    }
    Activate(memory, *memory.cvode, 0);
  });
}

int DLMCVodeReInit(void* dlm_mem, void* cvode_mem, sunrealtype t0, N_Vector y0) {
  const char* function = "DLMCVodeReInit";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    using namespace dlm::internal;
    if (cvode_mem == nullptr) Fail(function, "cvode_mem is NULL; pass the memory of DLMCVodeInit");
    if (!memory.cvode) Fail(function, "no CVODE memory was initialised (DLMCVodeInit)");
    StateOf(memory, y0, function);
    if (memory.cvode->ReInit(cvode_mem, t0, y0) != 0) {
      throw dlm::Error(memory.cvode->last_error_code(), memory.cvode->last_error());
    }
    Activate(memory, *memory.cvode, 0);
  });
}

int DLMDetachCVode(void* dlm_mem) {
  const char* function = "DLMDetachCVode";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    if (!memory.cvode)
      dlm::internal::Fail(function, "no CVODE memory was initialised (DLMCVodeInit)");
    if (memory.cvode->Detach() != 0) {
      throw dlm::Error(memory.cvode->last_error_code(), memory.cvode->last_error());
    }
  });
}

int DLMGetNumRhsEvals(void* dlm_mem, long int* nfevals) {
  const char* function = "DLMGetNumRhsEvals";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireOutput(nfevals, function, "nfevals");
    *nfevals = dlm::internal::RequireAttached(memory, function).rhs().counters().rhs_evals;
  });
}

int DLMGetNumFactorizations(void* dlm_mem, long int* nfactorizations) {
  const char* function = "DLMGetNumFactorizations";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireOutput(nfactorizations, function, "nfactorizations");
    *nfactorizations =
        dlm::internal::RequireAttached(memory, function).rhs().counters().factorizations;
  });
}

int DLMGetNumStepStarts(void* dlm_mem, long int* nstarts) {
  const char* function = "DLMGetNumStepStarts";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireOutput(nstarts, function, "nstarts");
    *nstarts = dlm::internal::RequireAttached(memory, function).rhs().counters().step_starts;
  });
}

int DLMGetMaxViolations(void* dlm_mem, sunrealtype* max_abs_P, sunrealtype* max_abs_V) {
  const char* function = "DLMGetMaxViolations";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    const dlm::RhsCounters& counters =
        dlm::internal::RequireAttached(memory, function).rhs().counters();
    if (max_abs_P != nullptr) *max_abs_P = counters.max_abs_P;
    if (max_abs_V != nullptr) *max_abs_V = counters.max_abs_V;
  });
}

int DLMComputeViolations(void* dlm_mem, sunrealtype t, N_Vector y, sunrealtype* abs_P,
                         sunrealtype* abs_V) {
  const char* function = "DLMComputeViolations";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    const double* state = dlm::internal::StateOf(memory, y, function);
    const bool any = memory.nc + memory.callbacks.nv > 0;
    if (any) {
      const std::string missing = memory.system.Missing(/*free_motion_given=*/true);
      if (!missing.empty()) dlm::internal::Fail(function, "call " + missing + " first");
      if (!memory.fixed) memory.system.Prepare();  // sized once a plugin holds the model
      Eigen::Map<const dlm::Vector> x(state, memory.nq), v(state + memory.nq, memory.nq);
      memory.system.Constraint(t, x, memory.P);
      dlm::VelocityResiduals(memory.system, t, x, v, memory.C, memory.d, memory.b, memory.V);
    }
    if (abs_P != nullptr) *abs_P = memory.nc > 0 ? memory.P.cwiseAbs().maxCoeff() : 0.0;
    if (abs_V != nullptr) *abs_V = any ? memory.V.cwiseAbs().maxCoeff() : 0.0;
  });
}

const char* DLMGetLinearSolverName(void* dlm_mem) {
  if (dlm_mem == nullptr) return "";
  return static_cast<const CMemory*>(dlm_mem)->solver_name.c_str();
}

int DLMGetLastErrorFlag(void* dlm_mem, int* flag) {
  const char* function = "DLMGetLastErrorFlag";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireOutput(flag, function, "flag");
    if (dlm::internal::CvodeActive(memory) &&
        memory.cvode->last_error_code() != dlm::ReturnCode::kSuccess) {
      *flag = static_cast<int>(memory.cvode->last_error_code());
    } else if (memory.active != nullptr && memory.active->last_error().failed()) {
      *flag = static_cast<int>(memory.active->last_error().code());
    } else {
      *flag = static_cast<int>(memory.api_error.code());
    }
  });
}

const char* DLMGetLastErrorMessage(void* dlm_mem) {
  if (dlm_mem == nullptr) {
    // The newer of: the last call without a memory, a callback that found no memory (DLMFree
    // while the integrator still ran).
    unsigned long unknown_sequence = 0;
    const std::string& unknown = dlm::internal::UnknownUserDataMessage(&unknown_sequence);
    if (unknown_sequence > dlm::internal::null_memory_sequence) return unknown.c_str();
    return dlm::internal::null_memory_error.message().c_str();
  }
  auto* memory = static_cast<CMemory*>(dlm_mem);
  // The CVODE plugin's failure, or what it found wrong since (a misuse CVODE hid from it).
  const bool cvode_failed = dlm::internal::CvodeActive(*memory) &&
                            memory->cvode->last_error_code() != dlm::ReturnCode::kSuccess;
  if (cvode_failed || (memory->active != nullptr && memory->active->last_error().failed())) {
    const std::string& message =
        cvode_failed ? memory->cvode->last_error() : memory->active->last_error().message();
    try {
      // Kept when unchanged, so that an earlier pointer to the same message stays valid.
      std::string shown = dlm::internal::InCTerms(message);
      if (shown != memory->shown_error) memory->shown_error = std::move(shown);
    } catch (...) {  // out of memory: the message as it came
      return message.c_str();
    }
    return memory->shown_error.c_str();
  }
  return memory->api_error.message().c_str();
}

const char* DLMGetReturnFlagName(int flag) {
  switch (flag) {
    case DLM_SUCCESS:
      return "DLM_SUCCESS";
    case DLM_RECOVERABLE:
      return "DLM_RECOVERABLE";
    case DLM_ILL_INPUT:
      return "DLM_ILL_INPUT";
    case DLM_SINGULAR_MATRIX:
      return "DLM_SINGULAR_MATRIX";
    case DLM_NON_FINITE:
      return "DLM_NON_FINITE";
    case DLM_CALLBACK_FAIL:
      return "DLM_CALLBACK_FAIL";
    case DLM_INTEGRATOR_FAIL:
      return "DLM_INTEGRATOR_FAIL";
    case DLM_MEM_NULL:
      return "DLM_MEM_NULL";
    case DLM_INTERNAL:
      return "DLM_INTERNAL";
    default:
      return "DLM_UNKNOWN_FLAG";
  }
}

}  // extern "C"

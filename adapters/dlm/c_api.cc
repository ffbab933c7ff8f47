// The C API of dlm_c.h over the C++ library: the memory holds the C callbacks, the options and,
// once attached, a dlm::ErkPlugin. Every function body runs through GuardCallback, so no
// exception leaves it; a failure's code and message are kept in the memory (or, without one,
// per thread) for DLMGetLastErrorFlag and DLMGetLastErrorMessage.
#include "dlm/dlm_c.h"

#include <nvector/nvector_serial.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <type_traits>

#include "dlm/c_callback_system.h"
#include "dlm/callback_guard.h"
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
  std::unique_ptr<ErkPlugin> plugin;  // created by the first DLMAttachERKStep
  CallbackError api_error;            // the last failed call of the API on this memory
  Matrix C;                           // nc×nq, DLMComputeViolations' scratch
  Vector d, b, P, V;
};

// The message of the last call without a memory (NULL dlm_mem, or DLMCreate) on this thread.
thread_local CallbackError null_memory_error;

// Runs body(*memory) for the API function `function`; returns DLM_SUCCESS or the flag of what
// body threw, recorded in the memory.
template <typename Body>
int Call(void* dlm_mem, const char* function, Body&& body) noexcept {
  if (dlm_mem == nullptr) {
    null_memory_error.Clear();  // the last call's message, not the first one's
    null_memory_error.Set(ReturnCode::kIllInput,
                          (std::string(function) +
                           ": dlm_mem is NULL; pass the memory created by DLMCreate")
                              .c_str());
    return DLM_MEM_NULL;
  }
  auto* memory = static_cast<CMemory*>(dlm_mem);
  // This call's failure replaces the one recorded before (CallbackError keeps a first failure).
  CallbackError this_call;
  if (GuardCallback(&this_call, [&] { body(*memory); }) == 0) return DLM_SUCCESS;
  memory->api_error = std::move(this_call);
  return static_cast<int>(memory->api_error.code());
}

[[noreturn]] void Fail(const char* function, const std::string& what) {
  throw Error(ReturnCode::kIllInput, std::string(function) + ": " + what);
}

// The model and the options are fixed once an ErkPlugin holds them.
void RequireNotAttached(const CMemory& memory, const char* function) {
  if (memory.plugin) {
    Fail(function,
         "the model and its options are fixed once DLMAttachERKStep has been called; set them "
         "before attaching, or create another memory with DLMCreate");
  }
}

const ErkPlugin& RequireAttached(const CMemory& memory, const char* function) {
  if (!memory.plugin) Fail(function, "nothing is attached yet; call DLMAttachERKStep first");
  return *memory.plugin;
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
    case DLM_WEIGHT_IDENTITY: return Weighting::kIdentity;
    case DLM_WEIGHT_INVERSE_MASS: return Weighting::kInverseMass;
    default: break;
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

}  // namespace
}  // namespace internal
}  // namespace dlm

using dlm::internal::Call;
using dlm::internal::CMemory;

extern "C" {

int DLMCreate(int nq, int nc, void** dlm_mem) {
  auto& error = dlm::internal::null_memory_error;
  error.Clear();  // this call's message replaces the last one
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
  return dlm::internal::SetCallback(dlm_mem, "DLMSetForcesFn", "the forces function B + F",
                                    forces, &dlm::internal::CCallbacks::forces);
}

int DLMSetConstraintFn(void* dlm_mem, DLMConstraintFn P) {
  return dlm::internal::SetCallback(dlm_mem, "DLMSetConstraintFn", "the constraint function P",
                                    P, &dlm::internal::CCallbacks::constraint);
}

int DLMSetJacobianFn(void* dlm_mem, DLMJacobianFn C) {
  return dlm::internal::SetCallback(dlm_mem, "DLMSetJacobianFn", "the Jacobian function C", C,
                                    &dlm::internal::CCallbacks::jacobian);
}

int DLMSetConstraintTimeFn(void* dlm_mem, DLMConstraintTimeFn d) {
  return dlm::internal::SetCallback(dlm_mem, "DLMSetConstraintTimeFn",
                                    "the constraint time term d", d,
                                    &dlm::internal::CCallbacks::time_term);
}

int DLMSetAccelerationTermFn(void* dlm_mem, DLMAccelerationTermFn a) {
  return dlm::internal::SetCallback(dlm_mem, "DLMSetAccelerationTermFn",
                                    "the acceleration term function", a,
                                    &dlm::internal::CCallbacks::acceleration);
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
      case DLM_DISCRETE: memory.options.formulation = dlm::Formulation::kDiscrete; return;
      case DLM_CLASSICAL: memory.options.formulation = dlm::Formulation::kClassical; return;
      case DLM_BAUMGARTE: memory.options.formulation = dlm::Formulation::kBaumgarte; return;
      default: break;
    }
    std::ostringstream os;
    os << "formulation is " << formulation << "; expected DLM_DISCRETE (" << DLM_DISCRETE
       << "), DLM_CLASSICAL (" << DLM_CLASSICAL << ") or DLM_BAUMGARTE (" << DLM_BAUMGARTE
       << ")";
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

int DLMAttachERKStep(void* dlm_mem, void* arkode_mem, ARKRhsFn f, void* f_data,
                     ARKPostProcessFn postprocess, sunrealtype t0, N_Vector y0, sunrealtype h) {
  const char* function = "DLMAttachERKStep";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    if (arkode_mem == nullptr) {
      dlm::internal::Fail(function, "arkode_mem is NULL; pass the memory from ERKStepCreate");
    }
    if (!(h >= 0.0) || !std::isfinite(h)) {
      std::ostringstream os;
      os << "h = " << h << "; expected the fixed step size (> 0) or 0 for adaptive steps";
      dlm::internal::Fail(function, os.str());
    }
    if (!std::isfinite(t0)) dlm::internal::Fail(function, "t0 is not finite");
    dlm::internal::StateOf(memory, y0, function);
    const std::string missing = memory.system.Missing(f != nullptr);
    if (!missing.empty()) {
      dlm::internal::Fail(function, "the model is incomplete; call " + missing + " first" +
                                        (f == nullptr ? " (f is NULL: dlm needs the forces)" : ""));
    }
    if (!memory.plugin) {
      memory.plugin = std::make_unique<dlm::ErkPlugin>(memory.system, memory.options);
    }
    if (memory.plugin->Attach(arkode_mem, f, f_data, postprocess, t0, y0, h) != 0) {
      throw dlm::Error(memory.plugin->last_error_code(), memory.plugin->last_error());
    }
  });
}

int DLMGetNumRhsEvals(void* dlm_mem, long int* nfevals) {
  const char* function = "DLMGetNumRhsEvals";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireOutput(nfevals, function, "nfevals");
    *nfevals = dlm::internal::RequireAttached(memory, function).counters().rhs_evals;
  });
}

int DLMGetNumFactorizations(void* dlm_mem, long int* nfactorizations) {
  const char* function = "DLMGetNumFactorizations";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireOutput(nfactorizations, function, "nfactorizations");
    *nfactorizations = dlm::internal::RequireAttached(memory, function).counters().factorizations;
  });
}

int DLMGetNumStepStarts(void* dlm_mem, long int* nstarts) {
  const char* function = "DLMGetNumStepStarts";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireOutput(nstarts, function, "nstarts");
    *nstarts = dlm::internal::RequireAttached(memory, function).counters().step_starts;
  });
}

int DLMGetMaxViolations(void* dlm_mem, sunrealtype* max_abs_P, sunrealtype* max_abs_V) {
  const char* function = "DLMGetMaxViolations";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    const dlm::RhsCounters& counters =
        dlm::internal::RequireAttached(memory, function).counters();
    if (max_abs_P != nullptr) *max_abs_P = counters.max_abs_P;
    if (max_abs_V != nullptr) *max_abs_V = counters.max_abs_V;
  });
}

int DLMComputeViolations(void* dlm_mem, sunrealtype t, N_Vector y, sunrealtype* abs_P,
                         sunrealtype* abs_V) {
  const char* function = "DLMComputeViolations";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    const double* state = dlm::internal::StateOf(memory, y, function);
    if (memory.nc > 0) {
      const std::string missing = memory.system.Missing(/*free_motion_given=*/true);
      if (!missing.empty()) dlm::internal::Fail(function, "call " + missing + " first");
      Eigen::Map<const dlm::Vector> x(state, memory.nq), v(state + memory.nq, memory.nq);
      memory.system.Constraint(t, x, memory.P);
      dlm::VelocityResiduals(memory.system, t, x, v, memory.C, memory.d, memory.b, memory.V);
    }
    const bool any = memory.nc > 0;
    if (abs_P != nullptr) *abs_P = any ? memory.P.cwiseAbs().maxCoeff() : 0.0;
    if (abs_V != nullptr) *abs_V = any ? memory.V.cwiseAbs().maxCoeff() : 0.0;
  });
}

int DLMGetLastErrorFlag(void* dlm_mem, int* flag) {
  const char* function = "DLMGetLastErrorFlag";
  return Call(dlm_mem, function, [&](CMemory& memory) {
    dlm::internal::RequireOutput(flag, function, "flag");
    if (memory.plugin && memory.plugin->last_error_code() != dlm::ReturnCode::kSuccess) {
      *flag = static_cast<int>(memory.plugin->last_error_code());
    } else {
      *flag = static_cast<int>(memory.api_error.code());
    }
  });
}

const char* DLMGetLastErrorMessage(void* dlm_mem) {
  if (dlm_mem == nullptr) return dlm::internal::null_memory_error.message().c_str();
  const auto* memory = static_cast<const CMemory*>(dlm_mem);
  if (memory->plugin && memory->plugin->last_error_code() != dlm::ReturnCode::kSuccess) {
    return memory->plugin->last_error().c_str();
  }
  return memory->api_error.message().c_str();
}

const char* DLMGetReturnFlagName(int flag) {
  switch (flag) {
    case DLM_SUCCESS: return "DLM_SUCCESS";
    case DLM_RECOVERABLE: return "DLM_RECOVERABLE";
    case DLM_ILL_INPUT: return "DLM_ILL_INPUT";
    case DLM_SINGULAR_MATRIX: return "DLM_SINGULAR_MATRIX";
    case DLM_NON_FINITE: return "DLM_NON_FINITE";
    case DLM_CALLBACK_FAIL: return "DLM_CALLBACK_FAIL";
    case DLM_INTEGRATOR_FAIL: return "DLM_INTEGRATOR_FAIL";
    case DLM_MEM_NULL: return "DLM_MEM_NULL";
    case DLM_INTERNAL: return "DLM_INTERNAL";
    default: return "DLM_UNKNOWN_FLAG";
  }
}

}  // extern "C"

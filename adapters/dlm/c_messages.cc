// SPDX-License-Identifier: BSD-3-Clause
// The C names of the C++ and command-line names that messages of the core and the plugins use.
#include "dlm/internal/c_messages.h"

#include <utility>

namespace dlm {
namespace internal {
namespace {

// Replaced in this order (a longer phrase before the names it contains).
const std::pair<const char*, const char*> kCNames[] = {
    // Rank loss (least_squares_solver.cc, mechanical_rhs.cc, minimum_norm_solver.cc).
    {"pass --rank-deficient least-squares (MultiplierOptions::rank_deficient)",
     "call DLMSetRankDeficient(dlm_mem, DLM_RANK_LEAST_SQUARES) before attaching"},
    {"pass --rank-deficient least-squares",
     "call DLMSetRankDeficient(dlm_mem, DLM_RANK_LEAST_SQUARES) before attaching"},
    {" (MultiplierOptions::inconsistency_tolerance)", ""},
    // The back end (constrained_rhs.cc, mechanical_system.cc, sparse_mechanical_rhs.cc).
    {"linear solver auto (--linear-solver)", "DLM_LINEAR_SOLVER_AUTO (DLMSetLinearSolver)"},
    {"linear solver dense (--linear-solver)", "DLM_LINEAR_SOLVER_DENSE (DLMSetLinearSolver)"},
    {"linear solver klu (--linear-solver)", "DLM_LINEAR_SOLVER_KLU (DLMSetLinearSolver)"},
    {"linear solver cholesky (--linear-solver)", "DLM_LINEAR_SOLVER_CHOLESKY (DLMSetLinearSolver)"},
    {"linear solver banded (--linear-solver)", "DLM_LINEAR_SOLVER_BANDED (DLMSetLinearSolver)"},
    {"use the dense path (MechanicalRhs, --linear-solver dense)",
     "call DLMSetLinearSolver(dlm_mem, DLM_LINEAR_SOLVER_DENSE)"},
    {"--linear-solver dense", "DLMSetLinearSolver(dlm_mem, DLM_LINEAR_SOLVER_DENSE)"},
    {"this model declares no sparsity pattern with a block-diagonal mass",
     "this model has no CSR pattern (DLMSetJacobianSparsity), or a dense mass (DLMSetMassFn)"},
    {"so only the dense path applies (dense or auto)",
     "so only the dense path applies (DLM_LINEAR_SOLVER_AUTO or DLM_LINEAR_SOLVER_DENSE)"},
    {"a user weighting X or Y is a dense n×n matrix, which only the dense path takes; use the "
     "dense or auto linear solver, or the identity or inverse-mass weighting",
     "a user weighting (DLMSetWeightMatrixFns) is a dense n×n matrix, which only the dense path "
     "takes; use DLM_LINEAR_SOLVER_AUTO or DLM_LINEAR_SOLVER_DENSE, or DLMSetWeighting's "
     "DLM_WEIGHT_IDENTITY or DLM_WEIGHT_INVERSE_MASS"},
    {"relative_pivot · max", "the relative pivot tolerance · max"},
    // The model's functions (mechanical_rhs.cc).
    {"(Forces f[", "(DLMSetForcesFn f["},
    // The plugins' entry points (erk_plugin.cc, arkstep_plugin.cc, cvode_plugin.cc).
    {"ErkPlugin::Attach", "DLMAttachERKStep"},
    {"ErkPlugin::Detach", "DLMDetachERKStep"},
    {"ArkStepPlugin::Attach", "DLMAttachARKStep"},
    {"ArkStepPlugin::Detach", "DLMDetachARKStep"},
    {" (CvodePlugin::ReInit)", ""},  // "DLMCVodeReInit (CvodePlugin::ReInit)" in one message
    {"CvodePlugin::ReInit", "DLMCVodeReInit"},
    {"CvodePlugin::Init", "DLMCVodeInit"},
    {"CvodePlugin::Detach", "DLMDetachCVode"},
    {"CvodePluginOptions", "the CVODE options"},
    {"CvodePlugin sets 5", "DLMCVodeInit sets 5"},
};

}  // namespace

std::string InCTerms(std::string message) {
  for (const auto& [from, to] : kCNames) {
    const std::string::size_type length = std::char_traits<char>::length(from);
    for (std::string::size_type at = message.find(from); at != std::string::npos;
         at = message.find(from, at)) {
      message.replace(at, length, to);
      at += std::char_traits<char>::length(to);
    }
  }
  return message;
}

}  // namespace internal
}  // namespace dlm

// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The C API's vocabulary in its messages. The core and the plugins name their knobs as the C++
/// API and `dlm run` know them (`MultiplierOptions::rank_deficient`, `--linear-solver dense`,
/// `ErkPlugin::Attach`); a C program has DLMSetRankDeficient, DLM_LINEAR_SOLVER_DENSE and
/// DLMAttachERKStep instead. InCTerms rewrites a message for dlm_c.h: every message the C API
/// returns (DLMGetLastErrorMessage) passes through it once. tests/c_api_failures_test.cc
/// provokes each class of failure and checks that no C++ name or command-line flag is left.
#ifndef DLM_C_MESSAGES_H_
#define DLM_C_MESSAGES_H_

#include <string>

namespace dlm {
namespace internal {

/// `message` with the C++ and command-line names of the table in c_messages.cc replaced by the
/// C functions and constants of dlm_c.h. May throw std::bad_alloc.
std::string InCTerms(std::string message);

}  // namespace internal
}  // namespace dlm

#endif  // DLM_C_MESSAGES_H_

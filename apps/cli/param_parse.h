// SPDX-License-Identifier: BSD-3-Clause
// The value of a --param flag, shared by every subcommand that takes one.
#ifndef DLM_APPS_CLI_PARAM_PARSE_H_
#define DLM_APPS_CLI_PARAM_PARSE_H_

#include <string>
#include <utility>

namespace dlm {

// "NAME=VALUE" → (NAME, VALUE) with VALUE a finite number in strtod's syntax and nothing after
// it; throws Error(kIllInput) naming the flag, the text and the expected form otherwise.
std::pair<std::string, double> ParseParam(const std::string& text);

}  // namespace dlm

#endif  // DLM_APPS_CLI_PARAM_PARSE_H_

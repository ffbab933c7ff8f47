// SPDX-License-Identifier: BSD-3-Clause
// Parsing of --param NAME=VALUE.
#include "apps/cli/param_parse.h"

#include <cmath>
#include <cstdlib>

#include "dlm/error.h"

namespace dlm {

std::pair<std::string, double> ParseParam(const std::string& text) {
  const size_t eq = text.find('=');
  const std::string value_text = eq == std::string::npos ? "" : text.substr(eq + 1);
  char* end = nullptr;
  const double value = std::strtod(value_text.c_str(), &end);
  // value_text.c_str() ends at the first NUL: a NUL inside the text is malformed too.
  if (eq == std::string::npos || eq == 0 || value_text.empty() || *end != '\0' ||
      end != value_text.c_str() + value_text.size() || !std::isfinite(value)) {
    throw Error(ReturnCode::kIllInput, "--param '" + text +
                                           "': expected NAME=VALUE with a finite number, e.g. "
                                           "--param g=9.81");
  }
  return {text.substr(0, eq), value};
}

}  // namespace dlm

// SPDX-License-Identifier: BSD-3-Clause
// Escaping of free text for the result files: a CSV cell (RFC 4180 quoting) and a JSON string.
#ifndef DLM_APPS_CLI_TEXT_ESCAPE_H_
#define DLM_APPS_CLI_TEXT_ESCAPE_H_

#include <string>

namespace dlm {

// `text` as one quoted CSV cell: "…" with each " doubled; line breaks become spaces so that
// every row stays on one line.
std::string CsvQuote(const std::string& text);

// `text` as a JSON string literal: "…" with ", \ and control characters escaped.
std::string JsonString(const std::string& text);

}  // namespace dlm

#endif  // DLM_APPS_CLI_TEXT_ESCAPE_H_

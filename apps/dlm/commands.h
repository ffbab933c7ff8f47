// SPDX-License-Identifier: BSD-3-Clause
// The subcommands that belong to the `dlm` program itself (the ones comparisons/ contributes, and
// the exit statuses, are in drivers/commands.h). Same convention: each registers its flags on a
// CLI11 app and returns the function that runs it, which returns the process exit status.
#ifndef DLM_APPS_DLM_COMMANDS_H_
#define DLM_APPS_DLM_COMMANDS_H_

#include <CLI/CLI.hpp>

#include "drivers/commands.h"

namespace dlm {

// dlm run: one simulation, CSV or a summary (run_command.cc).
CommandFn AddRunCommand(CLI::App& app);
// dlm ensemble: perturbed starts on threads or MPI ranks (ensemble_command.cc).
CommandFn AddEnsembleCommand(CLI::App& app);

}  // namespace dlm

#endif  // DLM_APPS_DLM_COMMANDS_H_

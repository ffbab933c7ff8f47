// SPDX-License-Identifier: BSD-3-Clause
// Where the plot scripts of `dlm` are, found relative to the running program (no path into the
// source tree is compiled in): the installed layout <prefix>/bin/dlm with
// <prefix>/share/dlm/plots, and the build tree, where the build copies comparisons/plots to
// <build>/share/dlm/plots beside the program. The environment variable DLM_PLOT_DIR, when set,
// overrides both.
#ifndef DLM_APPS_CLI_PLOT_SCRIPTS_H_
#define DLM_APPS_CLI_PLOT_SCRIPTS_H_

#include <string>

namespace dlm {

// The directory that holds plot_paper.py and the other plot scripts (see the top of this file).
// Throws Error(kIllInput) naming the places it looked when none holds them.
std::string PlotScriptDir();

}  // namespace dlm

#endif  // DLM_APPS_CLI_PLOT_SCRIPTS_H_

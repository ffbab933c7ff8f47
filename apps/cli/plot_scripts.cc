// SPDX-License-Identifier: BSD-3-Clause
// The plot scripts, relative to the running program.
#include "apps/cli/plot_scripts.h"

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "dlm/error.h"

namespace dlm {

std::string PlotScriptDir() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("DLM_PLOT_DIR"); env != nullptr && *env != '\0') return env;
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (error) {
    throw Error(ReturnCode::kIllInput,
                "cannot find the plot scripts: /proc/self/exe is unreadable (" + error.message() +
                    "); set DLM_PLOT_DIR to the directory of plot_paper.py");
  }
  const fs::path bin = exe.parent_path();
  const fs::path candidates[] = {bin / ".." / "share" / "dlm" / "plots",  // installed
                                 bin / "share" / "dlm" / "plots"};        // build tree
  for (const fs::path& dir : candidates) {
    if (fs::exists(dir / "plot_paper.py", error)) return fs::weakly_canonical(dir).string();
  }
  throw Error(ReturnCode::kIllInput,
              "cannot find the plot scripts beside " + exe.string() + " (looked in " +
                  candidates[0].string() + " and " + candidates[1].string() +
                  "); reinstall dlm, or set DLM_PLOT_DIR to the directory of plot_paper.py");
}

}  // namespace dlm

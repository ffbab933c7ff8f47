// SPDX-License-Identifier: BSD-3-Clause
// The SUNDIALS a process runs on: version, loaded library, optimisation marker.
#include "dlm/internal/sundials_build_info.h"

#include <dlfcn.h>

#include <arkode/arkode_erkstep.h>
#include <sundials/sundials_config.h>
#include <sundials/sundials_version.h>

#include <fstream>
#include <string>

namespace dlm {
namespace {

// The directory part of a path ("" for a bare name).
std::string Dirname(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash);
}

}  // namespace

SundialsBuildInfo GetSundialsBuildInfo() {
  SundialsBuildInfo info;
  info.built_against = SUNDIALS_VERSION;
  char version[64] = {0};
  if (SUNDIALSGetVersion(version, sizeof(version)) == 0) info.version = version;
  Dl_info dl{};
  if (dladdr(reinterpret_cast<void*>(&ERKStepCreate), &dl) != 0 && dl.dli_fname != nullptr) {
    info.library_path = dl.dli_fname;
  }
  if (info.library_path.empty()) return info;
  // PREFIX/lib/libsundials_arkode.so.N → PREFIX/share/dlm/sundials-build.txt
  const std::string prefix = Dirname(Dirname(info.library_path));
  std::ifstream marker(prefix + "/share/dlm/sundials-build.txt");
  std::string line;
  while (std::getline(marker, line)) {
    if (line == "optimised=yes") info.optimised = true;
    if (line.rfind("c_flags=", 0) == 0) info.build_flags = line.substr(8);
  }
  return info;
}

std::string DescribeSundialsBuild(const SundialsBuildInfo& info) {
  std::string text = "SUNDIALS " + (info.version.empty() ? std::string("?") : info.version) +
                     ", " + (info.library_path.empty() ? std::string("library path unknown")
                                                       : info.library_path);
  if (info.optimised) {
    text += " (optimised build: " + info.build_flags + ")";
  } else {
    text += " (no optimisation marker: not the build of scripts/quickstart.sh deps; Debian's "
            "packaged SUNDIALS is compiled without optimisation)";
  }
  text += "; built against SUNDIALS " + info.built_against;
  const auto major = [](const std::string& v) { return v.substr(0, v.find('.')); };
  if (!info.version.empty() && major(info.version) != major(info.built_against)) {
    text += " (another major version than the one loaded: rebuild dlm against it)";
  }
  return text;
}

}  // namespace dlm

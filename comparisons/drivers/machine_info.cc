// SPDX-License-Identifier: BSD-3-Clause
// The facts of machine_info.h.
#include "drivers/machine_info.h"

#include <unistd.h>

#include <fstream>
#include <sstream>

#include "baselines/simbody_stepper.h"
#include "dlm/internal/sundials_build_info.h"

// Set for this file only in CMakeLists.txt.
#ifndef DLM_BUILD_FLAGS
#define DLM_BUILD_FLAGS "unknown"
#endif

namespace dlm {

MachineInfo GetMachineInfo() {
  MachineInfo m;
  m.cpu = "unknown";
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0) {
      const size_t colon = line.find(':');
      if (colon != std::string::npos) m.cpu = line.substr(line.find_first_not_of(" \t", colon + 1));
      break;
    }
  }
  m.cpus = static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN));
  std::ifstream loadavg("/proc/loadavg");
  std::string a, b, c;
  if (loadavg >> a >> b >> c) m.load = a + " " + b + " " + c;
#ifdef __VERSION__
  m.compiler = __VERSION__;
#endif
  m.build_flags = DLM_BUILD_FLAGS;
  m.sundials = DescribeSundialsBuild(GetSundialsBuildInfo());
  m.simbody = SimbodyBuildInfo();
  return m;
}

}  // namespace dlm

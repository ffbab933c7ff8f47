// SPDX-License-Identifier: BSD-3-Clause
// What a measurement ran on, recorded with its results: the CPU model (/proc/cpuinfo), the
// number of online CPUs, the load average when it started (/proc/loadavg), the compiler and the
// flags dlm was built with, and the SUNDIALS build it runs on (sundials_build_info.h) and the
// Simbody one, if any.
#ifndef DLM_COMPARISONS_DRIVERS_MACHINE_INFO_H_
#define DLM_COMPARISONS_DRIVERS_MACHINE_INFO_H_

#include <string>

namespace dlm {

struct MachineInfo {
  std::string cpu;          // "model name" of /proc/cpuinfo ("unknown" if absent)
  int cpus = 0;             // online CPUs (sysconf)
  std::string load;         // the first three fields of /proc/loadavg
  std::string compiler;     // the compiler's __VERSION__
  std::string build_flags;  // CMAKE_BUILD_TYPE and its C++ flags
  std::string sundials;     // DescribeSundialsBuild()
  std::string simbody;      // SimbodyBuildInfo() (simbody_stepper.h; "none" without Simbody)
};

// Reads the facts above now.
MachineInfo GetMachineInfo();

}  // namespace dlm

#endif  // DLM_COMPARISONS_DRIVERS_MACHINE_INFO_H_

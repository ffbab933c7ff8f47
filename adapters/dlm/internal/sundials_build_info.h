// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Which SUNDIALS a program runs on: the version, the shared library actually loaded and
/// whether it is the optimised build that `scripts/quickstart.sh deps` makes (docs/sundials.md
/// "Debian's build"). SUNDIALS 6.4.1 records no compiler flags, so the optimised build is told by
/// the marker file `PREFIX/share/dlm/sundials-build.txt` that scripts/build_sundials.sh writes
/// into its prefix, found from the loaded library's directory (PREFIX/lib).
#ifndef DLM_SUNDIALS_BUILD_INFO_H_
#define DLM_SUNDIALS_BUILD_INFO_H_

#include <string>

namespace dlm {

/// What is known of the SUNDIALS this process runs on.
struct SundialsBuildInfo {
  std::string version;       ///< SUNDIALSGetVersion of the loaded library, e.g. "7.1.1"
  std::string built_against;  ///< SUNDIALS_VERSION of the headers dlm was compiled with
  std::string library_path;  ///< the loaded ARKODE library (dladdr of ERKStepCreate); "" if unknown
  bool optimised = false;    ///< the marker of scripts/build_sundials.sh says optimised=yes
  std::string build_flags;   ///< the marker's c_flags (empty without a marker)
};

/// Reads the facts above from the running process.
SundialsBuildInfo GetSundialsBuildInfo();

/// One line for `dlm --version`: "SUNDIALS 7.1.1, /path/libsundials_arkode.so.6 (optimised: …);
/// built against SUNDIALS 7.1.1" or "(… no optimisation marker: Debian's packaged build is
/// compiled without optimisation)"; a loaded major version other than the built one is named.
std::string DescribeSundialsBuild(const SundialsBuildInfo& info);

}  // namespace dlm

#endif  // DLM_SUNDIALS_BUILD_INFO_H_

// SPDX-License-Identifier: BSD-3-Clause
// Tests that the one version number (project(VERSION) in CMakeLists.txt) reaches dlm/version.h
// consistently, that `dlm --version` prints it, and that it names the SUNDIALS it runs on: the
// library loaded from the prefix the build was configured with, the version it was built
// against and, for the prefixes of scripts/build_sundials.sh, the optimisation marker.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <string>

#include "dlm/version.h"

namespace {

TEST(Version, HeaderStringMatchesItsNumbers) {
  const std::string expected = std::to_string(DLM_VERSION_MAJOR) + "." +
                               std::to_string(DLM_VERSION_MINOR) + "." +
                               std::to_string(DLM_VERSION_PATCH);
  EXPECT_EQ(std::string(DLM_VERSION_STRING), expected);
}

// The output of `dlm --version`; fails the test on a non-zero exit.
std::string VersionOutput() {
  FILE* pipe = popen(DLM_EXECUTABLE " --version", "r");
  EXPECT_NE(pipe, nullptr);
  if (pipe == nullptr) return "";
  std::string out;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
  const int raw = pclose(pipe);
  EXPECT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0);
  return out;
}

// dlm/version.h records the SUNDIALS of the build (it stops a program whose SUNDIALS headers
// have another major version: #error, checked by scripts/check_package.sh).
TEST(Version, HeaderNamesTheSundialsOfTheBuild) {
  const std::string recorded = std::to_string(DLM_SUNDIALS_VERSION_MAJOR) + "." +
                               std::to_string(DLM_SUNDIALS_VERSION_MINOR) + "." +
                               std::to_string(DLM_SUNDIALS_VERSION_PATCH);
  EXPECT_EQ(recorded, DLM_SUNDIALS_VERSION_STRING);
  EXPECT_EQ(recorded, DLM_EXPECT_SUNDIALS_VERSION);
  EXPECT_EQ(DLM_SUNDIALS_VERSION_MAJOR, SUNDIALS_VERSION_MAJOR);
}

TEST(Version, ProgramPrintsTheHeaderVersion) {
  const std::string out = VersionOutput();
  EXPECT_EQ(out.substr(0, out.find('\n') + 1), std::string("dlm ") + DLM_VERSION_STRING + "\n");
}

TEST(Version, ProgramNamesTheSundialsLibraryItLoaded) {
  const std::string out = VersionOutput();
  std::printf("dlm --version:\n%s", out.c_str());
  const std::string second = out.substr(out.find('\n') + 1);
  // The SUNDIALS found at configure time, loaded at run time and named as the one built against.
  EXPECT_EQ(second.rfind("SUNDIALS " DLM_EXPECT_SUNDIALS_VERSION ", ", 0), 0u) << second;
  EXPECT_NE(second.find("; built against SUNDIALS " DLM_EXPECT_SUNDIALS_VERSION),
            std::string::npos)
      << second;
  // The loaded ARKODE library lives in the configured prefix (Debian's: under /usr/lib).
  EXPECT_NE(second.find(std::string(DLM_SUNDIALS_PREFIX) + "/lib"), std::string::npos) << second;
  EXPECT_NE(second.find("libsundials_arkode.so"), std::string::npos) << second;
  if (DLM_EXPECT_OPTIMISED_SUNDIALS) {
    EXPECT_NE(second.find("(optimised build: -O2"), std::string::npos) << second;
  } else {
    EXPECT_NE(second.find("no optimisation marker"), std::string::npos) << second;
  }
}

}  // namespace

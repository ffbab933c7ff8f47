// Tests that the one version number (project(VERSION) in CMakeLists.txt) reaches dlm/version.h
// consistently and that `dlm --version` prints it.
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

TEST(Version, ProgramPrintsTheHeaderVersion) {
  FILE* pipe = popen(DLM_EXECUTABLE " --version", "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buffer[256];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
  const int raw = pclose(pipe);
  EXPECT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0);
  EXPECT_EQ(out, std::string("dlm ") + DLM_VERSION_STRING + "\n");
}

}  // namespace

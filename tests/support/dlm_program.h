// SPDX-License-Identifier: BSD-3-Clause
// Running the `dlm` program from a test as another program would: its exit status, standard
// output and standard error captured. The including test target defines DLM_EXECUTABLE (the path
// of the built program, `$<TARGET_FILE:dlm_cli>` in tests/CMakeLists.txt).
#ifndef DLM_TESTS_SUPPORT_DLM_PROGRAM_H_
#define DLM_TESTS_SUPPORT_DLM_PROGRAM_H_

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace dlm {
namespace testing {

// What one run of the program left: its exit status (-1 if it did not exit normally) and the
// text it wrote on standard output and standard error.
struct ProgramResult {
  int status;
  std::string out;
  std::string err;
};

// The whole content of the file at PATH ("" if it cannot be read).
inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline bool Exists(const std::string& path) { return access(path.c_str(), F_OK) == 0; }

// A fresh directory below /tmp (mkdtemp), a new one at every call.
inline std::string TempDir() {
  char name[] = "/tmp/dlm-test-XXXXXX";
  return mkdtemp(name);
}

// The lines of TEXT, without their newlines.
inline std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// Runs `PREFIX dlm ARGS` (PREFIX e.g. an mpirun command, or "") through the shell, standard input
// from /dev/null, standard output and standard error captured.
inline ProgramResult RunDlm(const std::string& prefix, const std::string& args) {
  static const std::string dir = TempDir();
  const std::string out = dir + "/stdout", err = dir + "/stderr";
  const std::string command =
      prefix + std::string(DLM_EXECUTABLE) + " " + args + " >" + out + " 2>" + err + " </dev/null";
  const int raw = std::system(command.c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, ReadFile(out), ReadFile(err)};
}

// Runs `dlm ARGS` with standard output and standard error captured.
inline ProgramResult Dlm(const std::string& args) { return RunDlm("", args); }

}  // namespace testing
}  // namespace dlm

#endif  // DLM_TESTS_SUPPORT_DLM_PROGRAM_H_

// SPDX-License-Identifier: BSD-3-Clause
// dlm bench rhs: the CSV contract (problem,variant,ns_per_rhs,instructions_per_rhs), one row per
// variant with a positive time, and a clear refusal of an unknown problem.
#include <gtest/gtest.h>

#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "support/dlm_program.h"

namespace {

// `dlm bench rhs ARGS`: its exit status, standard output and standard error together (the
// refusal is on stderr), in a directory of this process's own (ctest runs tests in parallel).
std::string RunBenchRhs(const std::string& args, int* status) {
  const dlm::testing::ProgramResult r = dlm::testing::RunDlm("", "bench rhs " + args);
  *status = r.status;
  return r.out + r.err;
}

TEST(BenchRhs, CsvHasTheContractColumnsAndEveryVariant) {
  for (const char* problem : {"andrews", "caraxis", "pendulum"}) {
    int status = 0;
    const std::string csv = RunBenchRhs(
        std::string("--problem ") + problem + " --evaluations 2000 --no-instructions", &status);
    ASSERT_EQ(status, 0) << csv;
    std::istringstream lines(csv);
    std::string line;
    ASSERT_TRUE(std::getline(lines, line));
    EXPECT_EQ(line, "problem,variant,ns_per_rhs,instructions_per_rhs");
    std::vector<std::string> variants;
    while (std::getline(lines, line)) {
      std::istringstream fields(line);
      std::string p, variant, ns, instructions;
      std::getline(fields, p, ',');
      std::getline(fields, variant, ',');
      std::getline(fields, ns, ',');
      std::getline(fields, instructions, ',');
      EXPECT_EQ(p, problem);
      EXPECT_GT(std::stod(ns), 0.0) << line;
      EXPECT_EQ(instructions, "") << line;  // --no-instructions
      variants.push_back(variant);
    }
    std::cout << problem << ": " << variants.size() << " variants\n";
    EXPECT_EQ(variants, (std::vector<std::string>{"dlm", "floor", "erkstep-stage"}));
  }
}

TEST(BenchRhs, UnknownProblemIsRefusedWithTheValidNames) {
  int status = 0;
  const std::string text = RunBenchRhs("--problem chain", &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(text.find("andrews, caraxis, pendulum"), std::string::npos) << text;
}

}  // namespace

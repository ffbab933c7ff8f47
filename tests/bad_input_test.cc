// SPDX-License-Identifier: BSD-3-Clause
// Bad input on the command line and what `dlm` answers (docs/faults.md "Bad input and faults"):
// every unknown name lists the valid choices, every malformed or non-finite number names its
// flag, the exit status is 2 for bad input and 1 for a failed run, a failed run leaves no file
// that looks like a result, and a step too large for stability is reported instead of a blow-up.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "support/dlm_program.h"

namespace {

using Result = dlm::testing::ProgramResult;
using dlm::testing::Dlm;
using dlm::testing::ReadFile;
using dlm::testing::TempDir;

struct Case {
  const char* args;
  int status;
  std::vector<const char*> expected;  // each must appear on stderr
};

void ExpectAnswers(const std::vector<Case>& cases) {
  for (const Case& c : cases) {
    const Result r = Dlm(c.args);
    std::cout << "dlm " << c.args << "  ->  " << r.status << ": " << r.err;
    EXPECT_EQ(r.status, c.status) << c.args << "\n" << r.err;
    for (const char* text : c.expected) {
      EXPECT_NE(r.err.find(text), std::string::npos)
          << "dlm " << c.args << ": stderr lacks '" << text << "':\n" << r.err;
    }
  }
}

TEST(BadInput, NonFiniteStartValuesAndParametersAreRefusedNamingTheComponent) {
  ExpectAnswers({
      {"run --step 0.01 --t-end 1 --x0 nan,0", 2, {"x[0]", "finite"}},
      {"run --step 0.01 --t-end 1 --y0 0,inf", 2, {"y[1]", "finite"}},
      {"run --step 0.01 --t-end 1 --x0 1,-inf", 2, {"x[1]", "finite"}},
      {"run --step 0.01 --t-end 1 --param g=nan", 2, {"g=nan", "finite"}},
      {"run --step 0.01 --t-end 1 --param l=inf", 2, {"l=inf", "finite"}},
  });
}

TEST(BadInput, UnknownNamesListTheValidChoices) {
  ExpectAnswers({
      {"run --step 0.01 --t-end 1 --problem moon", 2, {"--problem", "pendulum", "chain"}},
      {"run --step 0.01 --t-end 1 --method rk5", 2, {"--method", "merson", "rk4"}},
      {"run --rtol 1e-6 --atol 1e-8 --t-end 1 --solver ida", 2, {"--solver", "ida-ggl"}},
      {"run --step 0.01 --t-end 1 --linear-solver lu", 2, {"--linear-solver", "klu", "banded"}},
      {"run --step 0.01 --t-end 1 --formulation exact", 2, {"--formulation", "discrete"}},
      {"run --step 0.01 --t-end 1 --param q=2", 2, {"'q'", "m", "l", "g"}},
      {"run --step 0.01 --t-end 1 --problem chain --param n=5", 2, {"'n'", "links"}},
      {"compare --problem moon --out /tmp/dlm-never", 2, {"moon", "andrews"}},
      {"bench scaling --problem moon --csv -", 2, {"moon", "chain"}},
      {"bench soak --cases moon", 2, {"moon", "pendulum", "chain"}},
      {"frobnicate", 2, {"frobnicate", "run", "paper", "compare", "bench"}},
  });
}

TEST(BadInput, MalformedNumbersNameTheirFlag) {
  ExpectAnswers({
      {"run --step abc --t-end 1", 2, {"--step"}},
      {"run --step 0.01 --t-end 1x", 2, {"--t-end"}},
      {"run --step 0.01 --t-end 1 --x0 1,zero", 2, {"--x0"}},
      {"run --step 0.01 --t-end 1 --param g=9.8.1", 2, {"--param", "NAME=VALUE"}},
      {"run --step 0.01 --t-end 1 --param =3", 2, {"--param", "NAME=VALUE"}},
      {"run --step 0.01 --t-end 1 --param g=", 2, {"--param", "NAME=VALUE"}},
      {"run --step 0.01 --t-end 1 --param g", 2, {"--param", "NAME=VALUE"}},
      {"run --step 1e400 --t-end 1", 2, {"step size h = inf", "finite"}},
      {"bench soak --samples -3", 2, {"--samples"}},
  });
}

TEST(BadInput, SizesOfModelAndStateThatDoNotMatch) {
  ExpectAnswers({
      {"run --step 0.01 --t-end 1 --x0 1,0,0", 2, {"x has 3 components", "expects 2"}},
      {"run --step 0.01 --t-end 1 --y0 0", 2, {"y has 1 components", "expects 2"}},
      {"run --step 0.01 --t-end 1 --problem circle-flow --y0 0,0", 2, {"first-order"}},
  });
}

TEST(Faults, SingularConstraintsNameRankSizeAndTimeOnEveryBackEnd) {
  ExpectAnswers({
      {"run --step 0.01 --t-end 1 --x0 0,0", 1, {"rank 0 of 1", "t = 0"}},
      {"run --step 0.01 --t-end 1 --problem chain --param links=3 --x0 0,0,0,0,0,0 "
       "--linear-solver dense", 1, {"rank 0 of 3", "t = 0"}},
      {"run --step 0.01 --t-end 1 --problem chain --param links=3 --x0 0,0,0,0,0,0 "
       "--linear-solver klu", 1, {"rank 0 of 3", "t = 0", "klu"}},
      {"run --step 0.01 --t-end 1 --problem chain --param links=3 --x0 0,0,0,0,0,0 "
       "--linear-solver cholesky", 1, {"rank 0 of 3", "t = 0"}},
      {"run --step 0.01 --t-end 1 --problem chain --param links=3 --x0 0,0,0,0,0,0 "
       "--linear-solver banded", 1, {"rank 0 of 3", "t = 0", "banded"}},
  });
}

TEST(Faults, RankDeficientFlagSolvesConsistentRedundantSetsAndReportsInconsistentOnes) {
  // redundant-four-bar: 13 constraints on 10 positions, 9 independent (docs/problems.md §7).
  ExpectAnswers({
      {"run --step 0.01 --t-end 0.1 --problem redundant-four-bar", 1,
       {"rank 9 of 13", "t = 0", "--rank-deficient least-squares"}},
      {"run --step 0.01 --t-end 0.1 --problem redundant-four-bar --rank-deficient least-squares "
       "--stats", 0, {"min_rank", "9"}},
      {"run --step 0.01 --t-end 0.1 --problem n-four-bar --param flat=1", 1,
       {"rank 41 of 81", "t = 0", "--rank-deficient least-squares"}},
      {"run --step 0.01 --t-end 0.1 --problem redundant-four-bar --param length=1.1 "
       "--rank-deficient least-squares", 1, {"inconsistent", "|S z - b|/|b| = ", "t = 0"}},
      // --inconsistency-tolerance reaches the multipliers: above the residual (0.52) the same
      // contradicting set is solved in the least-squares sense, which cannot meet it — the
      // violation grows until the growth monitor stops the run (why the report exists).
      {"run --step 0.01 --t-end 0.1 --problem redundant-four-bar --param length=1.1 "
       "--rank-deficient least-squares --inconsistency-tolerance 0.9", 1, {"unstable", "|P|"}},
      {"run --step 0.01 --t-end 0.1 --problem redundant-four-bar --rank-deficient least-squares "
       "--inconsistency-tolerance -1", 2, {"--inconsistency-tolerance"}},
      {"run --step 0.01 --t-end 0.1 --rank-deficient average", 2, {"--rank-deficient"}},
  });
}

TEST(Faults, StepTooLargeForStabilityIsReportedAndLeavesNoCsv) {
  const std::string dir = TempDir();
  const std::string csv = dir + "/unstable.csv", stats = dir + "/unstable-stats.csv";
  const Result r = Dlm("run --problem chain --param links=100 --method rk4 --step 0.1 "
                       "--t-end 10 --csv " + csv + " --stats-csv " + stats);
  std::cout << r.err;
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("unstable"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("too large"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("inf"), std::string::npos) << r.err;  // stopped long before overflow
  EXPECT_FALSE(std::filesystem::exists(csv));
  // The statistics of a failed run say so in their status column.
  const std::string s = ReadFile(stats);
  EXPECT_NE(s.find(",unstable,"), std::string::npos) << s;
  // The same problem at a stable step runs to the end.
  EXPECT_EQ(Dlm("run --problem chain --param links=100 --method rk4 --step 0.02 --t-end 2")
                .status, 0);
}

TEST(Faults, StartFarFromTheManifoldIsPulledBack) {
  const Result r = Dlm("run --x0 30,0 --method rk4 --step 0.01 --t-end 1 --csv -");
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream in(r.out);
  std::string header, first, line, last;
  std::getline(in, header);
  std::getline(in, first);
  while (std::getline(in, line)) last = line;
  auto column = [&](const std::string& row, const std::string& name) {
    std::istringstream h(header), v(row);
    for (std::string n, cell; std::getline(h, n, ',') && std::getline(v, cell, ',');) {
      if (n == name) return std::stod(cell);
    }
    return -1.0;
  };
  std::cout << "start |x| = 30: P0 " << column(first, "P0") << " -> " << column(last, "P0")
            << " at t = 1\n";
  EXPECT_DOUBLE_EQ(column(first, "P0"), 899.0);
  EXPECT_LT(std::abs(column(last, "P0")), 1e-6);
}

// Every file a command writes appears whole or not at all: a failed command leaves nothing in
// its output directory that looks like a result (no CSV, no PNG, no temporary).
TEST(Outputs, FailedCommandsLeaveNoResultFiles) {
  const std::string dir = TempDir();
  const std::vector<std::string> commands = {
      "run --step 0.01 --t-end 1 --x0 0,0 --csv " + dir + "/run.csv",
      "bench soak --cases pendulum --pendulum-steps 10 --pendulum-step 100 --csv " + dir +
          "/soak.csv",
      "bench scaling --sizes 0 --csv " + dir + "/scaling.csv",
  };
  for (const std::string& c : commands) {
    const Result r = Dlm(c);
    std::cout << "dlm " << c << "  ->  " << r.status << ": " << r.err.substr(0, 300) << "\n";
    EXPECT_NE(r.status, 0) << c;
    EXPECT_FALSE(r.err.empty()) << c;
  }
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const std::string ext = entry.path().extension().string();
    EXPECT_TRUE(entry.is_directory() || (ext != ".csv" && ext != ".png" && ext != ".json" &&
                                         name.find("tmp") == std::string::npos))
        << "left behind: " << entry.path();
  }
}

// The plot scripts render to a temporary name and rename (atomic_save.py): a figure whose
// rendering fails leaves neither the target nor the temporary behind.
TEST(Outputs, PlotsAreWholeOrAbsent) {
  const std::string dir = TempDir();
  const std::string script = dir + "/failing_plot.py";
  std::ofstream(script) << "import sys\n"
                           "sys.path.insert(0, '" DLM_PLOT_DIR "')\n"
                           "from atomic_save import save_figure\n"
                           "class Half:\n"
                           "    def savefig(self, path, **kw):\n"
                           "        open(path, 'w').write('half a PNG')\n"
                           "        raise RuntimeError('renderer died')\n"
                           "class Whole:\n"
                           "    def savefig(self, path, **kw):\n"
                           "        open(path, 'w').write('a whole PNG')\n"
                           "save_figure(Whole(), sys.argv[1] + '/whole.png')\n"
                           "save_figure(Half(), sys.argv[1] + '/half.png')\n";
  const int raw = std::system(("/usr/bin/python3 " + script + " " + dir + " 2>/dev/null").c_str());
  EXPECT_NE(WEXITSTATUS(raw), 0);
  EXPECT_EQ(ReadFile(dir + "/whole.png"), "a whole PNG");
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"failing_plot.py", "whole.png"}));
}

}  // namespace

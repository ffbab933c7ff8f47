// SPDX-License-Identifier: BSD-3-Clause
// Tests of the `dlm` program as other programs use it: the exact CSV columns and time column of
// `dlm run`, errors that name the flag and list the valid choices, non-zero exit statuses, no
// result file after a failed run, and `dlm paper` writing its CSV and PNG files.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "dlm/internal/sundials_compat.h"
#include "support/dlm_program.h"

namespace {

using Result = dlm::testing::ProgramResult;
using dlm::testing::Dlm;
using dlm::testing::Exists;
using dlm::testing::Lines;
using dlm::testing::ReadFile;
using dlm::testing::TempDir;

std::string Format17g(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

TEST(DlmRun, CsvHasTheExactColumnsAndProductTimes) {
  const std::string csv = TempDir() + "/run.csv";
  const Result r = Dlm("run --problem pendulum --formulation discrete --method merson "
                       "--step 0.01 --t-end 1 --csv " + csv);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> lines = Lines(ReadFile(csv));
  ASSERT_EQ(lines.size(), 102u);  // header + t = 0, 0.01, …, 1
  EXPECT_EQ(lines[0].rfind("t,x0,x1,y0,y1,P0,V0", 0), 0u) << lines[0];
  for (size_t k = 0; k <= 100; ++k) {
    const std::string t = lines[k + 1].substr(0, lines[k + 1].find(','));
    EXPECT_EQ(t, Format17g(static_cast<double>(k) * 0.01)) << "row " << k;
  }
  EXPECT_EQ(lines.back().substr(0, 2), "1,");
}

TEST(DlmRun, OutputEveryGivesRowsAtMultiplesOfDt) {
  const Result r = Dlm("run --step 0.01 --t-end 2 --output-every 0.1 --method rk4 --csv -");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 22u);
  for (size_t k = 0; k <= 20; ++k) {
    EXPECT_EQ(lines[k + 1].substr(0, lines[k + 1].find(',')),
              Format17g(static_cast<double>(k) * 0.1));
  }
}

TEST(DlmRun, AdaptiveStepsLandOnEveryOutputTime) {
  for (const char* method : {"merson", "ARKODE_DORMAND_PRINCE_7_4_5", "cvode-adams"}) {
    const Result r = Dlm(std::string("run --method ") + method +
                         " --rtol 1e-8 --atol 1e-10 --t-end 1 --output-every 0.25 --csv -");
    ASSERT_EQ(r.status, 0) << method << ": " << r.err;
    const std::vector<std::string> lines = Lines(r.out);
    ASSERT_EQ(lines.size(), 6u) << method;
    for (size_t k = 0; k <= 4; ++k) {
      EXPECT_EQ(lines[k + 1].substr(0, lines[k + 1].find(',')),
                Format17g(static_cast<double>(k) * 0.25))
          << method;
    }
  }
}

// The CSV columns of the other problem classes: first-order (no y, no V), nonholonomic (V only).
TEST(DlmRun, ColumnsFollowTheProblemClass) {
  const struct {
    const char* problem;
    const char* header;
  } cases[] = {{"circle-flow", "t,x0,x1,P0,lambda0"},
               {"knife-edge", "t,x0,x1,x2,y0,y1,y2,V0,lambda0"},
               {"double-pendulum", "t,x0,x1,x2,x3,y0,y1,y2,y3,P0,P1,V0,V1,lambda0,lambda1,mu0,mu1"}};
  for (const auto& c : cases) {
    const Result r = Dlm(std::string("run --problem ") + c.problem + " --step 0.01 --t-end 0.02 "
                         "--csv -");
    ASSERT_EQ(r.status, 0) << c.problem << ": " << r.err;
    EXPECT_EQ(Lines(r.out)[0], c.header) << c.problem;
  }
}

TEST(DlmRun, StatsTableAndCsv) {
  const std::string csv = TempDir() + "/stats.csv";
  const Result r = Dlm("run --step 0.01 --t-end 1 --stats --stats-csv " + csv);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* field : {"steps", "rhs_evals", "factorizations", "rejected_steps"}) {
    EXPECT_NE(r.err.find(field), std::string::npos) << field;
  }
  const std::vector<std::string> lines = Lines(ReadFile(csv));
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].rfind("steps,rhs_evals,factorizations,rejected_steps,max_abs_P,max_abs_V", 0),
            0u)
      << lines[0];
  // 100 Merson steps of 5 stages; SUNDIALS 6.4 evaluates stage 0 of the step after the last too.
  const std::string evals = dlm::internal::sun::kLazyStageZero ? "500" : "501";
  EXPECT_EQ(lines[1].rfind("100," + evals + "," + evals + ",0,", 0), 0u) << lines[1];
}

// --stats prints "wall seconds: …" and --stats-csv ends with wall_seconds, for every kind of
// solver (fixed, adaptive, CVODE Adams, the baselines); --help says what it covers.
TEST(DlmRun, WallSecondsIsTheLastStatsColumnForEverySolver) {
  const char* runs[] = {"--step 0.01", "--rtol 1e-6 --atol 1e-8",
                        "--method cvode-adams --rtol 1e-6 --atol 1e-8",
                        "--solver ida-ggl --rtol 1e-6 --atol 1e-8",
                        "--solver cvode-projection --rtol 1e-6 --atol 1e-8",
                        "--solver ida-index2 --ida-weights h-scaled --rtol 1e-6 --atol 1e-8",
                        "--solver erk-projection --method rk4 --step 0.01",
                        "--solver erk-projection --rtol 1e-6 --atol 1e-8"};
  for (const char* run : runs) {
    const std::string csv = TempDir() + "/stats.csv";
    const Result r = Dlm(std::string("run --t-end 1 --stats --stats-csv ") + csv + " " + run);
    ASSERT_EQ(r.status, 0) << run << ": " << r.err;
    const size_t at = r.err.find("wall seconds: ");
    ASSERT_NE(at, std::string::npos) << run << ": " << r.err;
    const std::vector<std::string> lines = Lines(ReadFile(csv));
    ASSERT_EQ(lines.size(), 2u) << run;
    const std::string suffix = ",wall_seconds";
    ASSERT_GE(lines[0].size(), suffix.size());
    EXPECT_EQ(lines[0].substr(lines[0].size() - suffix.size()), suffix) << lines[0];
    const double wall = std::stod(lines[1].substr(lines[1].rfind(',') + 1));
    const double printed = std::stod(r.err.substr(at + 14));
    std::cout << run << ": wall_seconds " << wall << "\n";
    EXPECT_TRUE(std::isfinite(wall) && wall > 0.0) << run << ": " << lines[1];
    EXPECT_EQ(wall, printed) << run;
  }
  const Result help = Dlm("run --help");
  EXPECT_NE(help.out.find("wall seconds: the time of the integration itself"), std::string::npos)
      << help.out;
}

// Without --csv a large final state is summarised: first and last components and the count.
TEST(DlmRun, LargeFinalStateIsSummarised) {
  const Result r = Dlm("run --problem chain --param links=1000 --step 0.001 --t-end 0.002");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("(2000 components; --csv FILE writes them all)"), std::string::npos)
      << r.out.substr(0, 2000);
  EXPECT_LT(r.out.size(), 2000u);
  const Result small = Dlm("run --step 0.01 --t-end 0.02");
  ASSERT_EQ(small.status, 0) << small.err;
  EXPECT_EQ(small.out.find("components"), std::string::npos) << small.out;
}

// Every back end integrates the chain to the same state, and --stats names the one used.
TEST(DlmRun, LinearSolverBackEndsAgreeAndAreNamed) {
  std::string reference_last;
  for (const char* backend : {"dense", "klu", "cholesky", "banded", "auto"}) {
    const Result r = Dlm(std::string("run --problem chain --param links=50 --step 0.005 ") +
                         "--t-end 0.1 --stats --csv - --linear-solver " + backend);
    ASSERT_EQ(r.status, 0) << backend << ": " << r.err;
    EXPECT_NE(r.err.find("linear_solver"), std::string::npos);
    if (std::string(backend) != "auto") {
      EXPECT_NE(r.err.find(std::string(backend) + " (requested)"), std::string::npos) << r.err;
    }
    std::istringstream last(Lines(r.out).back());
    std::vector<double> v;
    for (std::string cell; std::getline(last, cell, ',');) v.push_back(std::stod(cell));
    if (reference_last.empty()) {
      reference_last = Lines(r.out).back();
      continue;
    }
    std::istringstream ref(reference_last);
    size_t i = 0;
    double worst = 0.0;
    for (std::string cell; std::getline(ref, cell, ',') && i < v.size() && i < 201; ++i) {
      worst = std::max(worst, std::abs(std::stod(cell) - v[i]));
    }
    std::cout << backend << ": largest difference to dense in t, x, y: " << worst << "\n";
    EXPECT_LT(worst, 1e-10) << backend;
  }
}

TEST(DlmRun, SummaryWithoutCsv) {
  const Result r = Dlm("run --step 0.01 --t-end 1");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("max |P|"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("final x"), std::string::npos) << r.out;
}

// Each bad input: non-zero status, and a message that names the flag and what was expected.
TEST(DlmRun, BadInputsAreExplained) {
  const struct {
    const char* args;
    std::vector<const char*> expected;
  } cases[] = {
      {"--step 0.01 --t-end 1.005", {"--t-end", "whole multiple"}},
      {"--step 0.01 --t-end 1 --output-every 0.015", {"--output-every", "whole multiple"}},
      {"--step 0.01 --t-end 1 --method rk5", {"--method", "merson", "rk4"}},
      {"--step 0.01 --t-end 1 --formulation exact", {"--formulation", "discrete", "classical"}},
      {"--step 0.01 --t-end 1 --problem moon", {"--problem", "pendulum"}},
      {"--step 0.01 --t-end 1 --x-weight heavy", {"--x-weight", "identity", "inverse-mass"}},
      {"--step 0.01 --t-end 1 --param q=2", {"'q'", "m", "l", "g"}},
      {"--step 0.01 --t-end 1 --param g=abc", {"--param", "NAME=VALUE"}},
      {"--step abc --t-end 1", {"--step"}},
      {"--t-end 1", {"--step"}},
      {"--step 0.01", {"--t-end"}},
      {"--step -0.01 --t-end 1", {"--step"}},
      {"--step 0.01 --t-end 1 --x0 1,0,0", {"x has 3 components", "expects 2"}},
      {"--step 0.01 --t-end 1 --x0 nan,0", {"x[0]", "finite"}},
      {"--step 0.01 --t-end 1 --param l=-1", {"l > 0"}},
      {"--step 0.01 --rtol 1e-6 --atol 1e-9 --t-end 1", {"--step", "--rtol", "exclude"}},
      {"--method rk4 --rtol 1e-6 --atol 1e-9 --t-end 1", {"rk4", "embedded", "merson"}},
      {"--method cvode-adams --t-end 1", {"cvode-adams", "--rtol"}},
      {"--rtol 1e-6 --t-end 1", {"--atol"}},
      {"--step 0.01 --t-end 1 --formulation baumgarte", {"--alpha", "--beta"}},
      {"--step 0.01 --t-end 1 --alpha 2", {"baumgarte"}},
      {"--step 0.01 --t-end 1 --x-weight user", {"--x-weight", "C++ API"}},
      {"--step 0.01 --t-end 1 --linear-solver klu", {"--linear-solver", "sparsity"}},
      {"--step 0.01 --t-end 1 --linear-solver magic", {"--linear-solver", "cholesky"}},
      {"--solver erk-projection --step 0.01 --rtol 1e-6 --atol 1e-8 --t-end 1",
       {"erk-projection", "--step", "--rtol"}},
      {"--solver erk-projection --t-end 1", {"erk-projection", "--step", "--rtol"}},
      {"--step 0.01 --t-end 1 --ida-weights h-scaled", {"--ida-weights", "ida-index2"}},
      {"--solver ida-ggl --rtol 1e-6 --atol 1e-8 --t-end 1 --ida-weights light",
       {"--ida-weights", "loose-algebraic"}},
  };
  for (const auto& c : cases) {
    const Result r = Dlm(std::string("run ") + c.args);
    std::cout << "dlm run " << c.args << "  ->  status " << r.status << ": " << r.err;
    EXPECT_NE(r.status, 0) << c.args;
    for (const char* text : c.expected) {
      EXPECT_NE(r.err.find(text), std::string::npos)
          << "dlm run " << c.args << ": stderr lacks '" << text << "':\n" << r.err;
    }
  }
}

TEST(DlmRun, FailedRunLeavesNoResultFile) {
  const std::string dir = TempDir();
  const std::string csv = dir + "/zero-length.csv";
  // A start at the pivot: C = 0, C M⁻¹ Cᵀ singular at t = 0.
  const Result r = Dlm("run --step 0.01 --t-end 1 --x0 0,0 --csv " + csv);
  std::cout << r.err;
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("singular"), std::string::npos) << r.err;
  EXPECT_FALSE(Exists(csv));
  EXPECT_EQ(Lines(Dlm("run --step 0.01 --t-end 1 --x0 0,0 --csv -").out).size(), 0u);
  const Result ls = {0, ReadFile(dir), ""};
  EXPECT_TRUE(ls.out.empty());  // no temporary left behind either
}

TEST(DlmRun, ListProblemsDescribesEveryProblem) {
  const Result r = Dlm("run --list-problems");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("pendulum"), std::string::npos);
  EXPECT_NE(r.out.find("inclined-line"), std::string::npos);
  EXPECT_NE(r.out.find("parameters"), std::string::npos);
}

TEST(Dlm, EverySubcommandHasHelp) {
  for (const char* sub : {"", "run", "paper"}) {
    const Result r = Dlm(std::string(sub) + " --help");
    EXPECT_EQ(r.status, 0) << sub;
    EXPECT_NE(r.out.find("--"), std::string::npos) << sub;
  }
  EXPECT_NE(Dlm("run --help").out.find("--formulation"), std::string::npos);
  EXPECT_NE(Dlm("nonsense").status, 0);
  EXPECT_EQ(Dlm("--version").status, 0);
}

// The mode of a file without the file-type bits.
unsigned ModeOf(const std::string& path) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) return 0;
  return st.st_mode & 07777u;
}

TEST(DlmPaper, WritesEveryExperimentAndFigure) {
  const std::string dir = TempDir() + "/paper";
  // Result files get the umask's mode (0666 & ~umask), not a temporary file's 0600.
  const mode_t old_umask = umask(027);
  const Result r = Dlm("paper --out " + dir);
  umask(old_umask);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_EQ(ModeOf(dir + "/a_discrete.csv"), 0640u) << std::oct << ModeOf(dir + "/a_discrete.csv");
  EXPECT_EQ(ModeOf(dir + "/d_order.png"), 0640u) << std::oct << ModeOf(dir + "/d_order.png");
  for (const char* tag : {"a", "b", "c", "e"}) {
    for (const char* f : {"classical", "discrete"}) {
      EXPECT_TRUE(Exists(dir + "/" + tag + "_" + f + ".csv")) << tag << "_" << f;
    }
  }
  EXPECT_TRUE(Exists(dir + "/d_order.csv"));
  EXPECT_TRUE(Exists(dir + "/d_order_table.csv"));
  // b_violations: the paper's Fig. 6, the violations of formulation B from the start (2, 0).
  for (const char* png : {"a_violations", "b_trajectory", "b_violations", "c_trajectory",
                          "d_order", "e_long_run"}) {
    EXPECT_TRUE(Exists(dir + "/" + png + ".png")) << png;
  }
  EXPECT_NE(r.out.find("Order of the constraint violation"), std::string::npos);
  // The paper's experiment (b): the discrete run ends on the unit circle.
  const std::vector<std::string> b = Lines(ReadFile(dir + "/b_discrete.csv"));
  ASSERT_GT(b.size(), 2u);
  std::istringstream last(b.back());
  std::vector<double> v;
  for (std::string cell; std::getline(last, cell, ',');) v.push_back(std::stod(cell));
  EXPECT_LT(std::abs(v[1] * v[1] + v[2] * v[2] - 1.0), 1e-6);
}

}  // namespace

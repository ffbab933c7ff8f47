// SPDX-License-Identifier: BSD-3-Clause
// The Simbody solvers through the program: `dlm run --solver simbody-cartesian|simbody-pin`
// writes the standard trajectory CSV (the same columns as --solver dlm) and --stats-csv (the
// same header, wall_seconds > 0), takes --simbody-integrator, refuses what Simbody does not
// take; `dlm compare` has the Simbody rows and their ratio table, the Cartesian form up to 100
// links only. Built only with DLM_WITH_SIMBODY.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "drivers/compare_setup.h"
#include "support/dlm_program.h"

namespace {

using dlm::testing::Lines;
using dlm::testing::ProgramResult;
using dlm::testing::ReadFile;
using dlm::testing::RunDlm;
using dlm::testing::TempDir;

std::string Header(const std::string& path) {
  const std::vector<std::string> lines = Lines(ReadFile(path));
  return lines.empty() ? std::string() : lines.front();
}

TEST(SimbodyCli, RunWritesTheSameCsvAndStatsAsDlm) {
  const std::string dir = TempDir();
  const std::string common = "run --problem chain --param links=3 --t-end 0.5 --output-every 0.1 ";
  ProgramResult dlm = RunDlm("", common + "--rtol 1e-6 --atol 1e-6 --csv " + dir +
                                     "/dlm.csv --stats-csv " + dir + "/dlm_stats.csv");
  ASSERT_EQ(dlm.status, 0) << dlm.err;
  for (const char* solver : {"simbody-cartesian", "simbody-pin"}) {
    for (const char* integrator : {"merson"}) {  // cpodes is refused (simbody_stepper.h)
      const std::string name = dir + "/" + solver + "_" + integrator;
      ProgramResult r =
          RunDlm("", common + "--solver " + solver + " --simbody-integrator " + integrator +
                         " --rtol 1e-6 --csv " + name + ".csv --stats-csv " + name + "_stats.csv");
      ASSERT_EQ(r.status, 0) << solver << " " << integrator << ": " << r.err;
      EXPECT_EQ(Header(name + ".csv"), Header(dir + "/dlm.csv")) << solver;
      EXPECT_EQ(Lines(ReadFile(name + ".csv")).size(), 7u) << solver;  // header, t = 0 … 0.5
      const std::vector<std::string> stats = Lines(ReadFile(name + "_stats.csv"));
      ASSERT_EQ(stats.size(), 2u);
      EXPECT_EQ(stats[0], Header(dir + "/dlm_stats.csv"));
      const std::string wall = stats[1].substr(stats[1].rfind(',') + 1);
      EXPECT_GT(std::stod(wall), 0.0) << stats[1];
      EXPECT_NE(stats[1].find("Simbody"), std::string::npos) << stats[1];  // linear_solver
    }
  }
}

TEST(SimbodyCli, RefusesWhatSimbodyDoesNotTake) {
  const std::string run = "run --problem pendulum --t-end 0.5 ";
  ProgramResult atol = RunDlm("", run + "--solver simbody-pin --rtol 1e-6 --atol 1e-6");
  EXPECT_NE(atol.status, 0);
  EXPECT_NE(atol.err.find("--rtol only"), std::string::npos) << atol.err;
  ProgramResult method = RunDlm("", run + "--solver simbody-pin --rtol 1e-6 --method rk4");
  EXPECT_NE(method.status, 0);
  EXPECT_NE(method.err.find("--method"), std::string::npos) << method.err;
  ProgramResult integrator =
      RunDlm("", run + "--rtol 1e-6 --atol 1e-6 --simbody-integrator cpodes");
  EXPECT_NE(integrator.status, 0);
  EXPECT_NE(integrator.err.find("--simbody-integrator"), std::string::npos) << integrator.err;
  ProgramResult other = RunDlm("",
                               "run --problem andrews --t-end 0.01 --solver simbody-pin "
                               "--rtol 1e-6");
  EXPECT_NE(other.status, 0);
  EXPECT_NE(other.err.find("pendulum and the chain"), std::string::npos) << other.err;
}

// The rows of compare_<problem>.csv whose solver column is `solver`.
int RowsOf(const std::string& csv, const std::string& solver) {
  int n = 0;
  for (const std::string& line : Lines(csv)) {
    if (line.find("," + solver + ",") != std::string::npos) {
      EXPECT_NE(line.find(",ok,"), std::string::npos) << line;
      ++n;
    }
  }
  return n;
}

TEST(SimbodyCli, CompareHasTheRows) {
  const std::string dir = TempDir();
  ProgramResult r = RunDlm("",
                           "compare --problem chain --param links=5 --quick --no-plots "
                           "--repeats 1 --quiet --out " +
                               dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string csv = ReadFile(dir + "/compare_chain.csv");
  EXPECT_GT(RowsOf(csv, "simbody-pin"), 0);
  EXPECT_GT(RowsOf(csv, "simbody-cartesian"), 0);
  const std::vector<std::string> ratios = Lines(ReadFile(dir + "/compare_chain_simbody.csv"));
  ASSERT_EQ(ratios.size(), 11u);  // header, 5 targets matched on the final and the grid error
  EXPECT_EQ(ratios[0].rfind("problem,matched_on,target_error,dlm_merson_seconds", 0), 0u);
  EXPECT_NE(r.out.find("Simbody against dlm"), std::string::npos) << r.out;
  EXPECT_NE(ReadFile(dir + "/compare_chain.json").find("\"simbody\": \"Simbody 3.7"),
            std::string::npos);
}

// The plan itself: simbody-pin for any chain, simbody-cartesian up to 100 links.
TEST(SimbodyCli, CompareLeavesTheCartesianFormOutAbove100Links) {
  for (double links : {100.0, 101.0}) {
    bool pin = false, cartesian = false;
    for (const dlm::MethodSpec& m :
         dlm::MethodsFor(dlm::SetupFor("chain", {{"links", links}}, true))) {
      pin = pin || m.solver == "simbody-pin";
      cartesian = cartesian || m.solver == "simbody-cartesian";
    }
    EXPECT_TRUE(pin) << links;
    EXPECT_EQ(cartesian, links <= 100.0) << links;
  }
}

}  // namespace

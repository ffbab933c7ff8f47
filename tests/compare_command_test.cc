// SPDX-License-Identifier: BSD-3-Clause
// Tests of `dlm compare` through the program: the CSV header, every solver with ok status on the
// pendulum (--quick), errors that fall with h for dlm's fixed-step rk4, the JSON and the PNGs;
// IFToMM A02 (n-four-bar) scored by B0's worst error over its 400 outputs from both starts.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "problems/n_four_bar.h"
#include "support/dlm_program.h"

namespace {

using dlm::testing::ReadFile;
using dlm::testing::Exists;

// Splits one CSV line, honouring double-quoted fields ("" inside quotes is a quote).
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

TEST(CompareCommand, PendulumQuick) {
  char name[] = "/tmp/dlm-compare-test-XXXXXX";
  const std::string dir = mkdtemp(name);
  const std::string command = std::string(DLM_EXECUTABLE) +
                              " compare --problem pendulum --quick --out " + dir + " >" + dir +
                              "/stdout 2>" + dir + "/stderr </dev/null";
  const int raw = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(raw));
  ASSERT_EQ(WEXITSTATUS(raw), 0) << ReadFile(dir + "/stderr");
  // Not a terminal: no progress lines on stderr.
  EXPECT_EQ(ReadFile(dir + "/stderr"), "");

  std::istringstream csv(ReadFile(dir + "/compare_pendulum.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  const std::string required =
      "problem,solver,formulation,method,knob,knob_value,error_positions,error_velocities,"
      "max_abs_P,max_abs_V,wall_seconds,steps,rhs_evals,jac_evals,factorizations,status,message";
  ASSERT_EQ(line.substr(0, required.size()), required);
  const std::vector<std::string> header = SplitCsv(line);
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < header.size(); ++i) col[header[i]] = i;

  std::set<std::string> solvers_ok;
  std::set<std::string> solvers_seen;
  std::vector<std::pair<double, double>> rk4;  // (h, error) of dlm discrete rk4 fixed steps
  int rows = 0;
  while (std::getline(csv, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> f = SplitCsv(line);
    ASSERT_EQ(f.size(), header.size()) << line;
    ++rows;
    EXPECT_EQ(f[col["problem"]], "pendulum");
    const std::string label = f[col["solver"]] + "/" + f[col["formulation"]] + "/" +
                              f[col["method"]] + "/" + f[col["knob"]];
    solvers_seen.insert(label);
    EXPECT_EQ(f[col["status"]], "ok") << line;
    if (f[col["status"]] == "ok") {
      solvers_ok.insert(f[col["solver"]]);
      EXPECT_GT(std::stod(f[col["wall_seconds"]]), 0.0) << line;
      EXPECT_GT(std::stol(f[col["steps"]]), 0) << line;
      const double error = std::stod(f[col["error_positions"]]);  // "nan" parses as NaN
      EXPECT_TRUE(error >= 0.0 && error < 10.0) << line;
      // ns_per_rhs = wall_seconds / rhs_evals on every dlm row, empty for the baselines.
      if (f[col["solver"]] == "dlm") {
        // Timed by the run's own RunSummary::wall_seconds (the integration only).
        EXPECT_EQ(f[col["timing"]], "integration") << line;
        EXPECT_NEAR(std::stod(f[col["ns_per_rhs"]]),
                    1e9 * std::stod(f[col["wall_seconds"]]) / std::stod(f[col["rhs_evals"]]),
                    2e-5 * std::stod(f[col["ns_per_rhs"]]))  // both printed to 6 digits
            << line;
      } else {
        EXPECT_EQ(f[col["ns_per_rhs"]], "") << line;
      }
    }
    if (label == "dlm/discrete/rk4/h") {
      rk4.emplace_back(std::stod(f[col["knob_value"]]), std::stod(f[col["error_positions"]]));
    }
  }
  EXPECT_GT(rows, 20);
  for (const char* s : {"dlm", "cvode-projection", "ida-index3", "ida-index2", "ida-ggl"}) {
    EXPECT_TRUE(solvers_ok.count(s)) << s;
  }
  for (const char* label :
       {"dlm/discrete/cvode-adams/rtol", "dlm/classical/rk4/h", "dlm/baumgarte/rk4/h",
        "dlm/discrete/merson/rtol", "ida-index2/index2/bdf/rtol",
        "ida-index2/index2/bdf-h-scaled/rtol", "ida-ggl/ggl/bdf-loose-algebraic/rtol",
        "ida-index3/index3/bdf-h-scaled/rtol", "ida-index2/index2/bdf-scaled-algebraic/rtol",
        "erk-projection/projection/rk4/h",
        "erk-projection/projection/ARKODE_DORMAND_PRINCE_7_4_5/rtol"}) {
    EXPECT_TRUE(solvers_seen.count(label)) << label;
  }
  ASSERT_GE(rk4.size(), 2u);
  for (size_t i = 1; i < rk4.size(); ++i) {
    ASSERT_LT(rk4[i].first, rk4[i - 1].first);
    // Fourth order: the error falls at least like h^3 between sweep points.
    const double ratio = rk4[i - 1].first / rk4[i].first;
    EXPECT_LT(rk4[i].second, rk4[i - 1].second / (ratio * ratio * ratio))
        << "h " << rk4[i].first << " error " << rk4[i].second;
  }

  const std::string json = ReadFile(dir + "/compare_pendulum.json");
  EXPECT_NE(json.find("\"reference\": \"exact"), std::string::npos);
  EXPECT_NE(json.find("\"runs\": ["), std::string::npos);
  for (const char* png : {"/pendulum_work_precision.png", "/pendulum_drift.png"}) {
    EXPECT_TRUE(Exists(dir + png)) << png;
  }
}

// Runs `dlm ARGS` with stdout and stderr into DIR/stdout, DIR/stderr; the exit status.
int RunDlm(const std::string& args, const std::string& dir) {
  const std::string command = std::string(DLM_EXECUTABLE) + " " + args + " >" + dir + "/stdout 2>" +
                              dir + "/stderr </dev/null";
  const int raw = std::system(command.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

// The rows of a CSV file as maps column name -> field.
std::vector<std::map<std::string, std::string>> ReadCsv(const std::string& path) {
  std::istringstream csv(ReadFile(path));
  std::string line;
  std::vector<std::map<std::string, std::string>> rows;
  if (!std::getline(csv, line)) return rows;
  const std::vector<std::string> header = SplitCsv(line);
  while (std::getline(csv, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> f = SplitCsv(line);
    EXPECT_EQ(f.size(), header.size()) << line;
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < header.size() && i < f.size(); ++i) row[header[i]] = f[i];
    rows.push_back(row);
  }
  return rows;
}

// `dlm compare --help` names every variant of the IDA rows (baseline_setup.h, IdaWeights).
TEST(CompareCommand, HelpNamesTheIdaVariants) {
  char name[] = "/tmp/dlm-compare-help-XXXXXX";
  const std::string dir = mkdtemp(name);
  ASSERT_EQ(RunDlm("compare --help", dir), 0);
  const std::string help = ReadFile(dir + "/stdout");
  for (const char* variant : {"bdf-h-scaled", "bdf-loose-algebraic", "bdf-scaled-algebraic", "IDA's defaults"}) {
    EXPECT_NE(help.find(variant), std::string::npos) << variant << " in\n" << help;
  }
}

// A02 with N = 2 (--quick): every row scored on the 401 grid points of [0, 20] against the
// exact parallelogram motion; dlm's rk4 row at h = 0.0125 carries exactly B0's worst Euclidean
// error over the outputs of the same `dlm run` (positions; velocities relative to
// max(1, |Ḃ0|)); the requirement file names the loosest rk4 step meeting 1e-3; the flat start
// runs dlm's rows with least squares.
TEST(CompareCommand, NFourBarScoresB0OverTheA02OutputsFromBothStarts) {
  char name[] = "/tmp/dlm-compare-a02-XXXXXX";
  const std::string dir = mkdtemp(name);
  ASSERT_EQ(RunDlm("compare --problem n-four-bar --param N=2 --quick --no-plots --repeats 1 "
                   "--out " +
                       dir,
                   dir),
            0)
      << ReadFile(dir + "/stderr");
  const auto rows = ReadCsv(dir + "/compare_n-four-bar.csv");
  // 27 methods (7 dlm discrete, 4 classical/Baumgarte, 2 erk-projection, 2 CVODE-projection,
  // 3 IDA formulations × 4 error weights) × 3 knob values.
  EXPECT_EQ(rows.size(), 81u);
  double rk4_error_x = NAN, rk4_error_y = NAN;
  for (const auto& r : rows) {
    EXPECT_EQ(r.at("problem"), "n-four-bar");
    EXPECT_EQ(r.at("t_end"), "20");
    EXPECT_EQ(r.at("grid_points"), "401");
    EXPECT_EQ(r.at("reference"), "exact");
    if (r.at("solver") == "dlm" && r.at("formulation") == "discrete" && r.at("method") == "rk4" &&
        r.at("knob_value") == "0.0125") {
      EXPECT_EQ(r.at("status"), "ok");
      rk4_error_x = std::stod(r.at("error_positions"));
      rk4_error_y = std::stod(r.at("error_velocities"));
    }
  }
  // The same run through `dlm run`, scored here.
  ASSERT_EQ(RunDlm("run --problem n-four-bar --param N=2 --method rk4 --step 0.0125 --t-end 20 "
                   "--output-every 0.05 --csv " +
                       dir + "/run.csv",
                   dir),
            0)
      << ReadFile(dir + "/stderr");
  const auto outputs = ReadCsv(dir + "/run.csv");
  EXPECT_EQ(outputs.size(), 401u);
  const dlm::ParallelogramMotion exact(2, 9.81, M_PI / 2.0, -1.0);
  double worst_x = 0.0, worst_y = 0.0;
  for (const auto& o : outputs) {
    double theta = 0.0, rate = 0.0;
    exact.Angle(std::stod(o.at("t")), &theta, &rate);
    worst_x = std::max(worst_x, std::hypot(std::stod(o.at("x0")) - std::cos(theta),
                                           std::stod(o.at("x1")) - std::sin(theta)));
    worst_y = std::max(worst_y, std::hypot(std::stod(o.at("y0")) + rate * std::sin(theta),
                                           std::stod(o.at("y1")) - rate * std::cos(theta)) /
                                    std::max(1.0, std::abs(rate)));
  }
  std::cout << "A02 N = 2, rk4 h = 0.0125: compare's B0 error " << rk4_error_x << " (velocities "
            << rk4_error_y << "), from dlm run's outputs " << worst_x << " (" << worst_y << ")\n";
  EXPECT_NEAR(rk4_error_x, worst_x, 1e-5 * worst_x);  // the CSV holds 6 digits
  EXPECT_NEAR(rk4_error_y, worst_y, 1e-5 * worst_y);

  bool rk4_listed = false;
  for (const auto& r : ReadCsv(dir + "/compare_n-four-bar_requirement.csv")) {
    EXPECT_EQ(r.at("requirement"), "0.001");
    if (r.at("solver") == "dlm" && r.at("formulation") == "discrete" && r.at("method") == "rk4") {
      rk4_listed = true;
      EXPECT_EQ(r.at("loosest_knob_meeting"), "0.0125");  // 0.05 misses, 0.0125 meets
    }
  }
  EXPECT_TRUE(rk4_listed);
  EXPECT_NE(ReadFile(dir + "/compare_n-four-bar.json").find("\"scored_coordinates\": \"x0 x1\""),
            std::string::npos);

  ASSERT_EQ(RunDlm("compare --problem n-four-bar --param N=2 --param flat=1 --quick --no-plots "
                   "--repeats 1 --out " +
                       dir,
                   dir),
            0)
      << ReadFile(dir + "/stderr");
  EXPECT_NE(
      ReadFile(dir + "/compare_n-four-bar.json").find("\"dlm_rank_deficient\": \"least-squares\""),
      std::string::npos);
  int discrete_ok = 0;
  for (const auto& r : ReadCsv(dir + "/compare_n-four-bar.csv")) {
    // From the singular start the h = 0.05 steps of the 5th- and 8th-order tables leave the
    // velocity manifold in the first step (reported, "unstable"); every smaller step runs.
    if (r.at("solver") == "dlm" && r.at("formulation") == "discrete" && r.at("knob") == "h" &&
        std::stod(r.at("knob_value")) < 0.05) {
      EXPECT_EQ(r.at("status"), "ok") << r.at("method") << " " << r.at("message");
      discrete_ok += r.at("status") == "ok";
    }
  }
  EXPECT_EQ(discrete_ok, 6);  // three tables × two steps from the singular start
}

}  // namespace

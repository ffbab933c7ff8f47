// Tests of `dlm compare` through the program: the CSV header, every solver with ok status on the
// pendulum (--quick), errors that fall with h for dlm's fixed-step rk4, the JSON and the PNGs.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool Exists(const std::string& path) { return access(path.c_str(), F_OK) == 0; }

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
  for (const char* label : {"dlm/discrete/cvode-adams/rtol", "dlm/classical/rk4/h",
                            "dlm/baumgarte/rk4/h", "dlm/discrete/merson/rtol"}) {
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

}  // namespace

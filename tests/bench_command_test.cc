// Tests of `dlm bench scaling` through the program (the exact CSV header, a row for every back
// end × formulation and the floor, positive times), and that the fused tridiagonal floor of
// chain_floor.h computes the same derivative as SparseMechanicalRhs on the chain.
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

#include "dlm/sparse_mechanical_rhs.h"
#include "drivers/chain_floor.h"
#include "problems/chain.h"

namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> Split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, sep)) parts.push_back(part);
  if (!text.empty() && text.back() == sep) parts.push_back("");
  return parts;
}

TEST(BenchScaling, ChainCsvHasEveryBackendAndFormulation) {
  char dir_name[] = "/tmp/dlm-bench-test-XXXXXX";
  const std::string dir = mkdtemp(dir_name);
  const std::string command = std::string(DLM_EXECUTABLE) +
                              " bench scaling --problem chain --sizes 100,1000 --csv - "
                              "--ida-sizes none --min-seconds 0.05 >" + dir + "/out 2>" + dir +
                              "/err </dev/null";
  const int raw = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0) << ReadFile(dir + "/err");
  const std::vector<std::string> lines = Split(ReadFile(dir + "/out"), '\n');
  ASSERT_GE(lines.size(), 2u);
  EXPECT_EQ(lines[0].rfind("problem,size,constraints,backend,formulation,rhs_seconds,"
                           "step_seconds,step_seconds_per_constraint,peak_rss_bytes", 0), 0u)
      << lines[0];
  EXPECT_TRUE(ReadFile(dir + "/err").empty()) << "progress only on a terminal";
  const std::vector<std::string> header = Split(lines[0], ',');
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  std::set<std::string> seen;
  for (size_t k = 1; k < lines.size(); ++k) {
    if (lines[k].empty()) continue;
    const std::vector<std::string> f = Split(lines[k], ',');
    ASSERT_EQ(f.size(), header.size()) << lines[k];
    const std::string backend = f[col["backend"]].substr(0, f[col["backend"]].find('('));
    seen.insert(f[col["size"]] + "/" + backend + "/" + f[col["formulation"]]);
    EXPECT_EQ(f[col["problem"]], "chain");
    EXPECT_EQ(f[col["constraints"]], f[col["size"]]);
    for (const char* c : {"rhs_seconds", "step_seconds", "step_seconds_per_constraint",
                          "peak_rss_bytes", "plain_step_seconds"}) {
      EXPECT_GT(std::atof(f[col[c]].c_str()), 0.0) << c << " in " << lines[k];
    }
  }
  for (const char* size : {"100", "1000"}) {
    for (const char* backend : {"dense", "klu", "cholesky", "banded", "auto",
                                "tridiagonal-floor"}) {
      for (const char* formulation : {"discrete", "classical"}) {
        EXPECT_TRUE(seen.count(std::string(size) + "/" + backend + "/" + formulation))
            << size << " " << backend << " " << formulation;
      }
    }
  }
}

TEST(BenchScaling, BadProblemIsBadInput) {
  const std::string command = std::string(DLM_EXECUTABLE) +
                              " bench scaling --problem nope --sizes 10 >/dev/null 2>&1";
  const int raw = std::system(command.c_str());
  EXPECT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 2);
}

// The floor and SparseMechanicalRhs (X = Y = M⁻¹) give the same derivative to round-off, off
// the manifold and with velocities, for the discrete and classical multipliers.
TEST(ChainFloor, EqualsSparseMechanicalRhs) {
  for (const int N : {1, 2, 7, 200}) {
    const double m = 1.7, l = 0.8, g = 9.81;
    dlm::Chain chain(N, m, l, g);
    dlm::Vector state = dlm::Vector::Zero(4 * N), start(4 * N);
    state.head(2 * N) = chain.StraightStart(0.6);
    for (int i = 0; i < 4 * N; ++i) {
      state[i] += 0.05 * std::sin(1.3 * i + 0.2) * (i < 2 * N ? 1.0 : 20.0);
      start[i] = state[i] + 0.01 * std::cos(0.7 * i);
    }
    for (const dlm::Formulation f : {dlm::Formulation::kDiscrete, dlm::Formulation::kClassical}) {
      for (const char* backend : {"banded", "klu"}) {
        SCOPED_TRACE(std::to_string(N) + " " + backend + " " + ToString(f));
        dlm::MultiplierOptions options;
        options.formulation = f;
        ASSERT_TRUE(dlm::FromString(backend, &options.linear_solver.kind));
        dlm::SparseMechanicalRhs sparse(chain, options);
        dlm::ChainFloorRhs floor(N, m, l, g, f);
        const double h = 0.01;
        sparse.BeginStep(0.0, start.data(), h);
        floor.BeginStep(0.0, start.data(), h);
        dlm::Vector a(4 * N), b(4 * N);
        ASSERT_NO_THROW(sparse.Evaluate(0.1, state.data(), a.data()));
        floor.Evaluate(0.1, state.data(), b.data());
        EXPECT_LE((a - b).cwiseAbs().maxCoeff(), 1e-11 * (1.0 + a.cwiseAbs().maxCoeff()))
            << "N = " << N << " " << ToString(f) << " " << backend;
        EXPECT_LE((sparse.step_start().V - floor.step_start().V).cwiseAbs().maxCoeff(), 1e-12);
        EXPECT_LE((sparse.step_start().P - floor.step_start().P).cwiseAbs().maxCoeff(), 1e-12);
        sparse.EvaluateForOutput(0.1, state.data());
        floor.EvaluateForOutput(0.1, state.data());
        EXPECT_LE((sparse.lambda() - floor.lambda()).cwiseAbs().maxCoeff(),
                  1e-10 * (1.0 + sparse.lambda().cwiseAbs().maxCoeff()));
        EXPECT_LE((sparse.mu() - floor.mu()).cwiseAbs().maxCoeff(),
                  1e-10 * (1.0 + sparse.mu().cwiseAbs().maxCoeff()));
      }
    }
  }
}

}  // namespace

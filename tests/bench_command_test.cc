// SPDX-License-Identifier: BSD-3-Clause
// Tests of `dlm bench scaling` through the program (the exact CSV header, a row for every back
// end × formulation and the floor, positive times; the same for chain3d and net, without the
// floor, with their constraint counts), that the fused tridiagonal floor of chain_floor.h computes
// the same derivative as SparseMechanicalRhs on the chain, and that the rk4 stability estimate
// of stable_step.h agrees with the chain's measured limit and separates stable from unstable
// steps.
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

#include "dlm/internal/sparse_mechanical_rhs.h"
#include "dlm/internal/erk_fixed_step_driver.h"
#include "drivers/chain_floor.h"
#include "drivers/stable_step.h"
#include "problems/chain.h"
#include "support/dlm_program.h"

namespace {

using dlm::testing::ReadFile;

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

// chain3d (--sizes: links, N constraints) and net (--sizes: K, 2K(K−1) constraints): a row for
// every back end × formulation at every size, no floor rows, the step h from the stability
// estimate (positive, the same for every row of a size).
TEST(BenchScaling, Chain3dAndNetCsvHaveEveryBackendAndFormulation) {
  struct Case {
    const char* problem;
    std::vector<std::string> sizes;
    long (*constraints)(long);
  };
  const Case cases[] = {{"chain3d", {"10", "40"}, [](long n) { return n; }},
                        {"net", {"3", "6"}, [](long k) { return 2 * k * (k - 1); }}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.problem);
    char dir_name[] = "/tmp/dlm-bench-test-XXXXXX";
    const std::string dir = mkdtemp(dir_name);
    const std::string command = std::string(DLM_EXECUTABLE) + " bench scaling --problem " +
                                c.problem + " --sizes " + c.sizes[0] + "," + c.sizes[1] +
                                " --csv - --min-seconds 0.02 >" + dir + "/out 2>" + dir +
                                "/err </dev/null";
    const int raw = std::system(command.c_str());
    ASSERT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0) << ReadFile(dir + "/err");
    const std::vector<std::string> lines = Split(ReadFile(dir + "/out"), '\n');
    ASSERT_GE(lines.size(), 2u);
    const std::vector<std::string> header = Split(lines[0], ',');
    std::map<std::string, size_t> col;
    for (size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
    std::set<std::string> seen;
    std::map<std::string, std::string> h_of_size;
    for (size_t k = 1; k < lines.size(); ++k) {
      if (lines[k].empty()) continue;
      const std::vector<std::string> f = Split(lines[k], ',');
      ASSERT_EQ(f.size(), header.size()) << lines[k];
      const std::string backend = f[col["backend"]].substr(0, f[col["backend"]].find('('));
      EXPECT_NE(backend, "tridiagonal-floor");
      EXPECT_NE(f[col["formulation"]], "ida-ggl");
      seen.insert(f[col["size"]] + "/" + backend + "/" + f[col["formulation"]]);
      EXPECT_EQ(f[col["problem"]], c.problem);
      const long size = std::atol(f[col["size"]].c_str());
      EXPECT_EQ(std::atol(f[col["constraints"]].c_str()), c.constraints(size)) << lines[k];
      for (const char* name : {"rhs_seconds", "step_seconds", "step_seconds_per_constraint",
                               "peak_rss_bytes", "h"}) {
        EXPECT_GT(std::atof(f[col[name]].c_str()), 0.0) << name << " in " << lines[k];
      }
      if (!h_of_size.count(f[col["size"]])) h_of_size[f[col["size"]]] = f[col["h"]];
      EXPECT_EQ(f[col["h"]], h_of_size[f[col["size"]]]) << "one h per size";
    }
    for (const std::string& size : c.sizes) {
      std::printf("%s size %s: h = %s\n", c.problem, size.c_str(), h_of_size[size].c_str());
      for (const char* backend : {"dense", "klu", "cholesky", "banded", "auto"}) {
        for (const char* formulation : {"discrete", "classical"}) {
          EXPECT_TRUE(seen.count(size + "/" + backend + "/" + formulation))
              << size << " " << backend << " " << formulation;
        }
      }
    }
  }
}

// rk4 with the discrete multiplier on the chain (straight at π/4, at rest) for `steps` steps of h:
// true when the run succeeded and stayed on the manifold (max |P| ≤ 1e-2).
bool ChainStaysBounded(const dlm::Chain& chain, double h, long steps, double* max_P) {
  dlm::MultiplierOptions options;
  dlm::SparseMechanicalRhs rhs(chain, options);
  dlm::FixedStepOptions fixed;
  fixed.method = "rk4";
  fixed.h = h;
  dlm::ErkFixedStepDriver driver(&rhs, fixed);
  dlm::Vector start = dlm::Vector::Zero(2 * chain.nq());
  start.head(chain.nq()) = chain.StraightStart(M_PI / 4);
  dlm::Vector P(chain.nc());
  *max_P = 0.0;
  const dlm::RunSummary summary =
      driver.Run(0.0, start, steps, 1, [&](long, double t, const double* state) {
        chain.Constraint(t, Eigen::Map<const dlm::Vector>(state, chain.nq()), P);
        const double p = P.cwiseAbs().maxCoeff();
        *max_P = std::isfinite(p) && std::isfinite(*max_P) ? std::max(*max_P, p) : NAN;
      });
  return summary.ok() && std::isfinite(*max_P) && *max_P <= 1e-2;
}

// The estimate 2√2/ω_max at the chain's start against the limit ≈ 0.54/√N measured with
// throwaway programs (docs/notes/bench_scaling.md): within ±30 %; and it separates stable from unstable fixed
// steps (0.8 × the estimate stays bounded over 2 s, 1.3 × it does not). Measured: N = 50:
// 0.080 (0.54/√N = 0.076), N = 200: 0.0395 (0.038); max |P| 7e-6 and 4e-7 at 0.8×, 4e4 and
// 4e8 (or a failed run) at 1.3×.
TEST(StableStep, EstimateMatchesTheChainsLimit) {
  for (const int N : {50, 200}) {
    const dlm::Chain chain(N, 1.0, 1.0, 9.81);
    dlm::MultiplierOptions classical;
    classical.formulation = dlm::Formulation::kClassical;
    dlm::SparseMechanicalRhs rhs(chain, classical);
    dlm::Vector start = dlm::Vector::Zero(2 * chain.nq());
    start.head(chain.nq()) = chain.StraightStart(M_PI / 4);
    const dlm::StableStepEstimate e = dlm::EstimateRk4StableStep(rhs, 0.0, start, 1e-3);
    const double measured = 0.54 / std::sqrt(double(N));
    double P_stable = 0.0, P_unstable = 0.0;
    const bool stable = ChainStaysBounded(chain, 0.8 * e.h_limit, long(2.0 / (0.8 * e.h_limit)),
                                          &P_stable);
    const bool unstable = !ChainStaysBounded(chain, 1.3 * e.h_limit,
                                             long(2.0 / (1.3 * e.h_limit)), &P_unstable);
    std::printf("chain N=%d: estimate 2sqrt(2)/omega_max = %.4f (omega_max %.2f, %d iterations), "
                "0.54/sqrt(N) = %.4f; 0.8x: max|P| %.2e, 1.3x: max|P| %.2e\n",
                N, e.h_limit, e.omega_max, e.iterations, measured, P_stable, P_unstable);
    EXPECT_NEAR(e.h_limit / measured, 1.0, 0.3);
    EXPECT_TRUE(stable);
    EXPECT_TRUE(unstable);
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

// SPDX-License-Identifier: BSD-3-Clause
// Tests of `dlm ensemble`: the noise of member k depends only on (seed, k); a member
// starts at the centre plus its noise and gives what Simulate gives from there; failing members
// are reported while the others go on; the CSV has the exact columns; and the output is byte
// for byte the same with 1 or 2 threads, with more or fewer members, and under `mpirun -np 2`.
#include "apps/dlm/ensemble.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "apps/dlm/ensemble_mpi.h"
#include "apps/dlm/ensemble_report.h"
#include "support/dlm_program.h"

namespace dlm {
namespace {

using Result = testing::ProgramResult;
using testing::Dlm;
using testing::Exists;
using testing::Lines;
using testing::ReadFile;
using testing::RunDlm;
using testing::TempDir;

// An ensemble of the pendulum with rk4 at h = 0.1 and large velocity noise: members whose
// speed is above about 25 rad/s are beyond rk4's stability at that step and blow up (the
// model produces Inf), the slower ones finish. Used wherever failing members must be present.
const char* kMixedEnsemble =
    "ensemble --problem pendulum --method rk4 --step 0.1 --t-end 10 --sigma-y 20 --seed 7 "
    "--no-plot";

EnsembleOptions PendulumOptions() {
  EnsembleOptions o;
  o.request.problem = "pendulum";
  o.request.stepping.method = "merson";
  o.request.stepping.h = 0.01;
  o.request.t_end = 0.5;
  o.members = 4;
  o.seed = 12345;
  o.sigma_x = 0.05;
  o.sigma_y = 0.1;
  return o;
}

TEST(EnsembleNoise, DependsOnlyOnSeedAndMember) {
  const StartNoise a = MemberNoise(42, 3, 2, 2, 0.1, 0.2);
  const StartNoise b = MemberNoise(42, 3, 2, 2, 0.1, 0.2);
  EXPECT_EQ(a.dx, b.dx);
  EXPECT_EQ(a.dy, b.dy);
  // Other members and other seeds draw other noise, including seeds that differ only in the
  // high 32 bits (both halves of S and of k go into the seed sequence).
  for (const StartNoise& other :
       {MemberNoise(42, 4, 2, 2, 0.1, 0.2), MemberNoise(43, 3, 2, 2, 0.1, 0.2),
        MemberNoise(42 + (1ULL << 32), 3, 2, 2, 0.1, 0.2),
        MemberNoise(42, 3 + (1L << 32), 2, 2, 0.1, 0.2)}) {
    EXPECT_NE(other.dx, a.dx);
    EXPECT_NE(other.dy, a.dy);
  }
  // σ scales the same draws: member k's ξ, η do not depend on σ.
  const StartNoise unit = MemberNoise(42, 3, 2, 2, 1.0, 1.0);
  EXPECT_EQ(a.dx, 0.1 * unit.dx);
  EXPECT_EQ(a.dy, 0.2 * unit.dy);
}

TEST(EnsembleNoise, HasTheRequestedMeanAndStandardDeviation) {
  // 4000 members × 2 components per kind: the sample mean is within 4 standard errors of 0 and
  // the sample standard deviation within 4 % of σ (its standard error is σ/√(2n) ≈ 0.8 %).
  const int n = 4000;
  const double sigma_x = 0.3, sigma_y = 2.0;
  double sx = 0, sxx = 0, sy = 0, syy = 0;
  for (int k = 0; k < n; ++k) {
    const StartNoise e = MemberNoise(9, k, 2, 2, sigma_x, sigma_y);
    sx += e.dx.sum();
    sxx += e.dx.squaredNorm();
    sy += e.dy.sum();
    syy += e.dy.squaredNorm();
  }
  const double m = 2.0 * n;
  const double mean_x = sx / m, mean_y = sy / m;
  const double std_x = std::sqrt(sxx / m - mean_x * mean_x);
  const double std_y = std::sqrt(syy / m - mean_y * mean_y);
  std::printf("noise: mean %.4g (x), %.4g (y); std %.4g (x, sigma %.4g), %.4g (y, sigma %.4g)\n",
              mean_x, mean_y, std_x, sigma_x, std_y, sigma_y);
  EXPECT_LT(std::abs(mean_x), 4.0 * sigma_x / std::sqrt(m));
  EXPECT_LT(std::abs(mean_y), 4.0 * sigma_y / std::sqrt(m));
  EXPECT_NEAR(std_x / sigma_x, 1.0, 0.04);
  EXPECT_NEAR(std_y / sigma_y, 1.0, 0.04);
}

TEST(Ensemble, MemberStartsAtTheCentrePlusItsNoiseAndRunsAsSimulateDoes) {
  const EnsembleOptions o = PendulumOptions();
  const Ensemble ensemble(o);
  ASSERT_EQ(ensemble.nx(), 2);
  ASSERT_EQ(ensemble.ny(), 2);
  Vector x0, y0;
  ensemble.MemberStart(2, &x0, &y0);
  const StartNoise noise = MemberNoise(o.seed, 2, 2, 2, o.sigma_x, o.sigma_y);
  Vector centre_x(2), centre_y(2);
  centre_x << 1.0, 0.0;  // the pendulum's default start (docs/problems.md §1)
  centre_y << 0.0, 0.0;
  EXPECT_EQ(x0, centre_x + noise.dx);
  EXPECT_EQ(y0, centre_y + noise.dy);

  SimulationRequest request = o.request;
  request.x0 = x0;
  request.y0 = y0;
  Vector x, y;
  const RunSummary summary = Simulate(request, [&](const OutputRecord& r) {
    x = r.x;
    y = r.y;
  });
  ASSERT_TRUE(summary.ok()) << summary.message;
  const MemberResult member = ensemble.RunMember(2);
  ASSERT_TRUE(member.ok()) << member.message;
  EXPECT_EQ(member.member, 2);
  EXPECT_EQ(member.x, x);
  EXPECT_EQ(member.y, y);
  EXPECT_EQ(member.steps, summary.steps);
  EXPECT_EQ(member.max_abs_P, summary.max_abs_P);
  EXPECT_EQ(member.t_end, o.request.t_end);
}

TEST(Ensemble, ThreadsGiveTheSameResultsInMemberOrder) {
  const Ensemble ensemble(PendulumOptions());
  const std::vector<MemberResult> one = ensemble.RunMembers(0, 4, 1);
  const std::vector<MemberResult> three = ensemble.RunMembers(0, 4, 3);
  const std::vector<MemberResult> tail = ensemble.RunMembers(2, 4, 2);
  ASSERT_EQ(one.size(), 4u);
  ASSERT_EQ(three.size(), 4u);
  ASSERT_EQ(tail.size(), 2u);
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(one[k].member, static_cast<long>(k));
    EXPECT_EQ(three[k].member, static_cast<long>(k));
    EXPECT_EQ(EnsembleCsvRow(one[k], 2, 2), EnsembleCsvRow(three[k], 2, 2));
  }
  EXPECT_EQ(EnsembleCsvRow(tail[0], 2, 2), EnsembleCsvRow(one[2], 2, 2));
  EXPECT_NE(EnsembleCsvRow(one[0], 2, 2), EnsembleCsvRow(one[1], 2, 2));
}

TEST(Ensemble, RefusesBadOptionsNamingTheFlag) {
  for (const auto& [change, flag] : std::vector<std::pair<void (*)(EnsembleOptions*), std::string>>{
           {[](EnsembleOptions* o) { o->members = 0; }, "--members"},
           {[](EnsembleOptions* o) { o->sigma_x = -1.0; }, "--sigma-x"},
           {[](EnsembleOptions* o) { o->sigma_y = NAN; }, "--sigma-y"},
           {[](EnsembleOptions* o) { o->request.x0 = Vector::Zero(3); }, "--x0"}}) {
    EnsembleOptions o = PendulumOptions();
    change(&o);
    try {
      const Ensemble ensemble(o);
      ADD_FAILURE() << flag << ": accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ReturnCode::kIllInput);
      EXPECT_NE(std::string(e.what()).find(flag), std::string::npos) << e.what();
    }
  }
}

TEST(EnsembleSplit, RanksGetContiguousBlocksCoveringEveryMemberOnce) {
  for (long members : {1L, 2L, 7L, 200L}) {
    for (int size : {1, 2, 3, 8}) {
      long next = 0;
      for (int rank = 0; rank < size; ++rank) {
        const auto [first, last] = MembersOfRank(members, rank, size);
        EXPECT_EQ(first, next) << members << " members, rank " << rank << " of " << size;
        EXPECT_LE(last - first, members / size + 1);
        EXPECT_GE(last - first, members / size);
        next = last;
      }
      EXPECT_EQ(next, members) << members << " members over " << size << " ranks";
    }
  }
}

TEST(EnsembleReport, PercentilesInterpolateBetweenOrderStatistics) {
  const std::vector<double> v = {4.0, 1.0, 3.0, 2.0};  // sorted 1 2 3 4, positions 0 … 3
  EXPECT_EQ(Percentile(v, 0), 1.0);
  EXPECT_EQ(Percentile(v, 100), 4.0);
  EXPECT_DOUBLE_EQ(Percentile(v, 50), 2.5);
  EXPECT_DOUBLE_EQ(Percentile(v, 25), 1.75);
  EXPECT_EQ(Percentile({7.0}, 95), 7.0);
  EXPECT_TRUE(std::isnan(Percentile({}, 50)));
  EXPECT_EQ(Percentiles(v, {100, 25, 0}), (std::vector<double>{4.0, 1.75, 1.0}));
}

TEST(EnsembleReport, RowsAndSummaryOfOkAndFailedMembers) {
  MemberResult ok;
  ok.member = 0;
  ok.t_end = 1.0;
  ok.x = Vector::Constant(2, 0.5);
  ok.y = Vector::Constant(2, -1.0);
  ok.steps = 10;
  MemberResult other = ok;
  other.member = 2;
  other.x = Vector::Constant(2, 1.5);
  MemberResult failed;
  failed.member = 1;
  failed.status = ReturnCode::kSingularMatrix;
  failed.message = "C M⁻¹ Cᵀ is singular, \"rank 0\"";
  failed.t_end = 0.25;
  EXPECT_EQ(EnsembleCsvRow(ok, 2, 2), "0,ok,1,0.5,0.5,-1,-1,0,0,10,");
  EXPECT_EQ(EnsembleCsvRow(failed, 2, 2),
            "1,failed,0.25,,,,,0,0,0,\"singular-matrix: C M⁻¹ Cᵀ is singular, \"\"rank 0\"\"\"");
  EXPECT_EQ(EnsembleColumns(2, 0).size(), 3u + 2u + 4u);  // first-order: no y columns

  const EnsembleSummary s = SummariseEnsemble({other, failed, ok}, 2, 2, {0, 50, 100});
  EXPECT_EQ(s.ok, 2);
  EXPECT_EQ(s.failed, 1);
  EXPECT_EQ(s.failed_members, std::vector<long>{1});
  EXPECT_EQ(s.x_mean, Vector::Constant(2, 1.0));
  // Final x at 0.5 and 1.5: each is √2 · 0.5 from the mean; the sample std is √0.5.
  EXPECT_DOUBLE_EQ(s.position_distance[0], std::sqrt(0.5));
  EXPECT_DOUBLE_EQ(s.position_distance[2], std::sqrt(0.5));
  EXPECT_DOUBLE_EQ(s.x_std[0], std::sqrt(0.5));
  EXPECT_EQ(s.velocity_distance[1], 0.0);
}

TEST(DlmEnsemble, HelpDescribesTheFlags) {
  const Result r = Dlm("ensemble --help");
  EXPECT_EQ(r.status, 0) << r.err;
  for (const char* flag : {"--members", "--seed", "--sigma-x", "--sigma-y", "--threads", "--csv",
                           "--summary", "--method", "--step", "--t-end", "--solver"}) {
    EXPECT_NE(r.out.find(flag), std::string::npos) << flag;
  }
}

TEST(DlmEnsemble, CsvHasTheExactColumnsOneRowPerMemberInOrder) {
  const Result r =
      Dlm("ensemble --problem pendulum --members 5 --seed 1 --step 0.01 "
          "--t-end 0.1 --threads 2 --csv -");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_EQ(lines[0], "member,status,t_end,x0,x1,y0,y1,max_abs_P,max_abs_V,steps,message");
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(lines[k + 1].rfind(std::to_string(k) + ",ok,0.10000000000000001,", 0), 0u)
        << lines[k + 1];
    EXPECT_EQ(lines[k + 1].back(), ',') << "an ok row has an empty message: " << lines[k + 1];
  }
  const Result first_order =
      Dlm("ensemble --problem circle-flow --members 2 --seed 1 "
          "--step 0.01 --t-end 0.1 --csv -");
  ASSERT_EQ(first_order.status, 0) << first_order.err;
  EXPECT_EQ(Lines(first_order.out)[0],
            "member,status,t_end,x0,x1,max_abs_P,max_abs_V,steps,message");
}

TEST(DlmEnsemble, OneAndTwoThreadsGiveByteIdenticalFiles) {
  const std::string dir = TempDir();
  const std::string args = std::string(kMixedEnsemble) + " --members 12";
  const Result one =
      Dlm(args + " --threads 1 --csv " + dir + "/1.csv --summary " + dir + "/1.json");
  const Result two =
      Dlm(args + " --threads 2 --csv " + dir + "/2.csv --summary " + dir + "/2.json");
  ASSERT_EQ(one.status, 0) << one.err;
  ASSERT_EQ(two.status, 0) << two.err;
  const std::string csv = ReadFile(dir + "/1.csv");
  EXPECT_EQ(Lines(csv).size(), 13u);
  EXPECT_EQ(csv, ReadFile(dir + "/2.csv"));
  EXPECT_EQ(ReadFile(dir + "/1.json"), ReadFile(dir + "/2.json"));
}

TEST(DlmEnsemble, MoreMembersLeaveTheEarlierMembersUnchanged) {
  const Result three = Dlm("ensemble --members 3 --seed 5 --step 0.01 --t-end 0.2 --csv -");
  const Result seven = Dlm("ensemble --members 7 --seed 5 --step 0.01 --t-end 0.2 --csv -");
  ASSERT_EQ(three.status, 0) << three.err;
  ASSERT_EQ(seven.status, 0) << seven.err;
  const std::vector<std::string> a = Lines(three.out), b = Lines(seven.out);
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(b.size(), 8u);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << "line " << i;
  const Result other_seed = Dlm("ensemble --members 3 --seed 6 --step 0.01 --t-end 0.2 --csv -");
  EXPECT_NE(Lines(other_seed.out)[1], a[1]) << "another seed must give other starts";
}

TEST(DlmEnsemble, FailingMembersAreReportedAndTheOthersGoOn) {
  const std::string dir = TempDir();
  const Result r = Dlm(std::string(kMixedEnsemble) + " --members 12 --csv " + dir +
                       "/e.csv --summary " + dir + "/e.json");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> lines = Lines(ReadFile(dir + "/e.csv"));
  ASSERT_EQ(lines.size(), 13u);
  int ok = 0, failed = 0;
  bool ok_after_failed = false;
  for (size_t i = 1; i < lines.size(); ++i) {
    const std::string& row = lines[i];
    EXPECT_EQ(row.rfind(std::to_string(i - 1) + ",", 0), 0u) << row;
    if (row.find(",ok,") != std::string::npos) {
      ++ok;
      ok_after_failed = ok_after_failed || failed > 0;
      EXPECT_EQ(row.compare(row.find(",ok,") + 4, 3, "10,"), 0) << "ok reaches t_end: " << row;
      EXPECT_EQ(row.back(), ',') << row;
    } else {
      ++failed;
      EXPECT_NE(row.find(",failed,"), std::string::npos) << row;
      EXPECT_NE(row.find(",,,,"), std::string::npos) << "no final state when failed: " << row;
      // The growth monitor stops a blow-up before it overflows (unstable); a member whose
      // first steps already overflow ends with non-finite values.
      EXPECT_TRUE(row.find("\"unstable: ") != std::string::npos ||
                  row.find("\"non-finite: ") != std::string::npos)
          << "the reason: " << row;
    }
  }
  std::printf("%d ok, %d failed of 12\n", ok, failed);
  EXPECT_GT(ok, 0);
  EXPECT_GT(failed, 0);
  EXPECT_TRUE(ok_after_failed) << "members after a failed one must still run";
  const std::string json = ReadFile(dir + "/e.json");
  EXPECT_NE(json.find("\"ok\": " + std::to_string(ok) + ","), std::string::npos) << json;
  EXPECT_NE(json.find("\"failed\": " + std::to_string(failed) + ","), std::string::npos) << json;
  EXPECT_NE(r.err.find(std::to_string(failed) + " failed"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("ARKODE"), std::string::npos) << "SUNDIALS must not print: " << r.err;
}

TEST(DlmEnsemble, WritesThePlotBesideTheCsv) {
  const std::string dir = TempDir();
  const Result r =
      Dlm("ensemble --members 6 --seed 2 --step 0.01 --t-end 0.2 --csv " + dir + "/plot.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(Exists(dir + "/plot.png")) << r.err;
}

TEST(DlmEnsemble, BadInputsAreExplainedWithExitStatus2) {
  const std::string dir = TempDir();
  const std::string out = " --csv " + dir + "/bad.csv";
  const struct {
    const char* args;
    const char* says;
  } cases[] = {
      {"ensemble --seed 1 --step 0.01 --t-end 1", "--members"},
      {"ensemble --members 3 --step 0.01 --t-end 1", "--seed"},
      {"ensemble --members 3 --seed -1 --step 0.01 --t-end 1", "--seed '-1'"},
      {"ensemble --members 3 --seed 18446744073709551616 --step 0.01 --t-end 1", "2^64 - 1"},
      {"ensemble --members 0 --seed 1 --step 0.01 --t-end 1", "--members 0"},
      {"ensemble --members 2 --seed 1 --step 0.01 --t-end 1 --sigma-x -1", "--sigma-x"},
      {"ensemble --members 2 --seed 1 --step 0.01 --t-end 1 --threads 0", "--threads"},
      {"ensemble --members 2 --seed 1 --step 0.01", "--t-end"},
      {"ensemble --members 2 --seed 1 --step 0.03 --t-end 1", "whole multiple"},
      {"ensemble --members 2 --seed 1 --step 0.01 --t-end 1 --problem circle-flow --sigma-y 1",
       "--sigma-y"},
      {"ensemble --members 2 --seed 1 --step 0.01 --t-end 1 --method nope", "--method"},
      {"ensemble --members 2 --seed 1 --step 0.01 --t-end 1 --x0 1,2,3", "--x0"},
  };
  for (const auto& c : cases) {
    const Result r = Dlm(c.args + out);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_FALSE(Exists(dir + "/bad.csv")) << c.args << ": no result file after bad input";
  }
}

// mpirun as the tests run it: as root OpenMPI refuses to start without --allow-run-as-root,
// and --oversubscribe lets 2 (or 3) ranks start on a machine with fewer free slots. In the
// AddressSanitizer build, leak checking is off for the ranks only: OpenMPI 4.1 leaves blocks
// allocated in MPI_Init (many in plugins it has unloaded, so no suppression can name them);
// the same ensemble code runs leak-checked in the plain-run tests above.
std::string Mpirun(int ranks) {
#ifdef DLM_MPIEXEC
  return "ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0 " + std::string(DLM_MPIEXEC) +
         " -np " + std::to_string(ranks) + " --allow-run-as-root --oversubscribe ";
#else
  (void)ranks;
  return "";
#endif
}

TEST(DlmEnsembleMpi, MpirunGivesTheSameCsvAndSummaryByteForByte) {
  if (!MpiBuiltIn()) GTEST_SKIP() << "this build has no MPI (DLM_WITH_MPI=OFF)";
  const std::string dir = TempDir();
  const std::string args = std::string(kMixedEnsemble) + " --members 12";
  const Result plain = Dlm(args + " --csv " + dir + "/plain.csv --summary " + dir + "/plain.json");
  const Result mpi =
      RunDlm(Mpirun(2), args + " --csv " + dir + "/mpi.csv --summary " + dir + "/mpi.json");
  ASSERT_EQ(plain.status, 0) << plain.err;
  ASSERT_EQ(mpi.status, 0) << mpi.err;
  const std::string csv = ReadFile(dir + "/plain.csv");
  ASSERT_EQ(Lines(csv).size(), 13u);
  ASSERT_NE(csv.find(",failed,"), std::string::npos) << "the case must carry failed members";
  EXPECT_EQ(ReadFile(dir + "/mpi.csv"), csv);
  EXPECT_EQ(ReadFile(dir + "/mpi.json"), ReadFile(dir + "/plain.json"));
  // Only rank 0 reports.
  const std::string note = "dlm ensemble: 12 members";
  EXPECT_NE(mpi.err.find(note), std::string::npos) << mpi.err;
  EXPECT_EQ(mpi.err.find(note), mpi.err.rfind(note)) << mpi.err;

  // More ranks than members: a rank with no member still takes part in the gather.
  const Result small = Dlm("ensemble --members 2 --seed 3 --step 0.01 --t-end 0.2 --csv -");
  const Result wide = RunDlm(Mpirun(3),
                             "ensemble --members 2 --seed 3 --step 0.01 --t-end 0.2 "
                             "--csv -");
  ASSERT_EQ(wide.status, 0) << wide.err;
  EXPECT_EQ(wide.out, small.out);
}

}  // namespace
}  // namespace dlm

// SPDX-License-Identifier: BSD-3-Clause
// Tests of the progress line of the long dlm commands: its text and ETA, a line at the first
// update and then at most 10 redraws a second, an erased line at the end; and through the
// program on a pseudo-terminal (forkpty): `dlm run`, `dlm compare` and `dlm ensemble` show it, --quiet silences
// run, compare, bench and paper, and with standard error not a terminal nothing is written there.
#include <gtest/gtest.h>

#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "apps/cli/progress.h"
#include "support/dlm_program.h"

namespace {

using dlm::ProgressReporter;
using dlm::testing::TempDir;

TEST(ProgressReporter, FormatsFractionAndEta) {
  // 3.2 of 10 after 2 s: ETA = (10 − 3.2) / 3.2 · 2 = 4.25 s.
  EXPECT_EQ(ProgressReporter::Format("dlm run", "t", 3.2, 10, 2.0),
            "dlm run: 32% (t 3.2/10), ETA 4s");
  // 1 of 100 after 1 s: 99 s left; 1 of 10000 after 1 s: 9999 s = 2 h 46 min.
  EXPECT_EQ(ProgressReporter::Format("x", "rows", 1, 100, 1.0), "x: 1% (rows 1/100), ETA 1m39s");
  EXPECT_EQ(ProgressReporter::Format("x", "rows", 1, 10000, 1.0),
            "x: 0% (rows 1/1e+04), ETA 2h46m");
  EXPECT_EQ(ProgressReporter::Format("x", "rows", 0, 5, 3.0), "x: 0% (rows 0/5), ETA --");
  EXPECT_EQ(ProgressReporter::Format("x", "rows", 5, 5, 3.0), "x: 100% (rows 5/5), ETA 0s");
}

TEST(ProgressReporter, DrawsAtOnceThenAtMostTenTimesPerSecond) {
  double now = 0.0;
  std::ostringstream out;
  ProgressReporter p("job", "steps", 2000, &out, [&] { return now; });
  double first_draw = -1.0;
  long draws = 0;
  for (int i = 1; i <= 2000; ++i) {  // 2 s of updates, one every millisecond
    now = 0.001 * i;
    const size_t before = out.str().size();
    p.Update(i);
    if (out.str().size() != before) {
      ++draws;
      if (first_draw < 0) first_draw = now;
    }
  }
  std::printf("first draw at %.3f s, %ld draws in 2 s\n", first_draw, draws);
  EXPECT_DOUBLE_EQ(first_draw, 0.001) << "the first update draws";
  EXPECT_LE(draws, 2.0 / ProgressReporter::kInterval + 1);
  EXPECT_GE(draws, 2.0 / ProgressReporter::kInterval - 1);
  EXPECT_NE(out.str().find("\rjob: "), std::string::npos);
}

TEST(ProgressReporter, FinishErasesTheLineAndSilencesLaterUpdates) {
  double now = 0.0;
  std::ostringstream out;
  ProgressReporter p("job", "rows", 10, &out, [&] { return now; });
  now = 1.0;
  p.Update(5);
  const std::string line = out.str();
  ASSERT_FALSE(line.empty());
  p.Finish();
  const std::string erased = out.str().substr(line.size());
  EXPECT_EQ(erased, "\r" + std::string(line.size() - 1, ' ') + "\r");
  now = 5.0;
  p.Update(9);
  p.Print("a log line");
  EXPECT_EQ(out.str(), line + erased) << "nothing after Finish";
}

TEST(ProgressReporter, PrintPutsTheLogLineAboveTheProgressLine) {
  double now = 0.0;
  std::ostringstream out;
  ProgressReporter p("job", "rows", 10, &out, [&] { return now; });
  now = 1.0;
  p.Update(2);
  p.Print("row 2 done");
  const std::string text = out.str();
  const size_t log = text.find("row 2 done\n");
  ASSERT_NE(log, std::string::npos) << text;
  EXPECT_NE(text.find("\rjob: 20%", log), std::string::npos) << "redrawn below: " << text;
}

struct Output {
  int status;
  std::string text;
};

// Runs `dlm ARGS` with standard input, output and error on a new pseudo-terminal and returns
// everything it wrote there.
Output DlmOnTerminal(const std::vector<std::string>& args) {
  int master = -1;
  const pid_t pid = forkpty(&master, nullptr, nullptr, nullptr);
  if (pid < 0) return {-1, "forkpty failed"};
  if (pid == 0) {
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(DLM_EXECUTABLE));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(DLM_EXECUTABLE, argv.data());
    _exit(127);
  }
  std::string text;
  char buffer[4096];
  for (;;) {
    const ssize_t n = read(master, buffer, sizeof buffer);
    if (n > 0) {
      text.append(buffer, static_cast<size_t>(n));
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      break;  // EIO once the child has closed the terminal
    }
  }
  int raw = 0;
  waitpid(pid, &raw, 0);
  close(master);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, text};
}

// A progress line: "\r<label>: " (a carriage return that does not end a line) and an ETA.
bool HasProgress(const std::string& text, const std::string& label) {
  return text.find("\r" + label + ": ") != std::string::npos &&
         text.find("ETA") != std::string::npos;
}

// A carriage return not followed by a newline (the terminal writes "\r\n" for each "\n").
bool HasBareCarriageReturn(const std::string& text) {
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\r' && (i + 1 == text.size() || text[i + 1] != '\n')) return true;
  }
  return false;
}

// Runs `dlm ARGS` on a terminal and expects a clean exit with its progress line ("\r<label>: "
// and an ETA).
void ExpectProgressOnTerminal(const std::vector<std::string>& args, const std::string& label) {
  const Output r = DlmOnTerminal(args);
  EXPECT_EQ(r.status, 0) << r.text;
  EXPECT_TRUE(HasProgress(r.text, label)) << r.text;
}

// Runs `dlm ARGS --quiet` on a terminal and expects a clean exit without a progress line (no
// carriage return that does not end a line, no ETA); returns what it wrote there.
Output ExpectQuietOnTerminal(std::vector<std::string> args) {
  args.push_back("--quiet");
  const Output r = DlmOnTerminal(args);
  EXPECT_EQ(r.status, 0) << r.text;
  EXPECT_FALSE(HasBareCarriageReturn(r.text)) << r.text;
  EXPECT_EQ(r.text.find("ETA"), std::string::npos) << r.text;
  return r;
}

// 10⁴ steps with 100 outputs; the first output draws the line.
const std::vector<std::string> kLongRun = {"run",    "--problem", "pendulum",      "--step",
                                           "1e-4",   "--t-end",   "1",             "--output-every",
                                           "0.01"};

TEST(DlmProgress, RunShowsProgressOnATerminal) {
  const Output r = DlmOnTerminal(kLongRun);
  ASSERT_EQ(r.status, 0) << r.text;
  EXPECT_TRUE(HasProgress(r.text, "dlm run")) << r.text;
  EXPECT_NE(r.text.find("final x"), std::string::npos) << "the summary follows: " << r.text;
}

TEST(DlmProgress, QuietSilencesRunOnATerminal) {
  const Output r = ExpectQuietOnTerminal(kLongRun);
  EXPECT_NE(r.text.find("final x"), std::string::npos) << r.text;
}

TEST(DlmProgress, NothingOnStandardErrorWhenItIsNotATerminal) {
  std::string args;
  for (const std::string& a : kLongRun) args += " " + a;
  const dlm::testing::ProgramResult r = dlm::testing::Dlm(args);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("final x"), std::string::npos) << r.out;
}

TEST(DlmProgress, CompareShowsProgressOnATerminalAndQuietSilencesIt) {
  const std::string dir = TempDir();
  const std::vector<std::string> args = {"compare", "--problem", "pendulum", "--quick",
                                         "--no-plots", "--repeats", "1", "--out", dir};
  ExpectProgressOnTerminal(args, "dlm compare");
  ExpectQuietOnTerminal(args);
}

TEST(DlmProgress, EnsembleShowsProgressOnATerminalAndQuietSilencesIt) {
  const std::string dir = TempDir();
  const std::vector<std::string> args = {"ensemble", "--problem", "pendulum", "--members", "40",
                                         "--seed",   "3",         "--step",    "0.01",
                                         "--t-end",  "1",         "--no-plot", "--csv",
                                         dir + "/ensemble.csv"};
  ExpectProgressOnTerminal(args, "dlm ensemble");
  ExpectQuietOnTerminal(args);
}

TEST(DlmProgress, QuietSilencesBenchAndPaperOnATerminal) {
  const std::string dir = TempDir();
  const Output bench = DlmOnTerminal({"bench", "scaling", "--problem", "chain", "--sizes", "100",
                                      "--ida-sizes", "none", "--min-seconds", "0.02", "--csv",
                                      dir + "/scaling.csv", "--no-plot", "--quiet"});
  ASSERT_EQ(bench.status, 0) << bench.text;
  EXPECT_EQ(bench.text, "") << "bench writes its results to the CSV only";
  const Output paper = ExpectQuietOnTerminal({"paper", "--no-plots", "--out", dir + "/paper"});
  EXPECT_NE(paper.text.find("wrote"), std::string::npos) << paper.text;
}

}  // namespace

// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target: the command line of `dlm`. The input is split at newlines into argv; the
// whole program's CLI (run, paper, compare, bench scaling, bench soak) parses it, and a `dlm run`
// that is certain to be short is also executed, so that its own checks (--param, names,
// stepping, start values) are fuzzed too. Anything else is parsed only: no file is written and
// no long simulation starts. Expected failures are CLI::ParseError and dlm::Error; any other
// exception, a crash, a sanitizer report or a hang is a finding.
#include <cstddef>
#include <cstdint>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "apps/dlm/commands.h"
#include "dlm/error.h"
#include "drivers/commands.h"

namespace {

// The option's parsed value, or `fallback` when it was not given.
double Value(CLI::App* cmd, const char* name, double fallback) {
  CLI::Option* option = cmd->get_option(name);
  return option->count() == 0 ? fallback : option->as<double>();
}

// A run that is short whatever its problem and solver: a small problem, an end time ≤ 0.05,
// at most 50 fixed steps or moderate tolerances, no output file.
bool ShortRun(CLI::App* run) {
  for (const char* flag : {"--csv", "--stats-csv", "--list-problems"}) {
    if (run->get_option(flag)->count() > 0) return false;
  }
  const std::string problem = run->get_option("--problem")->as<std::string>();
  if (problem == "chain" || problem == "chain3d" || problem == "net") return false;
  const double t_end = Value(run, "--t-end", 0.0);
  const double step = Value(run, "--step", 0.0);
  const double rtol = Value(run, "--rtol", 0.0);
  const double atol = Value(run, "--atol", 0.0);
  if (!(t_end <= 0.05)) return false;
  if (step != 0.0 && !(step >= 1e-3)) return false;
  if (rtol != 0.0 && !(rtol >= 1e-8)) return false;
  if (atol != 0.0 && !(atol >= 1e-10)) return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<std::string> args;
  std::string current;
  for (size_t i = 0; i < size; ++i) {
    if (data[i] == '\n') {
      args.push_back(current);
      current.clear();
    } else {
      current += static_cast<char>(data[i]);
    }
  }
  if (!current.empty()) args.push_back(current);
  if (args.size() > 64) return 0;

  CLI::App app{"dlm (fuzzed)"};
  app.require_subcommand(1);
  // Each CommandFn owns the flags its options write to: all must live through the parse.
  const dlm::CommandFn run = dlm::AddRunCommand(app);
  const dlm::CommandFn paper = dlm::AddPaperCommand(app);
  const dlm::CommandFn compare = dlm::AddCompareCommand(app);
  const dlm::CommandFn bench = dlm::AddBenchCommand(app);
  const dlm::CommandFn soak = dlm::AddSoakCommand(*app.get_subcommand("bench"));
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 parses from the back
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError&) {
    return 0;
  }
  CLI::App* run_app = app.get_subcommand("run");
  if (!run_app->parsed() || !ShortRun(run_app)) return 0;
  std::streambuf* out = std::cout.rdbuf(nullptr);  // the run's summary is not of interest
  try {
    run();
  } catch (const dlm::Error&) {
  }
  std::cout.rdbuf(out);
  std::cout.clear();
  return 0;
}

// SPDX-License-Identifier: BSD-3-Clause
// The subcommands of the `dlm` program that comparisons/ contributes (paper, compare, bench,
// soak; the program's own run and ensemble are in apps/dlm/commands.h), and the convention all
// subcommands follow. Each registers its flags on a CLI11 app and returns the function that runs
// it; the function returns the process exit status (0 success, 1 a failed run, 2 bad input).
#ifndef DLM_COMPARISONS_DRIVERS_COMMANDS_H_
#define DLM_COMPARISONS_DRIVERS_COMMANDS_H_

#include <functional>

#include <CLI/CLI.hpp>

namespace dlm {

using CommandFn = std::function<int()>;

// dlm paper: the experiments (a)–(e) of ten Dam 1991 (paper_command.cc).
CommandFn AddPaperCommand(CLI::App& app);
// dlm compare: work-precision comparison with the baselines (compare_command.cc).
CommandFn AddCompareCommand(CLI::App& app);
// dlm bench scaling: cost against the number of constraints (bench_command.cc).
CommandFn AddBenchCommand(CLI::App& app);
// dlm bench soak: long runs, memory and violations sampled (soak_command.cc); `bench` is the
// app's bench subcommand.
CommandFn AddSoakCommand(CLI::App& bench);

// dlm bench rhs: one RHS of a small model against its hand-written floor (bench_rhs_command.cc);
// `bench` is the app's bench subcommand.
CommandFn AddBenchRhsCommand(CLI::App& bench);

// dlm bench experts: the IDA baselines against the experts' hand-written IDA programs
// (bench_experts_command.cc); `bench` is the app's bench subcommand.
CommandFn AddBenchExpertsCommand(CLI::App& bench);
// dlm bench cvpendulum: cvode-projection against SUNDIALS' cvPendulum_dns program at matched
// error (bench_cvpendulum_command.cc); `bench` is the app's bench subcommand.
CommandFn AddBenchCvPendulumCommand(CLI::App& bench);

// Exit statuses.
constexpr int kExitOk = 0;
constexpr int kExitRunFailed = 1;
constexpr int kExitBadInput = 2;

}  // namespace dlm

#endif  // DLM_COMPARISONS_DRIVERS_COMMANDS_H_

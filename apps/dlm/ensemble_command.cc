// SPDX-License-Identifier: BSD-3-Clause
// dlm ensemble: K simulations of one problem from perturbed starts (ensemble.h), on threads or,
// when mpirun started the process, split over the MPI ranks and gathered on rank 0; rank 0
// writes the CSV (ensemble_report.h), the JSON summary and the plot of plots/plot_ensemble.py.
// The output is the same byte for byte however the members are split.
#include <unistd.h>

#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include "apps/cli/csv_file.h"
#include "apps/cli/plot_scripts.h"
#include "apps/cli/progress.h"
#include "apps/dlm/commands.h"
#include "apps/dlm/ensemble.h"
#include "apps/dlm/ensemble_mpi.h"
#include "apps/dlm/ensemble_report.h"
#include "apps/dlm/simulation_flags.h"
#include "dlm/error.h"

namespace dlm {
namespace {

struct EnsembleFlags {
  SimulationFlags simulation;  // what every member runs (the flags of dlm run)
  long members = 0;            // --members K
  std::string seed;            // --seed S, read by ParseSeed
  double sigma_x = 0.01;       // --sigma-x
  double sigma_y = 0.01;       // --sigma-y
  std::optional<int> threads;  // --threads N (default: cores; 1 per rank under mpirun)
  std::string csv = "-";       // --csv FILE
  std::string summary;         // --summary FILE (JSON)
  bool no_plot = false;        // --no-plot
  bool quiet = false;          // --quiet: no progress line on a terminal
  std::string python = "/usr/bin/python3";
};

// True when mpirun (OpenMPI's, or any PMIx launcher) started this process, read from the
// environment it sets, so that MPI is initialised only then and a plain `dlm` never touches it.
bool StartedByMpirun() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMIX_RANK") != nullptr;
}

// The seed: an unsigned 64-bit integer in decimal; throws Error(kIllInput) naming --seed.
std::uint64_t ParseSeed(const std::string& text) {
  std::uint64_t seed = 0;
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, seed);
  if (text.empty() || error != std::errc() || stop != end) {
    throw Error(ReturnCode::kIllInput, "--seed '" + text + "': expected an unsigned integer " +
                                           "from 0 to 18446744073709551615 (2^64 - 1)");
  }
  return seed;
}

// The percentiles of the summary.
const std::vector<double> kPercentiles = {0, 5, 50, 95, 100};

// Rank 0's part once every result is in: the files, a line on stderr, the exit status.
int Report(const EnsembleFlags& flags, const Ensemble& ensemble,
           const std::vector<MemberResult>& results, CsvFile* csv, CsvFile* summary_file) {
  // A request that cannot run at all (e.g. --t-end not a multiple of --step) fails every member
  // the same way before it starts: that is bad input, not an ensemble of failures.
  bool all_ill = !results.empty();
  for (const MemberResult& r : results) all_ill = all_ill && r.status == ReturnCode::kIllInput;
  if (all_ill) throw Error(ReturnCode::kIllInput, results.front().message);

  const int nx = ensemble.nx(), ny = ensemble.ny();
  csv->WriteHeader(EnsembleColumns(nx, ny));
  for (const MemberResult& r : results) csv->WriteLine(EnsembleCsvRow(r, nx, ny));
  const EnsembleSummary summary = SummariseEnsemble(results, nx, ny, kPercentiles);
  csv->Commit();
  if (summary_file != nullptr) {
    summary_file->WriteLine(EnsembleSummaryJson(summary, ensemble.options()));
    summary_file->Commit();
  }
  std::cerr << "dlm ensemble: " << results.size() << " members, " << summary.ok << " ok, "
            << summary.failed << " failed" << (summary.failed > 0 ? " (their rows say why)" : "")
            << "\n";
  if (flags.csv != "-" && !flags.no_plot) {
    const std::string command = "'" + flags.python + "' '" + PlotScriptDir() + "/plot_ensemble.py' '" +
                                flags.csv + "' '" + PngBeside(flags.csv) + "'";
    if (std::system(command.c_str()) != 0) {
      std::cerr << "dlm ensemble: the plot script failed (" << command
                << "); the CSV is complete. Is python3-matplotlib installed?\n";
      return kExitRunFailed;
    }
  }
  return summary.ok > 0 ? kExitOk : kExitRunFailed;
}

int RunEnsemble(const EnsembleFlags& flags, const CLI::App& cmd) {
  EnsembleOptions options;
  options.request = BuildSimulationRequest(flags.simulation, cmd);
  options.members = flags.members;
  options.seed = ParseSeed(flags.seed);
  options.sigma_x = flags.sigma_x;
  options.sigma_y = flags.sigma_y;
  const Ensemble ensemble(options);
  if (ensemble.ny() == 0 && cmd.count("--sigma-y") > 0) {
    throw Error(ReturnCode::kIllInput,
                "--sigma-y: problem '" + options.request.problem +
                    "' is a first-order system without velocities; perturb its state with "
                    "--sigma-x only");
  }
  if (flags.threads && *flags.threads < 1) {
    throw Error(ReturnCode::kIllInput, "--threads " + std::to_string(*flags.threads) +
                                           ": the number of threads must be at least 1");
  }

  std::optional<MpiJob> job;
  if (StartedByMpirun()) job.emplace();  // throws when MPI is not built in
  const int rank = job ? job->rank() : 0;
  const int size = job ? job->size() : 1;
  const int threads = flags.threads ? *flags.threads
                      : job         ? 1
                            : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));

  // Rank 0 opens its result files before any member runs, so that a bad path stops every rank.
  std::unique_ptr<CsvFile> csv, summary;
  std::string open_error;
  if (rank == 0) {
    const char* flag = "--csv";
    try {
      csv = std::make_unique<CsvFile>(flags.csv);
      flag = "--summary";
      if (!flags.summary.empty()) summary = std::make_unique<CsvFile>(flags.summary);
    } catch (const Error& e) {
      open_error = std::string(flag) + ": " + e.what();
    }
  }
  const bool opened = job ? job->BroadcastFromRoot(open_error.empty()) : open_error.empty();
  if (!opened) {
    if (rank == 0) throw Error(ReturnCode::kIllInput, open_error);
    return kExitBadInput;
  }

  const auto [first, last] = MembersOfRank(options.members, rank, size);
  // Progress of rank 0's own members (the others' ranks are silent).
  ProgressReporter progress("dlm ensemble", "members", static_cast<double>(last - first),
                            flags.quiet || rank != 0 ||
                                (flags.csv == "-" && isatty(STDOUT_FILENO)));
  std::vector<MemberResult> results =
      ensemble.RunMembers(first, last, threads, [&progress] { progress.Advance(); });
  progress.Finish();
  if (job) {
    results = job->GatherToRoot(results, ensemble.nx(), ensemble.ny());
    job.reset();  // MPI_Finalize before the plot script is started
  }
  if (rank != 0) return kExitOk;
  return Report(flags, ensemble, results, csv.get(), summary.get());
}

}  // namespace

CommandFn AddEnsembleCommand(CLI::App& app) {
  auto flags = std::make_shared<EnsembleFlags>();
  CLI::App* cmd = app.add_subcommand(
      "ensemble",
      "Run K simulations of one problem from starts perturbed by Gaussian noise, on threads or "
      "under mpirun across processes and machines; one CSV row per member, a JSON summary and "
      "a plot");
  cmd->footer(
      "Member k starts at the problem's start (or --x0/--y0) plus noise of standard deviation "
      "--sigma-x, --sigma-y that depends only on (--seed, k), so the CSV is the same byte for "
      "byte with any --threads and under `mpirun -np R dlm ensemble ...`. A member that fails "
      "gets status 'failed' and the reason in its row; the others go on. Exit status 0 when at "
      "least one member succeeded, 1 when all failed, 2 for bad input.");
  AddSimulationFlags(cmd, &flags->simulation);
  cmd->add_option("--members", flags->members, "Number of members K (>= 1)")->required();
  cmd->add_option("--seed", flags->seed, "Seed S of the noise (an unsigned 64-bit integer)")
      ->required();
  cmd->add_option("--sigma-x", flags->sigma_x,
                  "Standard deviation of the noise on every start position (>= 0)")
      ->capture_default_str();
  cmd->add_option("--sigma-y", flags->sigma_y,
                  "Standard deviation of the noise on every start velocity (>= 0; mechanical "
                  "problems only)")
      ->capture_default_str();
  cmd->add_option("--threads", flags->threads,
                  "Threads per process (default: the number of cores; under mpirun 1 per rank)");
  cmd->add_option("--csv", flags->csv,
                  "Result CSV FILE ('-' for standard output); the plot "
                  "goes beside it as FILE with .png")
      ->capture_default_str();
  cmd->add_option("--summary", flags->summary,
                  "Write the JSON summary (percentiles of the violations and of the final-state "
                  "spread, counts of ok and failed members) to FILE");
  cmd->add_flag("--no-plot", flags->no_plot, "Do not draw the PNG");
  cmd->add_flag("--quiet", flags->quiet, "No progress line on a terminal");
  cmd->add_option("--python", flags->python, "Python with matplotlib, for the plot")
      ->capture_default_str();
  return [flags, cmd] { return RunEnsemble(*flags, *cmd); };
}

}  // namespace dlm

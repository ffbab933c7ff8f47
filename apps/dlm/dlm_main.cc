// SPDX-License-Identifier: BSD-3-Clause
// The dlm program: one entry point for everything a user runs (`dlm run`, `dlm paper`, …).
#include <iostream>

#include "apps/dlm/commands.h"
#include "dlm/error.h"
#include "dlm/internal/sundials_build_info.h"
#include "dlm/version.h"
#include "drivers/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"dlm: constrained dynamics with discrete Lagrange multipliers on SUNDIALS "
               "explicit integrators"};
  app.set_version_flag("--version", std::string("dlm ") + DLM_VERSION_STRING + "\n" +
                                         dlm::DescribeSundialsBuild(dlm::GetSundialsBuildInfo()));
  app.require_subcommand(1);
  const dlm::CommandFn run = dlm::AddRunCommand(app);
  const dlm::CommandFn paper = dlm::AddPaperCommand(app);
  const dlm::CommandFn compare = dlm::AddCompareCommand(app);
  const dlm::CommandFn bench = dlm::AddBenchCommand(app);
  const dlm::CommandFn ensemble = dlm::AddEnsembleCommand(app);
  CLI::App* bench_app = app.get_subcommand("bench");
  const dlm::CommandFn soak = dlm::AddSoakCommand(*bench_app);
  const dlm::CommandFn bench_rhs = dlm::AddBenchRhsCommand(*bench_app);
  const dlm::CommandFn bench_experts = dlm::AddBenchExpertsCommand(*bench_app);
  const dlm::CommandFn bench_cvpendulum = dlm::AddBenchCvPendulumCommand(*bench_app);
  // An unknown command: name it and list the valid ones (CLI11 would only say one is needed).
  auto is_command = [&](const std::string& name) {
    for (const CLI::App* sub : app.get_subcommands({})) {
      if (sub->get_name() == name) return true;
    }
    return false;
  };
  if (argc > 1 && argv[1][0] != '-' && !is_command(argv[1])) {
    std::cerr << "dlm: unknown command '" << argv[1] << "'; valid commands:";
    for (const CLI::App* sub : app.get_subcommands({})) std::cerr << ' ' << sub->get_name();
    std::cerr << " (dlm --help)\n";
    return dlm::kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int status = app.exit(e);
    return status == 0 ? dlm::kExitOk : dlm::kExitBadInput;
  }
  try {
    if (app.got_subcommand("run")) return run();
    if (app.got_subcommand("paper")) return paper();
    if (app.got_subcommand("compare")) return compare();
    if (bench_app->got_subcommand("soak")) return soak();
    if (bench_app->got_subcommand("rhs")) return bench_rhs();
    if (bench_app->got_subcommand("experts")) return bench_experts();
    if (bench_app->got_subcommand("cvpendulum")) return bench_cvpendulum();
    if (app.got_subcommand("bench")) return bench();
    if (app.got_subcommand("ensemble")) return ensemble();
  } catch (const dlm::Error& e) {
    std::cerr << "dlm: error: " << e.what() << "\n";
    return e.code() == dlm::ReturnCode::kIllInput ? dlm::kExitBadInput : dlm::kExitRunFailed;
  } catch (const std::exception& e) {
    std::cerr << "dlm: error: " << e.what() << "\n";
    return dlm::kExitRunFailed;
  }
  return dlm::kExitBadInput;
}

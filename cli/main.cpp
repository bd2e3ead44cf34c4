// sievebench: DEM batch-screening runs, sweeps, fits and rankings. See README.md.
#include <exception>
#include <iostream>
#include <map>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/command.h"
#include "fitting/model_registry.h"
#include "sievebench/version.h"

int main(int argc, char** argv) {
  using namespace sievebench::cli;
  sievebench::fitting::silence_logging(argc > 0 ? argv[0] : "sievebench");  // glog (inside Ceres) stays quiet
  CLI::App app{"sievebench: which simple process model predicts my batch screen, and how well?"};
  app.set_version_flag("--version", std::string("sievebench ") + sievebench::kVersion + " (" +
                                        sievebench::kGitHash + ")");
  app.require_subcommand(1);
  std::map<CLI::App*, Action> actions;
  for (const Command& command : commands()) {
    CLI::App* sub = app.add_subcommand(std::string(command.name), std::string(command.summary));
    actions[sub] = command.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    // --help and --version are successful exits; everything else CLI11 rejects is a usage error.
    return rc == 0 ? kExitOk : kExitUsage;
  }
  for (CLI::App* sub : app.get_subcommands()) {
    try {
      return actions.at(sub)();
    } catch (const std::exception& e) {
      std::cerr << "sievebench " << sub->get_name() << ": error: " << e.what() << "\n";
      return kExitFailure;
    }
  }
  return kExitUsage;
}

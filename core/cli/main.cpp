// The `counterpoise` command line. Exit codes: 0 success, 2 bad input, 1 a run that failed.
#include <iostream>

#include "core/framework/build_info.h"
#include "core/cli/commands.h"
#include "core/framework/errors.h"
#include "core/framework/plugin_loader.h"
#include "core/framework/plugin_registration.h"

namespace counterpoise::cli {
namespace {

std::string JoinCommandLine(int argc, char** argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    if (i) line += ' ';
    line += argv[i];
  }
  return line;
}

int Main(int argc, char** argv) {
  CLI::App app{"Counterpoise: whole-body humanoid balance with objects loaded into and out of the "
               "robot's hands"};
  app.set_version_flag("--version", std::string("counterpoise ") + build_info::kVersion + " (" +
                                        build_info::kGitCommit + ")");
  app.require_subcommand(1);
  std::vector<Command> commands;
  AddExperimentCommands(app, JoinCommandLine(argc, argv), &commands);
  AddEstimatorCommands(app, &commands);
  AddModelCommands(app, &commands);
  AddPlotCommands(app, &commands);
  AddSweepCommands(app, &commands);
  AddViewCommands(app, &commands);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitBadInput;
  }

  try {
    LoadBuiltinComponents();
    if (!detail::BuiltinRegistrationErrors().empty()) {
      throw std::logic_error("internal error: " + detail::BuiltinRegistrationErrors().front());
    }
    LoadPluginsFromEnvironment();
    for (const Command& command : commands) {
      if (command.app->parsed()) return command.run();
    }
  } catch (const InputError& e) {
    std::cerr << "counterpoise: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "counterpoise: " << e.what() << "\n";
    return kExitRunFailed;
  }
  return 0;
}

}  // namespace
}  // namespace counterpoise::cli

int main(int argc, char** argv) { return counterpoise::cli::Main(argc, argv); }

// The `counterpoise` command line. Exit codes: 0 success, 2 bad input, 1 a run that failed.
#include <CLI/CLI.hpp>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "core/build_info.h"
#include "core/experiment.h"
#include "core/plugin_loader.h"
#include "core/plugin_registration.h"
#include "core/registry.h"
#include "core/runner.h"

namespace counterpoise {
namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitRunFailed = 1;

std::string JoinCommandLine(int argc, char** argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    if (i) line += ' ';
    line += argv[i];
  }
  return line;
}

std::filesystem::path DefaultOutDir(const std::string& config_file) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  std::ostringstream name;
  name << std::filesystem::path(config_file).stem().string() << "-"
       << std::put_time(&tm, "%Y%m%d-%H%M%S");
  return std::filesystem::path("results") / name.str();
}

std::string EscapeCell(std::string text) {
  for (std::size_t i = 0; (i = text.find('|', i)) != std::string::npos; i += 2) text.replace(i, 1, "\\|");
  return text;
}

// The key reference of docs/config.md is this output; a test keeps the two equal.
template <class Interface>
void PrintComponentsMarkdown(std::ostream& out) {
  const auto& registry = GetRegistry<Interface>();
  for (const auto& name : registry.Names()) {
    const auto& entry = *registry.Find(name);
    if (entry.origin != "built-in") continue;
    out << "### " << ComponentTraits<Interface>::kKind << " `" << entry.name << "`\n\n"
        << entry.description << ".\n\n";
    const auto keys = entry.list_keys();
    if (keys.empty()) {
      out << "No keys.\n\n";
      continue;
    }
    out << "| key (under `" << ComponentTraits<Interface>::kKind << "." << entry.name
        << "`) | type | default | allowed | meaning |\n|---|---|---|---|---|\n";
    for (const auto& key : keys) {
      out << "| `" << key.key << "` | " << key.type << " | `" << EscapeCell(key.default_text) << "` | "
          << EscapeCell(key.constraints) << " | " << EscapeCell(key.doc) << " |\n";
    }
    out << "\n";
  }
}

template <class Interface>
void PrintComponents(std::ostream& out) {
  const auto& registry = GetRegistry<Interface>();
  out << ComponentTraits<Interface>::kKind << "s:\n";
  for (const auto& name : registry.Names()) {
    const auto& entry = *registry.Find(name);
    out << "  " << entry.name << " - " << entry.description;
    if (entry.origin != "built-in") out << " [" << entry.origin << "]";
    out << "\n";
    const auto keys = entry.list_keys();
    if (keys.empty()) out << "      (no keys)\n";
    for (const auto& key : keys) {
      out << "      " << ComponentTraits<Interface>::kKind << "." << entry.name << "." << key.key
          << " (" << key.type << ") = " << key.default_text;
      if (!key.constraints.empty()) out << "  [" << key.constraints << "]";
      if (!key.doc.empty()) out << "  " << key.doc;
      out << "\n";
    }
  }
}

int Main(int argc, char** argv) {
  CLI::App app{"Counterpoise: whole-body humanoid balance with objects loaded into and out of the "
               "robot's hands"};
  app.set_version_flag("--version", std::string("counterpoise ") + build_info::kVersion + " (" +
                                        build_info::kGitCommit + ")");
  app.require_subcommand(1);

  std::string config_file, out_dir;
  std::vector<std::string> overrides;
  bool force = false;

  CLI::App* run = app.add_subcommand("run", "run an experiment and write its result folder");
  run->add_option("config", config_file, "experiment YAML file")->required();
  run->add_option("--set", overrides, "override a key: --set estimator.type=static_wrench")
      ->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  run->add_option("--out", out_dir, "result folder (default: results/<config>-<time>)");
  run->add_flag("--force", force, "replace a non-empty result folder");

  CLI::App* validate = app.add_subcommand("validate", "check an experiment file without running it");
  validate->add_option("config", config_file, "experiment YAML file")->required();
  validate->add_option("--set", overrides, "override a key")->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);

  CLI::App* plugins = app.add_subcommand("plugins", "list every registered plant, estimator and controller");
  bool markdown = false;
  plugins->add_flag("--markdown", markdown, "print the built-ins' keys as the tables of docs/config.md");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitBadInput;
  }

  try {
    if (!detail::BuiltinRegistrationErrors().empty()) {
      throw std::logic_error("internal error: " + detail::BuiltinRegistrationErrors().front());
    }
    LoadPluginsFromEnvironment();

    if (*plugins && markdown) {
      PrintComponentsMarkdown<Plant>(std::cout);
      PrintComponentsMarkdown<PayloadEstimator>(std::cout);
      PrintComponentsMarkdown<BalanceController>(std::cout);
      return 0;
    }
    if (*plugins) {
      PrintComponents<Plant>(std::cout);
      PrintComponents<PayloadEstimator>(std::cout);
      PrintComponents<BalanceController>(std::cout);
      return 0;
    }
    if (*validate) {
      const ExperimentConfig config = LoadExperiment(config_file, overrides);
      BuildComponents(config);
      std::cout << config_file << ": valid (plant " << config.plant.type << ", estimator "
                << config.estimator.type << ", controller " << config.controller.type << ")\n";
      return 0;
    }
    if (*run) {
      const ExperimentConfig config = LoadExperiment(config_file, overrides);
      RunOptions options;
      options.out_dir = out_dir.empty() ? DefaultOutDir(config_file) : std::filesystem::path(out_dir);
      options.force = force;
      options.command_line = JoinCommandLine(argc, argv);
      options.progress = true;
      std::cerr << "counterpoise: running " << config_file << " into " << options.out_dir.string() << "\n";
      const RunSummary summary = RunExperiment(config, options);
      if (summary.status != "complete") {
        std::cerr << "counterpoise: run failed: " << summary.message << "\n";
      } else {
        std::cerr << "counterpoise: " << ToString(summary.outcome)
                  << (summary.message.empty() ? "" : ": " + summary.message) << "\n";
      }
      std::cout << summary.dir.string() << "\n";
      return summary.exit_code();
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
}  // namespace counterpoise

int main(int argc, char** argv) { return counterpoise::Main(argc, argv); }

// `counterpoise run | validate | plugins`.
#include <chrono>
#include <ctime>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "core/cli/commands.h"
#include "core/framework/errors.h"
#include "core/experiment/experiment.h"
#include "core/framework/registry.h"
#include "core/experiment/runner.h"

namespace counterpoise::cli {
namespace {

std::filesystem::path DefaultOutDir(const std::string& config_file) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  std::ostringstream name;
  name << std::filesystem::path(config_file).stem().string() << "-"
       << std::put_time(&tm, "%Y%m%d-%H%M%S");
  return std::filesystem::path("results") / name.str();
}

// --force empties the folder, so it is honoured only for what `run` wrote before (it always writes
// manifest.json first): a mistyped --out must never wipe a folder of other files.
void CheckForcedOutDir(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;  // absent, or a file: the result folder refuses that itself
  const bool empty = fs::is_empty(dir, ec);
  if (ec) throw InputError(dir.string() + ": cannot be read: " + ec.message());
  if (empty) return;
  const bool is_result_folder = fs::is_regular_file(dir / "manifest.json", ec);
  if (ec && ec != std::errc::no_such_file_or_directory) {
    throw InputError(dir.string() + ": cannot be read: " + ec.message());
  }
  if (!is_result_folder) {
    throw InputError(dir.string() + ": --force replaces only a result folder of `counterpoise run` (one with "
                     "manifest.json), and this folder has none; choose another --out");
  }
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

}  // namespace

void AddExperimentCommands(CLI::App& app, const std::string& command_line, std::vector<Command>* commands) {
  struct Options {
    std::string config_file, out_dir;
    std::vector<std::string> overrides;
    bool force = false;
    bool markdown = false;
  };
  auto o = std::make_shared<Options>();

  CLI::App* run = app.add_subcommand("run", "run an experiment and write its result folder");
  run->add_option("config", o->config_file, "experiment YAML file")->required();
  run->add_option("--set", o->overrides, "override a key: --set estimator.type=static_wrench")
      ->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  run->add_option("--out", o->out_dir, "result folder (default: results/<config>-<time>)");
  run->add_flag("--force", o->force, "replace a non-empty result folder");
  commands->push_back({run, [o, command_line] {
    const ExperimentConfig config = LoadExperiment(o->config_file, o->overrides);
    RunOptions options;
    options.out_dir = o->out_dir.empty() ? DefaultOutDir(o->config_file) : std::filesystem::path(o->out_dir);
    options.force = o->force;
    if (options.force) CheckForcedOutDir(options.out_dir);
    options.command_line = command_line;
    options.progress = true;
    std::cerr << "counterpoise: running " << o->config_file << " into " << options.out_dir.string() << "\n";
    const RunSummary summary = RunExperiment(config, options);
    if (summary.status != "complete") {
      std::cerr << "counterpoise: run failed: " << summary.message << "\n";
    } else {
      std::cerr << "counterpoise: " << ToString(summary.outcome)
                << (summary.message.empty() ? "" : ": " + summary.message) << "\n";
    }
    std::cout << summary.dir.string() << "\n";
    return summary.exit_code();
  }});

  CLI::App* validate = app.add_subcommand("validate", "check an experiment file without running it");
  validate->add_option("config", o->config_file, "experiment YAML file")->required();
  validate->add_option("--set", o->overrides, "override a key")
      ->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  commands->push_back({validate, [o] {
    const ExperimentConfig config = LoadExperiment(o->config_file, o->overrides);
    BuildComponents(config);
    std::cout << o->config_file << ": valid (plant " << config.plant.type << ", estimator "
              << config.estimator.type << ", controller " << config.controller.type << ")\n";
    return 0;
  }});

  CLI::App* plugins = app.add_subcommand("plugins", "list every registered plant, estimator and controller");
  plugins->add_flag("--markdown", o->markdown, "print the built-ins' keys as the tables of docs/config.md");
  commands->push_back({plugins, [o] {
    if (o->markdown) {
      PrintComponentsMarkdown<Plant>(std::cout);
      PrintComponentsMarkdown<PayloadEstimator>(std::cout);
      PrintComponentsMarkdown<BalanceController>(std::cout);
    } else {
      PrintComponents<Plant>(std::cout);
      PrintComponents<PayloadEstimator>(std::cout);
      PrintComponents<BalanceController>(std::cout);
    }
    return 0;
  }});
}

}  // namespace counterpoise::cli

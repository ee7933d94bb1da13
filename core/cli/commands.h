// The subcommands of `counterpoise`, each family in its own file. A family adds its subcommands
// to the app before parsing and says what to run when one of them is chosen.
#pragma once

#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace counterpoise::cli {

inline constexpr int kExitBadInput = 2;
inline constexpr int kExitRunFailed = 1;

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;  ///< exit code; InputError thrown from it exits 2
};

/// run, validate, plugins.
void AddExperimentCommands(CLI::App& app, const std::string& command_line, std::vector<Command>* commands);
/// estimate, evaluate-estimators.
void AddEstimatorCommands(CLI::App& app, std::vector<Command>* commands);
/// model.
void AddModelCommands(CLI::App& app, std::vector<Command>* commands);
/// plot.
void AddPlotCommands(CLI::App& app, std::vector<Command>* commands);

inline constexpr double kDefaultPlotDpi = 100.0;

/// `counterpoise plot --sweep DIR` (also `sweep --plot`): checks that DIR is a sweep folder with a
/// summary.csv of at least one run, draws its figures with scripts/plot_sweep.py into DIR and prints
/// the paths written. Throws InputError for a folder that cannot be plotted, RunError when the
/// script cannot run or fails.
int PlotSweep(const std::filesystem::path& dir, double dpi);
/// view.
void AddViewCommands(CLI::App& app, std::vector<Command>* commands);
/// sweep (and sweep-run, the process of one run of a sweep).
void AddSweepCommands(CLI::App& app, std::vector<Command>* commands);

}  // namespace counterpoise::cli

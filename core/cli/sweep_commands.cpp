// `counterpoise sweep`: many runs of one experiment, in parallel processes, resumable, sharded
// over clusters (docs/sweeps.md). `counterpoise sweep-run` (hidden) is one run of a sweep: the
// process each run executes in, its resolved config on stdin.
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <iterator>
#include <sstream>

#include "core/cli/commands.h"
#include "core/framework/errors.h"
#include "core/experiment/experiment.h"
#include "core/experiment/runner.h"
#include "core/sweep/sweep.h"
#include "core/sweep/sweep_runner.h"

namespace counterpoise::cli {
namespace {

namespace fs = std::filesystem;

std::string SelfExecutable() {
  char buffer[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buffer, sizeof(buffer) - 1);
  if (n <= 0) throw RunError(std::string("cannot find the counterpoise executable: ") + std::strerror(errno));
  return std::string(buffer, static_cast<std::size_t>(n));
}

struct SweepCliOptions {
  std::string sweep_file, out_dir, shard, merge_dir;
  std::vector<std::string> overrides, only;
  int jobs = 0;
  double time_limit = -1;
  bool resume = false, list = false, plot = false;
};

int ReportMerge(const fs::path& dir, const SweepCounts& counts) {
  std::cerr << "sweep: " << dir.string() << ": " << counts.total << " runs: " << counts.complete << " complete, "
            << counts.failed << " failed, " << counts.running << " running or interrupted, " << counts.missing
            << " not run; summary " << (dir / "summary.csv").string() << "\n";
  return counts.complete == counts.total ? 0 : kExitRunFailed;
}

// `--plot` after a sweep or a merge: when some runs failed, the plot's refusal (e.g. no complete
// run to draw) is reported but does not replace the sweep's own exit code.
int PlotAfter(const fs::path& dir, int code) {
  try {
    PlotSweep(dir, kDefaultPlotDpi);
  } catch (const InputError& e) {
    if (code == 0) throw;
    std::cerr << "sweep: not plotted: " << e.what() << "\n";
  }
  return code;
}

int RunSweepCommand(const SweepCliOptions& o) {
  if (!o.merge_dir.empty()) {
    if (!o.sweep_file.empty() || o.resume || !o.shard.empty() || !o.out_dir.empty() || !o.only.empty()) {
      throw InputError("--merge DIR: expected no sweep file, --out, --resume, --shard or --only with it");
    }
    const fs::path dir(o.merge_dir);
    int code = ReportMerge(dir, RebuildSummary(dir));
    if (o.plot) code = PlotAfter(dir, code);
    std::cout << dir.string() << "\n";
    return code;
  }
  if (o.sweep_file.empty()) throw InputError("sweep: expected a sweep file (or --merge DIR)");
  // Before the sweep file, and with --list too: a bad slice is refused whatever else is asked.
  Shard shard;
  if (!o.shard.empty()) {
    shard = ParseShard(o.shard);
  } else if (const auto slurm = ShardFromSlurmEnvironment()) {
    shard = *slurm;
  }
  const Sweep sweep = LoadSweep(o.sweep_file, o.overrides);
  if (o.list) {
    std::cout << "run_id";
    for (const auto& c : sweep.columns) std::cout << '\t' << c;
    std::cout << '\n';
    std::size_t listed = 0;
    for (const auto& run : sweep.runs) {
      if (!shard.Contains(run.index)) continue;
      ++listed;
      std::cout << run.id;
      for (const auto& label : run.labels) std::cout << '\t' << label;
      std::cout << '\n';
    }
    std::cerr << "sweep: " << o.sweep_file << ": " << sweep.runs.size() << " runs, all valid";
    if (shard.count > 1) std::cerr << "; slice " << shard.index << "/" << shard.count << ": " << listed << " listed";
    std::cerr << "\n";
    return 0;
  }

  SweepOptions options;
  options.out_dir = o.out_dir.empty() ? fs::path("results") / fs::path(o.sweep_file).stem() : fs::path(o.out_dir);
  options.jobs = o.jobs > 0 ? o.jobs : DefaultJobs();
  options.resume = o.resume;
  options.shard = shard;
  if (o.time_limit >= 0) options.time_limit_s = o.time_limit;
  options.only = o.only;
  options.executable = SelfExecutable();
  // What a run's manifest records: how to run it again (the run id is added per run). Neither
  // --jobs nor --out is part of it, so the same sweep gives the same run folders however it ran.
  options.command_line = "counterpoise sweep " + o.sweep_file;
  for (const auto& text : o.overrides) options.command_line += " --set " + text;

  std::cerr << "sweep: " << o.sweep_file << ": " << sweep.runs.size() << " runs";
  if (options.shard.count > 1) std::cerr << ", slice " << options.shard.index << "/" << options.shard.count;
  std::cerr << ", " << options.jobs << " at a time, into " << options.out_dir.string() << "\n";
  const SweepOutcome outcome = RunSweep(sweep, options);
  std::cerr << "sweep: " << outcome.selected << " runs in this slice: " << outcome.complete + outcome.skipped
            << " complete";
  if (outcome.skipped) std::cerr << " (" << outcome.skipped << " were already)";
  std::cerr << ", " << outcome.failed << " failed";
  if (outcome.stop_signal) std::cerr << ", stopped by signal " << outcome.stop_signal;
  std::cerr << "; summary " << (options.out_dir / "summary.csv").string() << "\n";
  int code = outcome.exit_code();
  if (o.plot && outcome.stop_signal == 0) code = PlotAfter(options.out_dir, code);
  std::cout << options.out_dir.string() << "\n";
  return code;
}

struct WorkerOptions {
  std::string out_dir, config_file, command_line;
};

// One run of a sweep. Its config is the resolved config the sweep computed (paths absolute), so
// the run reads back exactly the config its id was computed from.
int RunOneRunOfASweep(const WorkerOptions& o) {
  std::string text((std::istreambuf_iterator<char>(std::cin)), std::istreambuf_iterator<char>());
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(std::string("sweep-run: the config on stdin is not valid YAML: ") + e.what());
  }
  ExperimentConfig config = ReadExperiment(root, ConfigSource("<sweep run config>"));
  config.source_file = o.config_file;
  RunOptions options;
  options.out_dir = o.out_dir;
  options.command_line = o.command_line;
  options.progress = false;
  const RunSummary summary = RunExperiment(config, options);
  if (summary.status != "complete") {
    std::cerr << "counterpoise: run failed: " << summary.message << "\n";
  } else {
    std::cerr << "counterpoise: " << ToString(summary.outcome) << (summary.message.empty() ? "" : ": " + summary.message)
              << "\n";
  }
  return summary.exit_code();
}

}  // namespace

void AddSweepCommands(CLI::App& app, std::vector<Command>* commands) {
  auto o = std::make_shared<SweepCliOptions>();
  CLI::App* command = app.add_subcommand(
      "sweep", "run a sweep of experiments (grid, zip, seeds) in parallel processes into one folder");
  command->add_option("sweep_file", o->sweep_file, "sweep YAML file (docs/sweeps.md)");
  command->add_option("--jobs,-j", o->jobs, "runs at a time (default: the CPUs this process may use)")
      ->check(CLI::Range(1, 4096));
  command->add_option("--out", o->out_dir, "sweep folder (default: results/<sweep file name>)");
  command->add_flag("--resume", o->resume, "keep complete runs, rerun the others (interrupted, failed, not run)");
  command->add_option("--shard", o->shard,
                    "run only slice I of N (default inside a Slurm job array: from SLURM_ARRAY_TASK_*)");
  command->add_option("--merge", o->merge_dir, "rebuild DIR/summary.csv from its run folders (after sharded sweeps)");
  command->add_option("--set", o->overrides, "override a key of every run: --set duration=2")
      ->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  command->add_option("--time-limit", o->time_limit, "wall-clock limit per run [s] (overrides the sweep's time_limit; 0: none)")
      ->check(CLI::Range(0.0, 1e7));
  command->add_option("--only", o->only, "run only these run ids")->delimiter(',');
  command->add_flag("--list", o->list,
                    "check the sweep and list its runs (id and swept values; with --shard, the slice's) without running");
  command->add_flag("--plot", o->plot, "then draw the summary figures into the sweep folder (as `counterpoise plot --sweep DIR`)");
  commands->push_back({command, [o] { return RunSweepCommand(*o); }});

  auto w = std::make_shared<WorkerOptions>();
  CLI::App* worker = app.add_subcommand("sweep-run", "one run of a sweep (started by `counterpoise sweep`)");
  worker->group("");  // internal: not listed in --help
  worker->add_option("--out", w->out_dir, "result folder")->required();
  worker->add_option("--config-file", w->config_file, "the experiment file the sweep is based on")->required();
  worker->add_option("--command-line", w->command_line, "recorded in the manifest")->required();
  commands->push_back({worker, [w] { return RunOneRunOfASweep(*w); }});
}

}  // namespace counterpoise::cli

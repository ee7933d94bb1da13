// Running a sweep: each run in a process of its own, `jobs` at a time, into a sweep folder
// (docs/sweeps.md):
//
//   DIR/sweep.json          the runs of the sweep (ids and swept values, in expansion order)
//   DIR/runs/<id>/          an ordinary result folder per run (docs/architecture.md)
//   DIR/logs/<id>.log       what the run's process printed (not part of the results)
//   DIR/summary.csv         one row per run, rebuilt from the run folders, replaced atomically
//
// A run's folder says "complete" only once the run has written everything (the runner writes the
// manifest last); a crash, a time limit, a signal or a killed sweep leaves "running" or "failed",
// which --resume reruns.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/sweep/sweep.h"

namespace counterpoise {

struct SweepOptions {
  std::filesystem::path out_dir;
  int jobs = 1;
  bool resume = false;             ///< keep complete runs, rerun the others
  Shard shard;                     ///< the slice of the sweep this process runs
  std::optional<double> time_limit_s;  ///< overrides the sweep file's time_limit
  std::vector<std::string> only;   ///< run only these ids (all when empty)
  std::string executable;          ///< the counterpoise binary each run executes
  std::string command_line;        ///< recorded in each run's manifest (with the run id)
  bool progress = true;            ///< progress on stderr
};

struct SweepOutcome {
  std::size_t selected = 0;  ///< runs in this slice (after --only)
  std::size_t skipped = 0;   ///< already complete (--resume)
  std::size_t complete = 0;  ///< completed by this process
  std::size_t failed = 0;
  int stop_signal = 0;       ///< SIGINT/SIGTERM/SIGHUP that stopped the sweep, or 0
  /// 0 when every selected run is complete, 1 when some failed, 128 + signal when stopped.
  int exit_code() const;
};

/// Runs the selected runs of `sweep` into options.out_dir and rebuilds its summary. Throws
/// InputError before anything runs when the folder holds another sweep, a selected run exists
/// without --resume, or another process is running the same slice into it.
SweepOutcome RunSweep(const Sweep& sweep, const SweepOptions& options);

/// What a sweep folder holds, by run status.
struct SweepCounts {
  std::size_t total = 0, complete = 0, failed = 0, running = 0, missing = 0;
};

/// Rebuilds DIR/summary.csv from DIR/sweep.json and the run folders (written to a temporary file
/// and renamed, so that a reader never sees half a summary). Throws InputError when DIR is no
/// sweep folder.
SweepCounts RebuildSummary(const std::filesystem::path& dir);

/// Status of one run folder: "complete", "failed", "running" (interrupted, or still running),
/// or "missing"; a folder whose config does not hash to `id` is "failed".
std::string RunFolderStatus(const std::filesystem::path& run_dir, const std::string& id);

/// Number of CPUs this process may use: SLURM_CPUS_PER_TASK inside a Slurm allocation that sets
/// it, else the CPUs of the affinity mask.
int DefaultJobs();

}  // namespace counterpoise

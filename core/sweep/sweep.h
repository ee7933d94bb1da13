// Experiment sweeps (docs/sweeps.md): a sweep file names a base experiment and axes — a grid
// (every combination), zips (lists in step) and seeds — and expands into runs, each an ordinary
// experiment whose id is a hash of its resolved config.
//
// Expansion is strict like an experiment file: every run's config is read and its components are
// built before anything runs, so a bad axis value fails at once with FILE:LINE:COL and the key.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace counterpoise {

/// One run of a sweep.
struct SweepRun {
  std::size_t index = 0;            ///< position in expansion order (the summary's row order)
  std::string id;                   ///< RunIdOf(resolved config)
  std::vector<std::string> labels;  ///< one per Sweep::columns: the swept values of this run
  std::string resolved_yaml;        ///< the run's config.resolved.yaml, which the run reads
};

/// A sweep file, expanded.
struct Sweep {
  std::string file;          ///< the sweep file as given
  std::string base_file;     ///< the base experiment, absolute
  std::string description;
  double time_limit_s = 0;   ///< per-run wall-clock limit; 0: none
  std::vector<std::string> overrides;  ///< command-line --set arguments, applied to every run
  std::vector<std::string> columns;    ///< the swept keys (grid keys, zip keys, "seed")
  std::vector<SweepRun> runs;

  /// "seed=3, estimator.type=oracle": the swept values of a run, for messages.
  std::string Describe(const SweepRun& run) const;
};

/// Reads and expands a sweep file. Order of application for each run: the base experiment, the
/// sweep's `set`, the command-line `overrides`, then each axis in file order (grid keys, zip
/// groups), then the seed. Throws InputError (FILE:LINE:COL, key, expected, found) for a bad sweep
/// file, an axis value that does not give a valid experiment, or two runs with the same config.
Sweep LoadSweep(const std::string& file, const std::vector<std::string>& overrides = {});

/// The canonical text of a config: maps sorted by key, block style, plain scalars; key order and
/// formatting of the source do not change it.
std::string CanonicalYaml(const YAML::Node& config);

/// The run id of a resolved config: 16 hex digits of a 64-bit FNV-1a hash of CanonicalYaml
/// (finalised with SplitMix64's mixer).
/// Same config, same id — on any machine, with any build.
std::string RunIdOf(const YAML::Node& resolved);

/// A slice of a sweep: the runs whose index i satisfies i mod count == index − 1 (round robin, so
/// that every slice gets a share of every axis).
struct Shard {
  int index = 1;  ///< 1 … count
  int count = 1;
  bool Contains(std::size_t run_index) const {
    return static_cast<int>(run_index % static_cast<std::size_t>(count)) == index - 1;
  }
};

/// Parses "I/N" (1 <= I <= N); throws InputError naming `where`, what was expected and what was
/// found ("3/2", "a/b", "1/2/3", "0/2", "1/0" are refused).
Shard ParseShard(const std::string& text, const std::string& where = "--shard");

/// The slice of a Slurm job array task: I = (SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN) /
/// SLURM_ARRAY_TASK_STEP + 1, N = SLURM_ARRAY_TASK_COUNT; nothing outside a job array. Throws
/// InputError naming --shard and the variables when they are missing, not integers, or do not give
/// a slice with 1 <= I <= N.
std::optional<Shard> ShardFromSlurmEnvironment();

}  // namespace counterpoise

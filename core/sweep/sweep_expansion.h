// Expanding a sweep file's sections into runs: every combination of the axes, the first varying
// slowest, each applied to the base experiment, read as an experiment and given its run id.
#pragma once

#include <filesystem>
#include <vector>

#include "core/sweep/sweep.h"
#include "core/sweep/sweep_file.h"

namespace counterpoise::detail {

// Appends the runs of `sections` to sweep->runs; sweep->file, base_file, overrides and columns
// must be set. Values' relative paths are relative to `sweep_dir`. Throws InputError for a run
// that is no valid experiment, two runs with the same config, or no run at all.
void ExpandRuns(const SweepSections& sections, const std::vector<ExcludeCondition>& excludes,
                const std::filesystem::path& sweep_dir, Sweep* sweep);

}  // namespace counterpoise::detail

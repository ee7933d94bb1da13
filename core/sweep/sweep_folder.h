// The sweep folder (sweep_runner.h): its index sweep.json, the runs a process runs into it (its
// slice, --only, --resume), each run's status as its folder tells it, summary.csv
// (RebuildSummary), a run marked failed, and the lock a slice holds on the folder.
#pragma once

#include <cstddef>
#include <deque>
#include <filesystem>
#include <set>
#include <string>

#include "core/sweep/sweep.h"
#include "core/sweep/sweep_runner.h"

namespace counterpoise::detail {

// Creates the folder with runs/ and logs/, or checks that it is a sweep folder.
void CreateSweepFolder(const std::filesystem::path& dir);

// Writes DIR/sweep.json, or checks that the one there lists the same runs: two sweeps in one
// folder would mix their summaries.
void WriteIndex(const std::filesystem::path& dir, const Sweep& sweep);

struct RunState {
  std::string status;
  std::string error;
};

// What a run folder says of its run (RunFolderStatus), with the error it recorded.
RunState ReadRunState(const std::filesystem::path& run_dir, const std::string& id);

// What this process runs, in expansion order: its slice (and `only`, when not empty), minus what
// is complete with --resume; the folders of those runs are removed, so that a run left "running"
// or "failed" starts afresh. Counts the runs selected and skipped. Without --resume an existing run
// folder is an error, found before anything runs.
std::deque<std::size_t> SelectRuns(const std::filesystem::path& dir, const Sweep& sweep, const SweepOptions& options,
                                   const std::set<std::string>& only, std::size_t* selected, std::size_t* skipped);

// Records why a run did not complete in its manifest (keeping what the run wrote there), and
// removes half-written files, so that the folder says what happened.
void MarkFailed(const std::filesystem::path& run_dir, const std::string& id, const std::string& reason);

// The last line a run's process printed into its log, at most 500 bytes.
std::string LastLine(const std::filesystem::path& log);

// A lock per slice: two processes running the same runs into one folder would overwrite each
// other's run folders.
class SliceLock {
 public:
  SliceLock(const std::filesystem::path& dir, const Shard& shard);
  ~SliceLock();
  SliceLock(const SliceLock&) = delete;
  SliceLock& operator=(const SliceLock&) = delete;

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

}  // namespace counterpoise::detail

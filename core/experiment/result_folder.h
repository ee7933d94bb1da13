// A run's result folder, written so that an interrupted run never looks complete.
#pragma once

#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace counterpoise {

/// Creates (or, with `force`, empties) a result folder. Every file goes to a temporary name and is
/// renamed into place, so a reader never sees half a file.
class ResultFolder {
 public:
  /// Throws InputError if `dir` exists and is not empty (unless `force`), or cannot be created.
  ResultFolder(std::filesystem::path dir, bool force);

  const std::filesystem::path& dir() const { return dir_; }

  /// Writes `content` to `name` atomically (temporary file, fsync, rename).
  void WriteFile(const std::string& name, const std::string& content) const;

  /// The temporary path for a file that is streamed (a TemporaryPathFor name, the same one on
  /// every call until Commit); Commit() renames it into place.
  std::filesystem::path TemporaryPath(const std::string& name) const;
  void Commit(const std::string& name) const;

  /// After a failure: every streamed file not yet committed is renamed to its partial name
  /// (PartialName: `trace.csv` -> `trace.partial.csv`), so what a run wrote before it failed is
  /// kept and never mistaken for a whole result. Returns the partial names, sorted.
  std::vector<std::string> CommitPartial() const;

 private:
  std::filesystem::path dir_;
  mutable std::mutex mutex_;
  mutable std::map<std::string, std::filesystem::path> streamed_;  ///< name -> its temporary path
};

/// A new temporary name for a file that will be renamed to `path`: in the same folder (a rename
/// within one file system is atomic), hidden, and unique to this host, process and call —
/// `DIR/.NAME.HOST.PID.N.tmp` — so that processes on several hosts sharing a folder (the shards
/// of a sweep) can replace one file at the same time, the last rename winning with a whole file.
/// It ends in ".tmp", which is what the cleanups of half-written files look for.
std::filesystem::path TemporaryPathFor(const std::filesystem::path& path);

/// The name a streamed file keeps when its run failed: `.partial` before the extension.
std::string PartialName(const std::string& name);

/// This machine's name ('/' replaced by '_'), or "unknown-host".
std::string HostName();

/// Writes `content` to `path` atomically (a TemporaryPathFor file, fsync, rename; the temporary
/// is removed when any step fails); throws RunError when it cannot.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& content);

}  // namespace counterpoise

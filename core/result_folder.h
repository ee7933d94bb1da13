// A run's result folder, written so that an interrupted run never looks complete.
#pragma once

#include <filesystem>
#include <string>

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

  /// The temporary path for a file that is streamed; Commit() renames it into place.
  std::filesystem::path TemporaryPath(const std::string& name) const;
  void Commit(const std::string& name) const;

 private:
  std::filesystem::path dir_;
};

/// Writes `content` to `path` atomically; throws RunError when it cannot.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& content);

}  // namespace counterpoise

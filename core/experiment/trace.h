// The per-tick trace of a run, streamed to CSV: numbers in their shortest round-trip form.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace counterpoise {

/// Shortest text that reads back to the same double ("nan", "inf" and "-inf" for the rest).
std::string FormatNumber(double value);

/// Streams CSV rows to a file, numbers in FormatNumber's form.
class CsvWriter {
 public:
  /// `preamble` is written as it is before the header row (e.g. a wrist log's `# key: value` lines).
  CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header,
            const std::string& preamble = {});
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  void Write(const std::vector<double>& row);
  /// Flushes and closes; throws RunError if any write failed.
  void Close();

 private:
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  std::string line_;
};

}  // namespace counterpoise

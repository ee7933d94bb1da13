// The per-tick trace of a run: named columns, kept in memory for the metrics and streamed to CSV.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace counterpoise {

class Trace {
 public:
  explicit Trace(std::vector<std::string> columns);

  const std::vector<std::string>& columns() const { return columns_; }
  /// Index of a column, or -1.
  int Find(const std::string& name) const;
  /// Index of a column; throws std::out_of_range naming it.
  int Get(const std::string& name) const;
  bool Has(const std::string& name) const { return Find(name) >= 0; }

  void Append(const std::vector<double>& row);
  std::size_t rows() const { return columns_.empty() ? 0 : values_.size() / columns_.size(); }
  double at(std::size_t row, int column) const { return values_[row * columns_.size() + column]; }

 private:
  std::vector<std::string> columns_;
  std::vector<double> values_;
};

/// Shortest text that reads back to the same double ("nan", "inf" and "-inf" for the rest).
std::string FormatNumber(double value);

/// Streams CSV rows to a file, numbers in FormatNumber's form.
class CsvWriter {
 public:
  CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header);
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

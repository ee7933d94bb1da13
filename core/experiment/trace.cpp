#include "core/experiment/trace.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "core/framework/errors.h"

namespace counterpoise {

Trace::Trace(std::vector<std::string> columns) : columns_(std::move(columns)) {}

int Trace::Find(const std::string& name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (columns_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

int Trace::Get(const std::string& name) const {
  const int i = Find(name);
  if (i < 0) throw std::out_of_range("the trace has no column '" + name + "'");
  return i;
}

void Trace::Append(const std::vector<double>& row) {
  CP_CHECK(row.size() == columns_.size(),
           "trace row of " + std::to_string(row.size()) + " values for " +
               std::to_string(columns_.size()) + " columns");
  values_.insert(values_.end(), row.begin(), row.end());
}

std::string FormatNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

CsvWriter::CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header)
    : path_(path) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) throw RunError(path.string() + ": cannot be written: " + std::strerror(errno));
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (i) line_ += ',';
    line_ += header[i];
  }
  line_ += '\n';
  std::fputs(line_.c_str(), file_);
}

CsvWriter::~CsvWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void CsvWriter::Write(const std::vector<double>& row) {
  line_.clear();
  char buffer[64];
  for (std::size_t i = 0; i < row.size(); ++i) {
    if (i) line_ += ',';
    const double v = row[i];
    if (std::isfinite(v)) {
      const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v);
      line_.append(buffer, result.ptr);
    } else {
      line_ += FormatNumber(v);
    }
  }
  line_ += '\n';
  std::fwrite(line_.data(), 1, line_.size(), file_);
}

void CsvWriter::Close() {
  if (file_ == nullptr) return;
  const bool failed = std::ferror(file_) != 0;
  const bool close_failed = std::fclose(file_) != 0;
  file_ = nullptr;
  if (failed || close_failed) throw RunError(path_.string() + ": write failed");
}

}  // namespace counterpoise

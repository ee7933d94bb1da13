#include "core/experiment/trace.h"

#include <charconv>
#include <cmath>
#include <cstring>

#include "core/framework/errors.h"

namespace counterpoise {

std::string FormatNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

CsvWriter::CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header,
                     const std::string& preamble)
    : path_(path) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) throw RunError(path.string() + ": cannot be written: " + std::strerror(errno));
  line_ = preamble;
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

// Helpers shared by the tests: temporary folders, files, and running the command line.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace counterpoise::testing {

/// A fresh, empty folder under the test temporary directory, unique per test.
inline std::filesystem::path FreshDir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "counterpoise" /
                              (std::string(info->test_suite_name()) + "." + info->name()) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A trace.csv read back: its header and its rows of numbers.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;

  int Column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
  double Last(const std::string& name) const { return rows.back()[Column(name)]; }
  double At(std::size_t row, const std::string& name) const { return rows[row][Column(name)]; }
  /// Mean of a column over t0 <= t <= t1.
  double Mean(const std::string& name, double t0, double t1) const {
    const int c = Column(name), t = Column("t");
    double sum = 0;
    int n = 0;
    for (const auto& r : rows) {
      if (r[t] >= t0 && r[t] <= t1) {
        sum += r[c];
        ++n;
      }
    }
    return n ? sum / n : std::nan("");
  }
};

/// A CSV file read back; `#` lines before the header (a wrist log's tool header) are skipped.
inline CsvTable ReadCsv(const std::filesystem::path& path) {
  CsvTable table;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line) && !line.empty() && line[0] == '#') {
  }
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) table.header.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) row.push_back(std::stod(cell));
    table.rows.push_back(std::move(row));
  }
  return table;
}

/// A CSV file as rows of cells by column name (a comma inside double quotes stays in its cell).
inline std::vector<std::map<std::string, std::string>> ReadCsvRows(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  auto split = [](const std::string& text) {
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false;
    for (char c : text) {
      if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) cells.push_back(std::move(cell)), cell.clear();
      else cell += c;
    }
    cells.push_back(cell);
    return cells;
  };
  std::vector<std::map<std::string, std::string>> rows;
  if (!std::getline(in, line)) return rows;
  const auto header = split(line);
  while (std::getline(in, line)) {
    const auto cells = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(std::move(row));
  }
  return rows;
}

struct CommandResult {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr together
};

/// Runs a shell command, capturing its output and exit code.
inline CommandResult RunCommand(const std::string& command) {
  CommandResult result;
  std::FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[4096];
  while (std::fgets(buffer, sizeof(buffer), pipe) != nullptr) result.output += buffer;
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

// The temporaries of `name` left in `dir`, whatever their naming: `name.tmp`, or hidden with a
// host, a process id and a counter (`.name.HOST.PID.N.tmp`, core/experiment/result_folder.h).
inline std::vector<std::string> TemporariesOf(const std::filesystem::path& dir, const std::string& name) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& item : std::filesystem::directory_iterator(dir, ec)) {
    const std::string file = item.path().filename().string();
    const bool tmp = file.size() > 4 && file.compare(file.size() - 4, 4, ".tmp") == 0;
    if (tmp && (file.rfind(name + ".", 0) == 0 || file.rfind("." + name + ".", 0) == 0)) found.push_back(file);
  }
  return found;
}

inline std::string SourcePath(const std::string& relative) {
  return std::string(COUNTERPOISE_SOURCE_DIR) + "/" + relative;
}

/// A small pendulum experiment config, as YAML text.
inline std::string PendulumYaml(double duration = 1.0) {
  return "seed: 7\n"
         "duration: " + std::to_string(duration) + "\n"
         "control_rate: 500\n"
         "plant:\n"
         "  type: pendulum\n"
         "  pendulum: {load_cell_noise: {white: 0.5}}\n"
         "controller:\n"
         "  type: hold_posture\n";
}

}  // namespace counterpoise::testing

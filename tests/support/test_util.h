// Helpers shared by the tests: temporary folders, files, and running the command line.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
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

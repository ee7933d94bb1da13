// `counterpoise plot`: PNG files from real runs, and clear refusals of folders that are not runs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.h"

namespace counterpoise {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

testing::CommandResult Cli(const std::string& args) {
  return testing::RunCommand(std::string(COUNTERPOISE_CLI) + " " + args);
}

bool MatplotlibAvailable() {
  static const bool available =
      testing::RunCommand("/usr/bin/python3 -c 'import matplotlib' >/dev/null").exit_code == 0;
  return available;
}

#define SKIP_WITHOUT_MATPLOTLIB()                                                                 \
  if (!MatplotlibAvailable()) {                                                                   \
    GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib (install python3-matplotlib with " \
                    "scripts/install-deps)";                                                      \
  }

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

// Every path `plot` printed is a non-empty PNG inside the run folder, and no temporary is left.
void ExpectPngs(const fs::path& run, const testing::CommandResult& plot,
                const std::vector<std::string>& expected) {
  ASSERT_EQ(plot.exit_code, 0) << plot.output;
  const auto printed = Lines(plot.output);
  for (const auto& name : expected) {
    const fs::path path = run / name;
    EXPECT_THAT(printed, ::testing::Contains(path.string())) << plot.output;
    ASSERT_TRUE(fs::is_regular_file(path)) << path;
    const std::string bytes = testing::ReadText(path);
    ASSERT_GT(bytes.size(), 1000u) << path;
    EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << path;
  }
  for (const auto& entry : fs::directory_iterator(run)) {
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
  }
}

TEST(Plot, WritesAPngOfThePendulumExample) {
  SKIP_WITHOUT_MATPLOTLIB();
  const auto dir = testing::FreshDir("plot");
  const auto run = Cli("run " + testing::SourcePath("experiments/examples/pendulum.yaml") +
                       " --set duration=1 --out " + (dir / "run").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  ExpectPngs(dir / "run", Cli("plot " + (dir / "run").string()), {"plot_overview.png"});
}

TEST(Plot, WritesTheFiguresOfARunWithALoad) {
  SKIP_WITHOUT_MATPLOTLIB();
  const auto dir = testing::FreshDir("plot");
  testing::WriteText(dir / "load.yaml",
                     "description: one object put into the basket\n"
                     "duration: 0.8\n"
                     "plant:\n"
                     "  type: simbody_humanoid\n"
                     "  simbody_humanoid:\n"
                     "    payloads:\n"
                     "      - {time: 0.3, name: box, mass: 1.0, action: load, duration: 0.1}\n"
                     "controller:\n"
                     "  type: hold_posture\n"
                     "log:\n"
                     "  every: 10\n"
                     "  wrist_samples: false\n");
  const auto run = Cli("run " + (dir / "load.yaml").string() + " --out " + (dir / "run").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  ExpectPngs(dir / "run", Cli("plot " + (dir / "run").string() + " --dpi 60"),
             {"plot_com_zmp.png", "plot_pelvis.png", "plot_mass.png", "plot_overview.png"});
}

TEST(Plot, AMissingFolderExitsTwo) {
  const auto dir = testing::FreshDir("plot");
  const auto result = Cli("plot " + (dir / "nowhere").string());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.output, HasSubstr((dir / "nowhere").string() + ": no such folder; expected a result folder"));
}

TEST(Plot, AFileInsteadOfAFolderExitsTwo) {
  const auto dir = testing::FreshDir("plot");
  testing::WriteText(dir / "trace.csv", "t\n0\n");
  const auto result = Cli("plot " + (dir / "trace.csv").string());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.output, HasSubstr((dir / "trace.csv").string() + ": not a folder"));
}

TEST(Plot, AFolderWithoutATraceExitsTwo) {
  const auto dir = testing::FreshDir("plot");
  testing::WriteText(dir / "manifest.json", "{\"status\": \"complete\"}\n");
  const auto result = Cli("plot " + dir.string());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.output, HasSubstr(dir.string() + ": no trace.csv; expected a result folder"));
}

TEST(Plot, ATraceWithoutRowsExitsTwo) {
  const auto dir = testing::FreshDir("plot");
  testing::WriteText(dir / "manifest.json", "{\"status\": \"complete\"}\n");
  testing::WriteText(dir / "trace.csv", "");
  const auto empty = Cli("plot " + dir.string());
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_THAT(empty.output, HasSubstr((dir / "trace.csv").string() + ": cannot be read, or empty"));
  testing::WriteText(dir / "trace.csv", "t,zmp_x\n");
  const auto header_only = Cli("plot " + dir.string());
  EXPECT_EQ(header_only.exit_code, 2);
  EXPECT_THAT(header_only.output, HasSubstr((dir / "trace.csv").string() + ": a header but no rows"));
}

TEST(Plot, AnIncompleteRunExitsTwo) {
  const auto dir = testing::FreshDir("plot");
  testing::WriteText(dir / "trace.csv", "t,zmp_x,true_com_x\n0,0,0\n0.1,0,0\n");
  testing::WriteText(dir / "manifest.json", "{\"status\": \"running\"}\n");
  const auto running = Cli("plot " + dir.string());
  EXPECT_EQ(running.exit_code, 2);
  EXPECT_THAT(running.output, HasSubstr((dir / "manifest.json").string() +
                                        ": status is \"running\", expected \"complete\""));
  testing::WriteText(dir / "manifest.json", "{\"status\": \"failed\", \"error\": \"the plant blew up\"}\n");
  const auto failed = Cli("plot " + dir.string());
  EXPECT_EQ(failed.exit_code, 2);
  EXPECT_THAT(failed.output, HasSubstr("status is \"failed\""));
  EXPECT_THAT(failed.output, HasSubstr("the plant blew up"));
  fs::remove(dir / "manifest.json");
  const auto missing = Cli("plot " + dir.string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.output, HasSubstr(dir.string() + ": no manifest.json"));
  EXPECT_FALSE(fs::exists(dir / "plot_overview.png"));
}

TEST(Plot, AFailingScriptExitsOneWithItsMessage) {
  if (testing::RunCommand("/usr/bin/python3 -c pass").exit_code != 0) GTEST_SKIP() << "no /usr/bin/python3";
  const auto dir = testing::FreshDir("plot");
  testing::WriteText(dir / "trace.csv", "t,zmp_x,true_com_x\n0,0,0\n0.1,0,0\n");
  testing::WriteText(dir / "manifest.json", "{\"status\": \"complete\"}\n");
  fs::create_directories(dir / "scripts");
  testing::WriteText(dir / "scripts/plot_run.py", "import sys\nsys.exit('plot_run.py: cannot draw this')\n");
  const auto result = testing::RunCommand("COUNTERPOISE_SCRIPTS_DIR=" + (dir / "scripts").string() + " " +
                                          COUNTERPOISE_CLI + " plot " + dir.string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.output, HasSubstr("failed (exit code 1)"));
  EXPECT_THAT(result.output, HasSubstr("plot_run.py: cannot draw this"));
  // A scripts folder without the script is bad input.
  const auto empty = testing::RunCommand("COUNTERPOISE_SCRIPTS_DIR=" + dir.string() + " " + COUNTERPOISE_CLI +
                                         " plot " + dir.string());
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_THAT(empty.output, HasSubstr("COUNTERPOISE_SCRIPTS_DIR=" + dir.string() + ": expected a folder holding plot_run.py"));
}

}  // namespace
}  // namespace counterpoise

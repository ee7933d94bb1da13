// The runner end to end on the real pendulum plant: result folder, atomicity, reproducibility,
// and the physics the example experiment shows.
#include "core/experiment/runner.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "core/framework/errors.h"
#include "core/experiment/result_folder.h"
#include "core/experiment/trace.h"
#include "test_util.h"

namespace counterpoise {
namespace {

using ::testing::HasSubstr;
using ::testing::IsEmpty;

ExperimentConfig Load(const std::filesystem::path& dir, const std::string& text,
                      const std::vector<std::string>& overrides = {}) {
  testing::WriteText(dir / "exp.yaml", text);
  return LoadExperiment((dir / "exp.yaml").string(), overrides);
}

nlohmann::json ReadJson(const std::filesystem::path& path) {
  return nlohmann::json::parse(testing::ReadText(path));
}

TEST(Runner, WritesACompleteResultFolder) {
  const auto dir = testing::FreshDir("run");
  const ExperimentConfig config = Load(dir, testing::PendulumYaml(0.5));
  const RunSummary summary = RunExperiment(config, {dir / "out", false, "test", false});
  ASSERT_EQ(summary.status, "complete") << summary.message;
  EXPECT_EQ(summary.exit_code(), 0);
  for (const char* name : {"config.resolved.yaml", "manifest.json", "metrics.json", "trace.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / name)) << name;
    EXPECT_THAT(testing::TemporariesOf(dir / "out", name), IsEmpty()) << name;
  }
  const auto manifest = ReadJson(dir / "out/manifest.json");
  EXPECT_EQ(manifest["status"], "complete");
  EXPECT_EQ(manifest["seed"], 7);
  EXPECT_TRUE(manifest.contains("git_commit"));
  EXPECT_TRUE(manifest["dependencies"].contains("simbody"));
  EXPECT_TRUE(manifest.contains("start_time") && manifest.contains("end_time"));
  const auto metrics = ReadJson(dir / "out/metrics.json");
  EXPECT_EQ(metrics["outcome"], "completed");

  // The trace: a header of flat names, then one row per tick at 500 Hz for 0.5 s.
  const std::string trace = testing::ReadText(dir / "out/trace.csv");
  EXPECT_EQ(trace.substr(0, trace.find('\n')).substr(0, 24), "t,zmp_x,zmp_y,zmp_fz,q_a");
  EXPECT_THAT(trace.substr(0, trace.find('\n')), HasSubstr("true_com_x"));
  EXPECT_EQ(std::count(trace.begin(), trace.end(), '\n'), 1 + 251);
}

TEST(Runner, SameConfigAndSeedGiveByteIdenticalResults) {
  const auto dir = testing::FreshDir("repro");
  const ExperimentConfig config = Load(dir, testing::PendulumYaml(0.4));
  RunExperiment(config, {dir / "a", false, "", false});
  RunExperiment(config, {dir / "b", false, "", false});
  for (const char* name : {"trace.csv", "metrics.json", "config.resolved.yaml"}) {
    EXPECT_EQ(testing::ReadText(dir / "a" / name), testing::ReadText(dir / "b" / name)) << name;
  }
  // Another seed changes the sensor noise, so the trace differs.
  const ExperimentConfig other = Load(dir, testing::PendulumYaml(0.4), {"seed=8"});
  RunExperiment(other, {dir / "c", false, "", false});
  EXPECT_NE(testing::ReadText(dir / "a/trace.csv"), testing::ReadText(dir / "c/trace.csv"));
}

TEST(Runner, RefusesANonEmptyOutputFolderUnlessForced) {
  const auto dir = testing::FreshDir("force");
  std::filesystem::create_directories(dir / "out");
  testing::WriteText(dir / "out/precious.txt", "earlier results\n");
  const ExperimentConfig config = Load(dir, testing::PendulumYaml(0.1));
  try {
    RunExperiment(config, {dir / "out", false, "", false});
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("the output folder exists and is not empty"));
  }
  EXPECT_EQ(testing::ReadText(dir / "out/precious.txt"), "earlier results\n");
  EXPECT_EQ(RunExperiment(config, {dir / "out", true, "", false}).status, "complete");
  EXPECT_FALSE(std::filesystem::exists(dir / "out/precious.txt"));
}

// Physics of the example: the stiff ankle servo rides out a small push; a push beyond what the
// foot can take (tipping moment above weight × half the foot) ends the run as a fall, not a crash.
TEST(Runner, PendulumRecoversFromASmallPushAndFallsFromALargeOne) {
  const auto dir = testing::FreshDir("push");
  const std::string base = testing::PendulumYaml(3.0);
  const ExperimentConfig small = Load(dir, base, {"plant.pendulum.push={start: 1.0, duration: 0.2, force: 20}"});
  const RunSummary ok = RunExperiment(small, {dir / "small", false, "", false});
  EXPECT_EQ(ok.outcome, Outcome::kCompleted) << ok.message;
  // The static tipping force at the pole's mass centre: (m_foot + m_pole)·g·(L/2) / height.
  const double tipping = (2.0 + 30.0) * 9.81 * 0.12 / (0.08 + 0.7);
  const ExperimentConfig large = Load(
      dir, base, {"plant.pendulum.push={start: 1.0, duration: 1.5, force: " + std::to_string(1.5 * tipping) + "}"});
  const RunSummary fell = RunExperiment(large, {dir / "large", false, "", false});
  EXPECT_EQ(fell.status, "complete");
  EXPECT_EQ(fell.outcome, Outcome::kFell) << fell.message;
  EXPECT_EQ(fell.exit_code(), 0);
  const auto metrics = ReadJson(dir / "large/metrics.json");
  EXPECT_EQ(metrics["outcome"], "fell");
  EXPECT_GT(metrics["outcome_time_s"].get<double>(), 1.0);
}

// Standing still, the measured (load-cell) ZMP sits under the true CoM: the plant's sensors and
// ground truth agree through real contact forces.
TEST(Runner, StandingZmpMatchesTheCoMProjection) {
  const auto dir = testing::FreshDir("zmp");
  const ExperimentConfig config = Load(dir, testing::PendulumYaml(2.0));
  RunExperiment(config, {dir / "out", false, "", false});
  const std::string csv = testing::ReadText(dir / "out/trace.csv");
  const auto last_line_start = csv.rfind('\n', csv.size() - 2) + 1;
  std::vector<std::string> header, last;
  auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    return cells;
  };
  header = split(csv.substr(0, csv.find('\n')));
  last = split(csv.substr(last_line_start, csv.size() - last_line_start - 1));
  ASSERT_EQ(header.size(), last.size());
  auto value = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return std::stod(last.at(static_cast<std::size_t>(it - header.begin())));
  };
  const double weight = 32.0 * 9.81;
  EXPECT_NEAR(value("zmp_fz"), weight, 0.005 * weight);
  EXPECT_NEAR(value("true_zmp_x"), value("true_com_x"), 0.002);
  EXPECT_NEAR(value("zmp_x"), value("true_com_x") - value("true_base_x"), 0.002);
}

TEST(Trace, NumbersRoundTripExactly) {
  for (double v : {0.1, 1.0 / 3.0, -2.5e-300, 123456789.125}) {
    EXPECT_EQ(std::stod(FormatNumber(v)), v);
  }
  EXPECT_EQ(FormatNumber(std::nan("")), "nan");
}

}  // namespace
}  // namespace counterpoise

namespace counterpoise {
namespace {

TEST(Runner, AFailedRunSaysSoAndLeavesNoResultThatLooksValid) {
  const auto dir = testing::FreshDir("failed");
  std::string text = std::string("plugins: [") + COUNTERPOISE_TEST_PLUGIN_DIR + "/good_plugin.so]\n" +
                     testing::PendulumYaml(1.0);
  text.replace(text.find("type: hold_posture"), 18, "type: test_throwing_controller");
  const ExperimentConfig config = Load(dir, text);
  const RunSummary summary = RunExperiment(config, {dir / "out", false, "", false});
  EXPECT_EQ(summary.status, "failed");
  EXPECT_EQ(summary.exit_code(), 1);
  const auto manifest = ReadJson(dir / "out/manifest.json");
  EXPECT_EQ(manifest["status"], "failed");
  EXPECT_THAT(manifest["error"].get<std::string>(), HasSubstr("controller lost its mind"));
  EXPECT_FALSE(std::filesystem::exists(dir / "out/metrics.json"));
  EXPECT_FALSE(std::filesystem::exists(dir / "out/trace.csv"));
  EXPECT_THAT(testing::TemporariesOf(dir / "out", "trace.csv"), IsEmpty()) << "no temporary is left behind";
  // What was streamed before the failure is kept, under a name no reader takes for a result.
  ASSERT_TRUE(std::filesystem::exists(dir / "out/trace.partial.csv"));
  EXPECT_EQ(testing::ReadText(dir / "out/trace.partial.csv").rfind("t,", 0), 0u) << "the trace's header";
  EXPECT_THAT(manifest["partial_files"], ::testing::Contains("trace.partial.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out/config.resolved.yaml"));
}

// --- atomic writes ------------------------------------------------------------------------------

TEST(AtomicWrite, TheCheckForLeftoverTemporariesFindsEveryNaming) {
  // Without this, the checks above could pass because they look for the wrong names.
  const auto dir = testing::FreshDir("tmp");
  for (const char* file : {"trace.csv", "metrics.json.tmp", "other.csv.tmp", "trace.csvx.tmp"}) {
    testing::WriteText(dir / file, "x");
  }
  EXPECT_THAT(testing::TemporariesOf(dir, "trace.csv"), IsEmpty());
  testing::WriteText(TemporaryPathFor(dir / "trace.csv"), "half");
  testing::WriteText(dir / "trace.csv.tmp", "half");
  EXPECT_EQ(testing::TemporariesOf(dir, "trace.csv").size(), 2u);
}

TEST(AtomicWrite, TemporaryNamesAreHiddenUniqueAndEndInTmp) {
  const auto dir = testing::FreshDir("tmp");
  const std::filesystem::path a = TemporaryPathFor(dir / "summary.csv");
  const std::filesystem::path b = TemporaryPathFor(dir / "summary.csv");
  EXPECT_NE(a, b) << "two writes in one process get two names";
  EXPECT_EQ(a.parent_path(), dir) << "in the folder of the file, so that the rename is atomic";
  EXPECT_EQ(a.extension(), ".tmp") << "what the cleanups of half-written files remove";
  EXPECT_EQ(a.filename().string().rfind(".summary.csv.", 0), 0u) << a;
  EXPECT_THAT(a.filename().string(), HasSubstr("." + std::to_string(getpid()) + "."));

  // ResultFolder's streamed file keeps one temporary name until it is committed.
  ResultFolder folder(dir / "out", false);
  const std::filesystem::path streamed = folder.TemporaryPath("trace.csv");
  EXPECT_EQ(folder.TemporaryPath("trace.csv"), streamed);
  EXPECT_EQ(streamed.extension(), ".tmp");
  testing::WriteText(streamed, "t\n0\n");
  folder.Commit("trace.csv");
  EXPECT_EQ(testing::ReadText(dir / "out/trace.csv"), "t\n0\n");
  EXPECT_THAT(testing::TemporariesOf(dir / "out", "trace.csv"), IsEmpty());
}

TEST(AtomicWrite, AFailedWriteLeavesNothing) {
  const auto dir = testing::FreshDir("tmp");
  EXPECT_THROW(WriteFileAtomically(dir / "missing/summary.csv", "x"), RunError);
  // The rename fails (a folder is in the way): the temporary is removed, the folder kept.
  std::filesystem::create_directories(dir / "summary.csv/inside");
  EXPECT_THROW(WriteFileAtomically(dir / "summary.csv", "x"), RunError);
  EXPECT_THAT(testing::TemporariesOf(dir, "summary.csv"), IsEmpty());
  EXPECT_TRUE(std::filesystem::is_directory(dir / "summary.csv/inside"));
}

// Processes replacing one file at once — the shards of a sweep rebuilding its summary — never
// mix their contents nor fail on each other's temporary: each reader sees one whole version.
TEST(AtomicWrite, ConcurrentWritersOfOneFileLeaveAWholeFile) {
  const auto dir = testing::FreshDir("tmp");
  const std::filesystem::path path = dir / "summary.csv";
  constexpr int kWriters = 4, kWrites = 100;
  const std::size_t size = 64 * 1024;
  std::vector<pid_t> children;
  for (int w = 0; w < kWriters; ++w) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int code = 0;
      try {
        for (int i = 0; i < kWrites; ++i) WriteFileAtomically(path, std::string(size, static_cast<char>('a' + w)));
      } catch (const std::exception&) {
        code = 1;
      }
      _exit(code);
    }
    children.push_back(pid);
  }
  int failed = 0;
  for (int i = 0; i < 4 * kWrites; ++i) {
    const std::string text = testing::ReadText(path);
    if (text.empty()) continue;  // not written yet
    EXPECT_EQ(text.size(), size);
    EXPECT_EQ(text.find_first_not_of(text[0]), std::string::npos) << "a file of mixed writers";
  }
  for (const pid_t pid : children) {
    int status = 0;
    waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) ++failed;
  }
  EXPECT_EQ(failed, 0) << "a writer failed (its temporary was renamed or truncated by another)";
  const std::string last = testing::ReadText(path);
  ASSERT_EQ(last.size(), size);
  EXPECT_EQ(last.find_first_not_of(last[0]), std::string::npos);
  EXPECT_THAT(testing::TemporariesOf(dir, "summary.csv"), IsEmpty());
}

}  // namespace
}  // namespace counterpoise

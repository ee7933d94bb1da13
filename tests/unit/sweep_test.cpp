// Sweeps: the sweep file (strict, expanded in a stated order, ids from the resolved config), and
// running it — parallel processes, crashes and time limits recorded, resume after SIGKILL and
// SIGINT, shards merged, and the same results whatever --jobs was.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "core/framework/config.h"
#include "core/framework/errors.h"
#include "core/experiment/experiment.h"
#include "core/sweep/sweep.h"
#include "core/sweep/sweep_runner.h"
#include "test_util.h"

extern char** environ;

namespace counterpoise {
namespace {

namespace fs = std::filesystem;
using ::testing::ContainsRegex;
using ::testing::HasSubstr;

const std::string kPendulum = testing::SourcePath("experiments/examples/pendulum.yaml");
const std::string kCrashingPlugin = std::string(COUNTERPOISE_TEST_PLUGIN_DIR) + "/crashing_plugin.so";

testing::CommandResult Cli(const std::string& args) {
  return testing::RunCommand(std::string(COUNTERPOISE_CLI) + " " + args);
}

// A pendulum sweep: short runs (the push starts at 0.1 s so that the force axis matters).
std::string PendulumSweep(const std::string& axes, double duration = 0.5, const std::string& set = "") {
  return "base: " + kPendulum + "\n" +
         "set:\n  duration: " + std::to_string(duration) + "\n  plant.pendulum.push.start: 0.1\n" + set + axes;
}

fs::path WriteSweep(const fs::path& dir, const std::string& text, const std::string& name = "sweep.yaml") {
  testing::WriteText(dir / name, text);
  return dir / name;
}

std::string ExpectInputError(const fs::path& file) {
  try {
    LoadSweep(file.string());
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << file << ":\n" << testing::ReadText(file);
  return {};
}

// summary.csv as rows of cells.
std::vector<std::map<std::string, std::string>> ReadSummary(const fs::path& dir) {
  return testing::ReadCsvRows(dir / "summary.csv");
}

std::map<std::string, int> StatusCounts(const fs::path& dir) {
  std::map<std::string, int> counts;
  for (const auto& row : ReadSummary(dir)) ++counts[row.at("status")];
  return counts;
}

// Every file of every run folder equal byte for byte, the manifest apart from its times.
void ExpectSameRunFolders(const fs::path& a, const fs::path& b) {
  std::set<std::string> runs_a, runs_b;
  for (const auto& item : fs::directory_iterator(a / "runs")) runs_a.insert(item.path().filename().string());
  for (const auto& item : fs::directory_iterator(b / "runs")) runs_b.insert(item.path().filename().string());
  ASSERT_EQ(runs_a, runs_b);
  ASSERT_FALSE(runs_a.empty());
  for (const auto& id : runs_a) {
    std::set<std::string> files;
    for (const auto& item : fs::directory_iterator(a / "runs" / id)) files.insert(item.path().filename().string());
    std::set<std::string> files_b;
    for (const auto& item : fs::directory_iterator(b / "runs" / id)) files_b.insert(item.path().filename().string());
    EXPECT_EQ(files, files_b) << "run " << id;
    for (const auto& file : files) {
      const std::string text_a = testing::ReadText(a / "runs" / id / file);
      const std::string text_b = testing::ReadText(b / "runs" / id / file);
      if (file == "manifest.json") {
        auto ja = nlohmann::json::parse(text_a), jb = nlohmann::json::parse(text_b);
        for (const char* key : {"start_time", "end_time", "wall_time_s"}) {
          EXPECT_TRUE(ja.contains(key)) << id << " manifest has no " << key;
          ja.erase(key);
          jb.erase(key);
        }
        EXPECT_EQ(ja, jb) << "run " << id << " manifest.json differs beyond its times:\n" << ja.dump(1) << "\n" << jb.dump(1);
      } else {
        EXPECT_TRUE(text_a == text_b) << "run " << id << ": " << file << " differs (" << text_a.size() << " vs "
                                      << text_b.size() << " bytes)";
      }
    }
  }
}

// Starts the command line in the background (its own output into `log`); returns its pid.
pid_t Spawn(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> all = {COUNTERPOISE_CLI};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  EXPECT_EQ(posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

int CountComplete(const fs::path& dir) {
  int n = 0;
  std::error_code ec;
  for (const auto& item : fs::directory_iterator(dir / "runs", ec)) {
    if (RunFolderStatus(item.path(), item.path().filename().string()) == "complete") ++n;
  }
  return n;
}

int WaitExit(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// --- the sweep file ------------------------------------------------------------------------------

TEST(SweepFile, ExpandsGridZipAndSeedsFirstAxisSlowest) {
  const auto dir = testing::FreshDir("sweep");
  const auto file = WriteSweep(dir, PendulumSweep(
      "grid:\n  plant.pendulum.push.force: [0, 20]\n"
      "zip:\n  plant.pendulum.kp: [3000, 4000]\n  plant.pendulum.kd: [60, 80]\n"
      "seeds: 2\n"));
  const Sweep sweep = LoadSweep(file.string());
  EXPECT_EQ(sweep.columns, (std::vector<std::string>{"plant.pendulum.push.force", "plant.pendulum.kp",
                                                      "plant.pendulum.kd", "seed"}));
  ASSERT_EQ(sweep.runs.size(), 8u);
  const std::vector<std::vector<std::string>> expected = {
      {"0", "3000", "60", "1"},  {"0", "3000", "60", "2"},  {"0", "4000", "80", "1"},  {"0", "4000", "80", "2"},
      {"20", "3000", "60", "1"}, {"20", "3000", "60", "2"}, {"20", "4000", "80", "1"}, {"20", "4000", "80", "2"}};
  std::set<std::string> ids;
  for (std::size_t i = 0; i < sweep.runs.size(); ++i) {
    EXPECT_EQ(sweep.runs[i].labels, expected[i]) << "run " << i;
    EXPECT_EQ(sweep.runs[i].index, i);
    ids.insert(sweep.runs[i].id);
    const YAML::Node resolved = YAML::Load(sweep.runs[i].resolved_yaml);
    EXPECT_EQ(resolved["plant"]["pendulum"]["push"]["force"].as<double>(), std::stod(expected[i][0]));
    EXPECT_EQ(resolved["plant"]["pendulum"]["kd"].as<double>(), std::stod(expected[i][2]));
    EXPECT_EQ(resolved["seed"].as<int>(), std::stoi(expected[i][3]));
    EXPECT_EQ(resolved["duration"].as<double>(), 0.5) << "the sweep's set applies to every run";
    EXPECT_THAT(sweep.runs[i].id, ContainsRegex("^[0-9a-f]{16}$"));
  }
  EXPECT_EQ(ids.size(), 8u);
}

TEST(SweepFile, RunIdIsTheResolvedConfigsHashWhateverTheKeyOrder) {
  const auto dir = testing::FreshDir("sweep");
  const Sweep sweep = LoadSweep(WriteSweep(dir, PendulumSweep("grid:\n  seed: [3]\n")).string());
  ASSERT_EQ(sweep.runs.size(), 1u);
  // The same experiment written by hand, keys in another order, defaults left out.
  YAML::Node description(YAML::NodeType::Map);
  description["description"] = YAML::Load(testing::ReadText(kPendulum))["description"].as<std::string>();
  testing::WriteText(dir / "same.yaml",
                     "controller: {type: hold_posture}\nseed: 3\nlog: {every: 10}\nduration: 0.5\n" + EmitYaml(description) +
                     "plant:\n  pendulum:\n    push: {force: 20.0, duration: 0.2, start: 0.1}\n"
                     "    encoder_noise: {quantum: 0.0001}\n    load_cell_noise: {quantum: 0.01, white: 0.5}\n"
                     "    initial_angle: 0.02\n  type: pendulum\n");
  const ExperimentConfig same = LoadExperiment((dir / "same.yaml").string(), {});
  EXPECT_EQ(RunIdOf(same.resolved), sweep.runs[0].id);
  const ExperimentConfig other = LoadExperiment((dir / "same.yaml").string(), {"seed=4"});
  EXPECT_NE(RunIdOf(other.resolved), sweep.runs[0].id);
  EXPECT_EQ(CanonicalYaml(YAML::Load("{b: 1, a: [x, {d: 2, c: 3}]}")), CanonicalYaml(YAML::Load("a:\n- x\n- c: 3\n  d: 2\nb: 1\n")));
}

TEST(SweepFile, VariantsSetSeveralKeysAndNameTheRow) {
  const auto dir = testing::FreshDir("sweep");
  const auto file = WriteSweep(dir, PendulumSweep(
      "variants:\n  servo:\n    stiff: {plant.pendulum.kp: 5000, plant.pendulum.kd: 100}\n"
      "    soft: {plant.pendulum.kp: 2000}\n    base: {}\n"
      "exclude:\n  - {servo: [soft, base], seed: 2}\n"
      "seeds: [1, 2]\n"));
  const Sweep sweep = LoadSweep(file.string());
  EXPECT_EQ(sweep.columns, (std::vector<std::string>{"servo", "seed"}));
  ASSERT_EQ(sweep.runs.size(), 4u) << "two of six combinations excluded";
  EXPECT_EQ(sweep.runs[1].labels, (std::vector<std::string>{"stiff", "2"}));
  EXPECT_EQ(sweep.runs[2].labels, (std::vector<std::string>{"soft", "1"}));
  EXPECT_EQ(sweep.runs[3].labels, (std::vector<std::string>{"base", "1"}));
  const YAML::Node stiff = YAML::Load(sweep.runs[0].resolved_yaml)["plant"]["pendulum"];
  EXPECT_EQ(stiff["kp"].as<double>(), 5000.0);
  EXPECT_EQ(stiff["kd"].as<double>(), 100.0);
  const YAML::Node soft = YAML::Load(sweep.runs[2].resolved_yaml)["plant"]["pendulum"];
  EXPECT_EQ(soft["kp"].as<double>(), 2000.0);
  EXPECT_EQ(soft["kd"].as<double>(), 60.0);
}

TEST(SweepFile, AMapValueMergesIntoTheSection) {
  const auto dir = testing::FreshDir("sweep");
  const Sweep sweep = LoadSweep(WriteSweep(dir, PendulumSweep("grid:\n  plant.pendulum.push: [{force: 5}, {force: 10}]\n")).string());
  ASSERT_EQ(sweep.runs.size(), 2u);
  EXPECT_EQ(sweep.runs[1].labels, (std::vector<std::string>{"{force: 10}"}));
  const YAML::Node push = YAML::Load(sweep.runs[1].resolved_yaml)["plant"]["pendulum"]["push"];
  EXPECT_EQ(push["force"].as<double>(), 10.0);
  EXPECT_EQ(push["start"].as<double>(), 0.1) << "the keys the value does not name stay";
  EXPECT_EQ(push["duration"].as<double>(), 0.2);
}

TEST(SweepFile, ListItemsAreAddressedByIndex) {
  const auto dir = testing::FreshDir("sweep");
  const auto file = WriteSweep(dir,
      "base: " + testing::SourcePath("experiments/paper/fig6_control_augmentation.yaml") + "\n"
      "zip:\n  plant.simbody_humanoid.payloads[3].mass: [1.0, 3.0]\n  plant.simbody_humanoid.payloads[4].mass: [1.0, 3.0]\n");
  const Sweep sweep = LoadSweep(file.string());
  ASSERT_EQ(sweep.runs.size(), 2u);
  const YAML::Node payloads = YAML::Load(sweep.runs[1].resolved_yaml)["plant"]["simbody_humanoid"]["payloads"];
  EXPECT_EQ(payloads[3]["mass"].as<double>(), 3.0);
  EXPECT_EQ(payloads[4]["mass"].as<double>(), 3.0);
  EXPECT_EQ(payloads[3]["name"].as<std::string>(), "large") << "the rest of the item stays";
  EXPECT_EQ(payloads[0]["mass"].as<double>(), 0.5);
}

TEST(SweepFile, BadInputNamesFileLineAndKey) {
  const auto dir = testing::FreshDir("sweep");
  struct Case {
    std::string text, message;  // message: a regex
  };
  const std::vector<Case> cases = {
      {PendulumSweep("gird:\n  seed: [1]\n"), R"(bad\.yaml:5:1: unknown key 'gird': expected one of the keys)"},
      {PendulumSweep("grid:\n  plant.pendulum.pushh.force: [1]\n"),
       R"(bad\.yaml:6:32 \(grid plant\.pendulum\.pushh\.force: 1\): unknown key 'plant\.pendulum\.pushh')"},
      {PendulumSweep("grid:\n  plant.pendulum.kp: [100, -5]\n"),
       R"(bad\.yaml:6:28 \(grid plant\.pendulum\.kp: -5\): plant\.pendulum\.kp: expected a number >= 0\.0, found '-5'.*in run 2 of 2)"},
      {PendulumSweep("grid:\n  estimator.type: [none, static_wrenc]\n"),
       R"(bad\.yaml:6:26 \(grid estimator\.type: static_wrenc\): estimator\.type: expected one of:)"},
      {PendulumSweep("zip:\n  plant.pendulum.kp: [1, 2]\n  plant.pendulum.kd: [1, 2, 3]\n"),
       R"(bad\.yaml:7:22: zip\.plant\.pendulum\.kd: expected a list of 2 values, as long as plant\.pendulum\.kp)"},
      {PendulumSweep("seeds: -3\n"), R"(bad\.yaml:5:8: seeds: expected a number of seeds)"},
      {PendulumSweep("seeds: [1, 1]\n"), R"(seeds: expected .* found seed 1 a second time)"},
      {PendulumSweep("grid:\n  seed: [1, 2]\nseeds: 2\n"), R"(bad\.yaml:7:8: seeds\.seed: expected each key path and axis name in one axis only, found it also in grid)"},
      {PendulumSweep("grid:\n  plant.pendulum.kp: [1]\nexclude:\n  - {plant.pendulum.kd: 3}\n"),
       R"(bad\.yaml:8:6: exclude\[0\]\.plant\.pendulum\.kd: expected a swept key)"},
      {PendulumSweep("grid:\n  plant.pendulum.kp: [1, 1.0]\n"), R"(give the same experiment \(run id [0-9a-f]{16}\))"},
      {PendulumSweep("grid:\n  plant.pendulum.push[0].force: [1]\n"),
       R"(bad\.yaml:6:34: plant\.pendulum\.push\[0\]\.force: 'plant\.pendulum\.push' is not a list)"},
      {PendulumSweep("grid:\n  plant..kp: [1]\n"), R"(bad\.yaml:6:3: grid\.plant\.\.kp: expected a key path)"},
      {"set: {duration: 1}\n", R"(missing required key 'base')"},
      {"base: nowhere.yaml\n", R"(bad\.yaml:1:7: base: expected an experiment file .* found 'nowhere\.yaml')"},
      {PendulumSweep("time_limit: -1\n"), R"(bad\.yaml:5:13: time_limit: expected)"},
  };
  for (const auto& c : cases) {
    const auto file = WriteSweep(dir, c.text, "bad.yaml");
    EXPECT_THAT(ExpectInputError(file), ContainsRegex(c.message)) << c.text;
  }
  // The command line: exit code 2, and nothing written.
  WriteSweep(dir, cases[1].text, "bad.yaml");
  const auto result = Cli("sweep " + (dir / "bad.yaml").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("unknown key 'plant.pendulum.pushh'"));
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(SweepFile, ComponentChecksRunBeforeAnything) {
  // A joint name is checked by the controller's constructor, not by the config reader.
  const auto dir = testing::FreshDir("sweep");
  const auto file = WriteSweep(dir, PendulumSweep(
      "grid:\n  controller.hold_posture.sinusoids:\n    - []\n    - [{joint: no_such_joint, amplitude: 0.1, frequency: 1}]\n"));
  EXPECT_THAT(ExpectInputError(file), ContainsRegex("no joint named 'no_such_joint'.*in run 2 of 2"));
}

TEST(SweepShard, ParsesSlicesAndSlurmArrays) {
  EXPECT_EQ(ParseShard("2/5").index, 2);
  EXPECT_EQ(ParseShard("2/5").count, 5);
  // Each refusal names --shard, what was expected and what was found, and why.
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"0/2", "I = 0 (expected I >= 1)"},       {"3/2", "I = 3 > N = 2"},
      {"1/0", "N = 0 (expected N >= 1)"},       {"0/0", "N = 0 (expected N >= 1)"},
      {"1", "(not of the form I/N)"},           {"1/2/3", "(not of the form I/N)"},
      {"a/b", "(I and N must be non-negative integers"}, {"-1/2", "(I and N must be non-negative integers"},
      {"1/", "(I and N must be non-negative integers"},  {"", "(not of the form I/N)"},
      {"1/1234567", "(I and N must be non-negative integers of at most 6 digits)"}};
  for (const auto& [text, why] : bad) {
    try {
      ParseShard(text);
      ADD_FAILURE() << "no InputError for --shard '" << text << "'";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("--shard: expected I/N, two integers with 1 <= I <= N (slice I of N, e.g. 2/8), "
                                      "found '" + text + "'")) << text;
      EXPECT_THAT(e.what(), HasSubstr(why)) << text;
    }
  }
  const Shard s = ParseShard("2/3");
  EXPECT_FALSE(s.Contains(0));
  EXPECT_TRUE(s.Contains(1));
  EXPECT_TRUE(s.Contains(4));

  unsetenv("SLURM_ARRAY_TASK_COUNT");
  EXPECT_FALSE(ShardFromSlurmEnvironment().has_value());
  setenv("SLURM_ARRAY_TASK_COUNT", "4", 1);
  setenv("SLURM_ARRAY_TASK_MIN", "10", 1);
  setenv("SLURM_ARRAY_TASK_ID", "12", 1);
  auto shard = ShardFromSlurmEnvironment();
  ASSERT_TRUE(shard.has_value());
  EXPECT_EQ(shard->index, 3);
  EXPECT_EQ(shard->count, 4);
  setenv("SLURM_ARRAY_TASK_STEP", "2", 1);  // --array=10-16:2
  setenv("SLURM_ARRAY_TASK_ID", "16", 1);
  EXPECT_EQ(ShardFromSlurmEnvironment()->index, 4);
  auto slurm_error = [] {
    try {
      ShardFromSlurmEnvironment();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no InputError");
  };
  setenv("SLURM_ARRAY_TASK_ID", "18", 1);  // past the end of 10-16:2
  EXPECT_THAT(slurm_error(), ContainsRegex(R"(^--shard \(not given; taken from the Slurm job array's SLURM_ARRAY_TASK_\* )"
                                           R"(variables\): expected a slice I/N with 1 <= I <= N, found 5/4: I = 5 > N = 4 )"));
  EXPECT_THAT(slurm_error(), HasSubstr("SLURM_ARRAY_TASK_ID=18, SLURM_ARRAY_TASK_MIN=10, SLURM_ARRAY_TASK_STEP=2, "
                                       "SLURM_ARRAY_TASK_COUNT=4"));
  setenv("SLURM_ARRAY_TASK_ID", "13", 1);  // between two steps
  EXPECT_THAT(slurm_error(), HasSubstr("expected a task id MIN + k * STEP, found SLURM_ARRAY_TASK_ID=13"));
  setenv("SLURM_ARRAY_TASK_ID", "x12", 1);
  EXPECT_THAT(slurm_error(), HasSubstr("SLURM_ARRAY_TASK_ID: expected a non-negative integer, found 'x12'"));
  setenv("SLURM_ARRAY_TASK_ID", "99999999999999999999999", 1);
  EXPECT_THAT(slurm_error(), HasSubstr("SLURM_ARRAY_TASK_ID: expected a non-negative integer, found '9999"));
  setenv("SLURM_ARRAY_TASK_ID", "12", 1);
  setenv("SLURM_ARRAY_TASK_COUNT", "0", 1);
  EXPECT_THAT(slurm_error(), HasSubstr("N = 0 (expected N >= 1)"));
  setenv("SLURM_ARRAY_TASK_COUNT", "4", 1);
  unsetenv("SLURM_ARRAY_TASK_MIN");
  EXPECT_THAT(slurm_error(), HasSubstr("expected SLURM_ARRAY_TASK_MIN to be set with SLURM_ARRAY_TASK_COUNT, found it unset"));
  for (const char* name : {"SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_STEP"}) unsetenv(name);
}

// Without a Slurm job array in the environment of the command, whatever the test runs in.
const std::string kNoSlurm =
    "env -u SLURM_ARRAY_TASK_COUNT -u SLURM_ARRAY_TASK_ID -u SLURM_ARRAY_TASK_MIN -u SLURM_ARRAY_TASK_STEP ";

TEST(SweepShard, ABadShardExitsTwoWithAndWithoutList) {
  const auto dir = testing::FreshDir("sweep");
  const auto file = WriteSweep(dir, PendulumSweep("grid:\n  plant.pendulum.push.force: [0, 20, 40]\n"));
  for (const char* shard : {"3/2", "0/2", "1/0", "a/b", "1/2/3", "-1/2"}) {
    for (const std::string& mode : std::vector<std::string>{" --list", " --out " + (dir / "out").string()}) {
      const auto result = testing::RunCommand(kNoSlurm + COUNTERPOISE_CLI + " sweep " + file.string() + " --shard=" +
                                              shard + mode);
      EXPECT_EQ(result.exit_code, 2) << shard << mode << ": " << result.output;
      EXPECT_THAT(result.output, HasSubstr("counterpoise: error: --shard: expected I/N, two integers with 1 <= I <= N"))
          << shard << mode;
      EXPECT_THAT(result.output, HasSubstr(std::string("found '") + shard + "'")) << shard << mode;
      EXPECT_THAT(result.output, ::testing::Not(HasSubstr("run_id"))) << "nothing listed";
    }
  }
  EXPECT_FALSE(fs::exists(dir / "out")) << "nothing written";
  // A good slice lists its own runs: runs 2 of 1, 2, 3 for 2/2.
  const auto all = testing::RunCommand(kNoSlurm + COUNTERPOISE_CLI + " sweep " + file.string() + " --list");
  const auto slice = testing::RunCommand(kNoSlurm + COUNTERPOISE_CLI + " sweep " + file.string() + " --shard 2/2 --list");
  ASSERT_EQ(all.exit_code, 0) << all.output;
  ASSERT_EQ(slice.exit_code, 0) << slice.output;
  EXPECT_THAT(all.output, HasSubstr("3 runs, all valid\n"));
  EXPECT_THAT(slice.output, HasSubstr("3 runs, all valid; slice 2/2: 1 listed"));
  const Sweep sweep = LoadSweep(file.string());
  EXPECT_THAT(slice.output, HasSubstr(sweep.runs[1].id + "\t20"));
  EXPECT_THAT(slice.output, ::testing::Not(HasSubstr(sweep.runs[0].id)));
  EXPECT_THAT(all.output, HasSubstr(sweep.runs[0].id + "\t0"));
}

TEST(SweepShard, ABadSlurmArrayExitsTwoWithAndWithoutList) {
  const auto dir = testing::FreshDir("sweep");
  const auto file = WriteSweep(dir, PendulumSweep("grid:\n  plant.pendulum.push.force: [0, 20]\n"));
  struct Case {
    std::string variables, message;
  };
  const std::vector<Case> cases = {
      {"SLURM_ARRAY_TASK_COUNT=2 SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_ID=5",
       "expected a slice I/N with 1 <= I <= N, found 6/2: I = 6 > N = 2"},
      {"SLURM_ARRAY_TASK_COUNT=0 SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_ID=0", "found 1/0: N = 0 (expected N >= 1)"},
      {"SLURM_ARRAY_TASK_COUNT=two SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_ID=0",
       "SLURM_ARRAY_TASK_COUNT: expected a non-negative integer, found 'two'"},
      {"SLURM_ARRAY_TASK_COUNT=2 SLURM_ARRAY_TASK_MIN=0", "expected SLURM_ARRAY_TASK_ID to be set"},
      {"SLURM_ARRAY_TASK_COUNT=2 SLURM_ARRAY_TASK_MIN=3 SLURM_ARRAY_TASK_ID=1",
       "expected a task id MIN + k * STEP, found SLURM_ARRAY_TASK_ID=1, SLURM_ARRAY_TASK_MIN=3"},
  };
  for (const auto& c : cases) {
    for (const std::string& mode : std::vector<std::string>{" --list", " --out " + (dir / "out").string()}) {
      const auto result = testing::RunCommand(kNoSlurm + c.variables + " " + COUNTERPOISE_CLI + " sweep " +
                                              file.string() + mode);
      EXPECT_EQ(result.exit_code, 2) << c.variables << mode << ": " << result.output;
      EXPECT_THAT(result.output, HasSubstr("counterpoise: error: --shard (not given; taken from the Slurm job "
                                           "array's SLURM_ARRAY_TASK_* variables): "))
          << c.variables << mode;
      EXPECT_THAT(result.output, HasSubstr(c.message)) << c.variables << mode;
    }
  }
  EXPECT_FALSE(fs::exists(dir / "out")) << "nothing written";
  // An explicit --shard is used instead of the environment, which is then not read.
  const auto given = testing::RunCommand(kNoSlurm + "SLURM_ARRAY_TASK_COUNT=two " + COUNTERPOISE_CLI + " sweep " +
                                         file.string() + " --shard 1/2 --list");
  EXPECT_EQ(given.exit_code, 0) << given.output;
  EXPECT_THAT(given.output, HasSubstr("slice 1/2: 1 listed"));
}

// --- running it ----------------------------------------------------------------------------------

TEST(SweepRun, JobsOneAndTwoGiveIdenticalSummariesAndRunFolders) {
  const auto dir = testing::FreshDir("sweep");
  const auto file = WriteSweep(dir, PendulumSweep("grid:\n  plant.pendulum.push.force: [0, 20, 40]\nseeds: 2\n"));
  const auto one = Cli("sweep " + file.string() + " --jobs 1 --out " + (dir / "one").string());
  ASSERT_EQ(one.exit_code, 0) << one.output;
  const auto two = Cli("sweep " + file.string() + " --jobs 2 --out " + (dir / "two").string());
  ASSERT_EQ(two.exit_code, 0) << two.output;
  const std::string summary = testing::ReadText(dir / "one/summary.csv");
  EXPECT_EQ(summary, testing::ReadText(dir / "two/summary.csv"));
  ExpectSameRunFolders(dir / "one", dir / "two");

  const auto rows = ReadSummary(dir / "one");
  ASSERT_EQ(rows.size(), 6u);
  for (const auto& row : rows) {
    EXPECT_EQ(row.at("status"), "complete");
    EXPECT_EQ(row.at("outcome"), "completed");
    EXPECT_FALSE(row.at("zmp_deviation_max_m").empty());
    // Each row is its run folder's metrics.
    const auto metrics = nlohmann::json::parse(testing::ReadText(dir / "one/runs" / row.at("run_id") / "metrics.json"));
    EXPECT_EQ(std::stod(row.at("zmp_deviation_max_m")), metrics["zmp_deviation_max_m"].get<double>());
  }
  EXPECT_NE(rows[0].at("zmp_deviation_max_m"), rows[4].at("zmp_deviation_max_m")) << "the push changes the run";
  EXPECT_EQ(rows[0].at("seed"), "1");
  EXPECT_EQ(rows[5].at("plant.pendulum.push.force"), "40");
  // A run of a sweep is an ordinary result folder, its manifest saying how to rerun it.
  const auto manifest = nlohmann::json::parse(testing::ReadText(dir / "one/runs" / rows[0].at("run_id") / "manifest.json"));
  EXPECT_EQ(manifest["status"], "complete");
  EXPECT_THAT(manifest["command_line"].get<std::string>(), HasSubstr("--only " + rows[0].at("run_id")));
  EXPECT_EQ(manifest["config_file"], kPendulum);
  EXPECT_THAT(two.output, ContainsRegex("sweep: 6/6 done, 0 failed, 0 running, elapsed [0-9]+s, ETA 0s"));
}

TEST(SweepRun, ACrashingPluginIsRecordedFailedAndTheOthersComplete) {
  const auto dir = testing::FreshDir("sweep");
  const auto file = WriteSweep(dir,
      PendulumSweep("variants:\n  controller:\n"
                    "    holding: {controller.type: hold_posture}\n"
                    "    segfault: {controller: {type: test_crashing_controller, test_crashing_controller: {how: segfault}}}\n"
                    "    abort: {controller: {type: test_crashing_controller, test_crashing_controller: {how: abort}}}\n"
                    "seeds: 2\n", 0.5, "  plugins: [" + kCrashingPlugin + "]\n"));
  const auto result = Cli("sweep " + file.string() + " --jobs 2 --out " + (dir / "out").string());
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_THAT(result.output, ContainsRegex("run [0-9a-f]{16} \\(controller=segfault, seed=1\\) failed: killed by signal 11 \\(SIGSEGV"));
  const auto rows = ReadSummary(dir / "out");
  ASSERT_EQ(rows.size(), 6u);
  for (const auto& row : rows) {
    const std::string how = row.at("controller");
    if (how == "holding") {
      EXPECT_EQ(row.at("status"), "complete");
      EXPECT_EQ(row.at("outcome"), "completed");
    } else {
      EXPECT_EQ(row.at("status"), "failed") << how;
      EXPECT_THAT(row.at("error"), HasSubstr(how == "segfault" ? "killed by signal 11 (SIGSEGV" : "killed by signal 6 (SIGABRT"));
      EXPECT_TRUE(row.at("outcome").empty());
      const auto manifest = nlohmann::json::parse(testing::ReadText(dir / "out/runs" / row.at("run_id") / "manifest.json"));
      EXPECT_EQ(manifest["status"], "failed");
      EXPECT_THAT(testing::TemporariesOf(dir / "out/runs" / row.at("run_id"), "trace.csv"), ::testing::IsEmpty())
          << "half-written files are removed";
      EXPECT_FALSE(fs::exists(dir / "out/runs" / row.at("run_id") / "metrics.json"));
    }
  }
  // --resume keeps the four complete runs and reruns the failed ones, which fail again.
  const auto resumed = Cli("sweep " + file.string() + " --jobs 2 --resume --out " + (dir / "out").string());
  EXPECT_EQ(resumed.exit_code, 1);
  EXPECT_THAT(resumed.output, HasSubstr("(2 already complete)"));
  EXPECT_EQ(StatusCounts(dir / "out"), (std::map<std::string, int>{{"complete", 2}, {"failed", 4}}));
}

TEST(SweepRun, ATimeLimitStopsAHungRun) {
  const auto dir = testing::FreshDir("sweep");
  const auto file = WriteSweep(dir,
      PendulumSweep("variants:\n  controller:\n    holding: {controller.type: hold_posture}\n"
                    "    hangs: {controller: {type: test_crashing_controller, test_crashing_controller: {how: hang}}}\n"
                    "time_limit: 1.5\n", 0.5, "  plugins: [" + kCrashingPlugin + "]\n"));
  const auto start = std::chrono::steady_clock::now();
  const auto result = Cli("sweep " + file.string() + " --jobs 2 --out " + (dir / "out").string());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_LT(wall, 30.0) << "the hung run was not stopped";
  const auto rows = ReadSummary(dir / "out");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].at("status"), "complete");
  EXPECT_EQ(rows[1].at("status"), "failed");
  EXPECT_EQ(rows[1].at("error"), "exceeded the time limit of 1.5 s (killed)");
}

TEST(SweepRun, ShardsMergedEqualTheWholeSweep) {
  const auto dir = testing::FreshDir("sweep");
  const auto file = WriteSweep(dir, PendulumSweep("grid:\n  plant.pendulum.push.force: [0, 20, 40]\nseeds: 2\n"));
  const std::string out = (dir / "sharded").string();
  const auto first = Cli("sweep " + file.string() + " --jobs 2 --shard 1/2 --out " + out);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_EQ(StatusCounts(dir / "sharded"), (std::map<std::string, int>{{"complete", 3}, {"missing", 3}}));
  const auto second = Cli("sweep " + file.string() + " --jobs 2 --shard 2/2 --out " + out);
  ASSERT_EQ(second.exit_code, 0) << second.output;
  // Both slices rebuilt the summary and the index through temporaries; none is left.
  EXPECT_THAT(testing::TemporariesOf(dir / "sharded", "summary.csv"), ::testing::IsEmpty());
  EXPECT_THAT(testing::TemporariesOf(dir / "sharded", "sweep.json"), ::testing::IsEmpty());
  fs::remove(dir / "sharded/summary.csv");
  const auto merged = Cli("sweep --merge " + out);
  ASSERT_EQ(merged.exit_code, 0) << merged.output;
  EXPECT_THAT(merged.output, HasSubstr("6 runs: 6 complete, 0 failed"));
  const auto whole = Cli("sweep " + file.string() + " --jobs 2 --out " + (dir / "whole").string());
  ASSERT_EQ(whole.exit_code, 0) << whole.output;
  EXPECT_EQ(testing::ReadText(dir / "sharded/summary.csv"), testing::ReadText(dir / "whole/summary.csv"));
  ExpectSameRunFolders(dir / "sharded", dir / "whole");

  // Slurm's variables choose the slice when no --shard is given.
  const auto slurm = Cli("sweep " + file.string() + " --list");
  EXPECT_EQ(slurm.exit_code, 0);
  const auto env = testing::RunCommand("SLURM_ARRAY_TASK_COUNT=3 SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_ID=2 " +
                                       std::string(COUNTERPOISE_CLI) + " sweep " + file.string() + " --out " +
                                       (dir / "slurm").string());
  EXPECT_EQ(env.exit_code, 0) << env.output;
  EXPECT_THAT(env.output, HasSubstr("slice 3/3"));
  EXPECT_EQ(StatusCounts(dir / "slurm"), (std::map<std::string, int>{{"complete", 2}, {"missing", 4}}));
}

TEST(SweepRun, AFolderIsNotReusedByAccident) {
  const auto dir = testing::FreshDir("sweep");
  const auto file = WriteSweep(dir, PendulumSweep("seeds: 2\n"));
  const std::string out = (dir / "out").string();
  ASSERT_EQ(Cli("sweep " + file.string() + " --out " + out).exit_code, 0);
  const auto again = Cli("sweep " + file.string() + " --out " + out);
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_THAT(again.output, HasSubstr("pass --resume"));
  const auto other = WriteSweep(dir, PendulumSweep("seeds: 3\n"), "other.yaml");
  const auto mixed = Cli("sweep " + other.string() + " --resume --out " + out);
  EXPECT_EQ(mixed.exit_code, 2);
  EXPECT_THAT(mixed.output, HasSubstr("holds another sweep"));
  const auto resumed = Cli("sweep " + file.string() + " --resume --out " + out);
  EXPECT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_THAT(resumed.output, HasSubstr("2/2 done, 0 failed, 0 running (2 already complete)"));
  const auto merge_missing = Cli("sweep --merge " + (dir / "nothing").string());
  EXPECT_EQ(merge_missing.exit_code, 2);
  EXPECT_THAT(merge_missing.output, HasSubstr("no sweep.json"));
}

// The acceptance test: a 24-run sweep killed with SIGKILL halfway, then resumed, ends with 24
// complete runs and the summary of an uninterrupted sweep.
TEST(SweepRun, KilledHalfwayAndResumedEqualsUninterrupted) {
  const auto dir = testing::FreshDir("sweep");
  const auto file = WriteSweep(dir, PendulumSweep(
      "grid:\n  plant.pendulum.push.force: [0, 15, 30, 45]\n  plant.pendulum.initial_angle: [0.0, 0.02]\nseeds: 3\n", 1.5));
  const fs::path out = dir / "killed";
  const pid_t pid = Spawn({"sweep", file.string(), "--jobs", "2", "--out", out.string()}, dir / "killed.log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (CountComplete(out) < 10 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  EXPECT_EQ(WaitExit(pid), 128 + SIGKILL);
  const int complete_at_kill = CountComplete(out);
  EXPECT_GE(complete_at_kill, 10);
  EXPECT_LT(complete_at_kill, 24) << "the sweep ended before it was killed";
  // Its runs die with it: nothing changes afterwards.
  std::map<std::string, std::string> statuses;
  for (const auto& item : fs::directory_iterator(out / "runs")) {
    statuses[item.path().filename().string()] = RunFolderStatus(item.path(), item.path().filename().string());
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  for (const auto& [id, status] : statuses) EXPECT_EQ(RunFolderStatus(out / "runs" / id, id), status) << id;
  // Whatever looks complete is complete; the summary is a whole file.
  for (const auto& [id, status] : statuses) {
    if (status != "complete") continue;
    for (const char* name : {"config.resolved.yaml", "trace.csv", "metrics.json"}) {
      EXPECT_TRUE(fs::is_regular_file(out / "runs" / id / name)) << id << " " << name;
    }
  }
  const auto partial = ReadSummary(out);
  EXPECT_EQ(partial.size(), 24u);

  const auto resumed = Cli("sweep " + file.string() + " --jobs 2 --resume --out " + out.string());
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_THAT(resumed.output, HasSubstr("already complete"));
  EXPECT_EQ(StatusCounts(out), (std::map<std::string, int>{{"complete", 24}}));

  const auto whole = Cli("sweep " + file.string() + " --jobs 2 --out " + (dir / "whole").string());
  ASSERT_EQ(whole.exit_code, 0) << whole.output;
  EXPECT_EQ(testing::ReadText(out / "summary.csv"), testing::ReadText(dir / "whole/summary.csv"));
  ExpectSameRunFolders(out, dir / "whole");
}

TEST(SweepRun, SigintStopsTheRunsAndResumeFinishes) {
  const auto dir = testing::FreshDir("sweep");
  const auto file = WriteSweep(dir, PendulumSweep("grid:\n  plant.pendulum.push.force: [0, 20]\nseeds: 3\n", 1.5));
  const fs::path out = dir / "out";
  const pid_t pid = Spawn({"sweep", file.string(), "--jobs", "2", "--out", out.string()}, dir / "sweep.log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (CountComplete(out) < 1 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  EXPECT_EQ(WaitExit(pid), 128 + SIGINT);
  const std::string log = testing::ReadText(dir / "sweep.log");
  EXPECT_THAT(log, HasSubstr("SIGINT"));
  const auto counts = StatusCounts(out);
  EXPECT_EQ(counts.count("running"), 0u) << "a stopped run says why it stopped:\n" << log;
  for (const auto& row : ReadSummary(out)) {
    if (row.at("status") == "failed") {
      EXPECT_THAT(row.at("error"), HasSubstr("interrupted: the sweep was stopped by SIGINT"));
    }
  }
  const auto resumed = Cli("sweep " + file.string() + " --jobs 2 --resume --out " + out.string());
  EXPECT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_EQ(StatusCounts(out), (std::map<std::string, int>{{"complete", 6}}));
}

}  // namespace
}  // namespace counterpoise

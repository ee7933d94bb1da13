// Bad input at every command (docs/errors.md): a malformed file, a wrong type, an out-of-range
// value, a missing file, an unreadable folder and an output that already holds results each end in
// exit code 2 with a message that says where and what, and leave what was there untouched.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <iterator>
#include <string>

#include "test_util.h"

namespace counterpoise {
namespace {

using ::testing::ContainsRegex;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

testing::CommandResult Cli(const std::string& args) {
  return testing::RunCommand(std::string(COUNTERPOISE_CLI) + " " + args);
}

// Expects exit code 2 and `message` (a regex) in the output.
#define EXPECT_BAD_INPUT(result, message)                    \
  do {                                                       \
    const testing::CommandResult r_ = (result);              \
    EXPECT_EQ(r_.exit_code, 2) << r_.output;                 \
    EXPECT_THAT(r_.output, ContainsRegex(message)) << r_.output; \
  } while (false)

std::string Experiment(const std::string& text) {
  const fs::path path = testing::FreshDir("input") / "exp.yaml";
  testing::WriteText(path, text);
  return path.string();
}

// A wrist log of a 1.5 kg object held still below a level sensor.
std::string StaticLog(int rows) {
  std::string text = "t,fx,fy,fz,tx,ty,tz,gx,gy,gz\n";
  for (int k = 0; k < rows; ++k) {
    text += std::to_string(0.001 * k) + ",0,0,-14.715,0,0,0,0,0,-9.81\n";
  }
  return text;
}

// A folder that every user can search, so that a command run as another user reaches its files.
fs::path SharedDir(const std::string& name) {
  const fs::path dir = testing::FreshDir(name);
  const std::size_t root = fs::path(::testing::TempDir()).lexically_normal().string().size();
  for (fs::path p = dir; p.string().size() > root; p = p.parent_path()) {
    std::error_code ec;
    fs::permissions(p, fs::perms::others_read | fs::perms::others_exec, fs::perm_options::add, ec);
  }
  return dir;
}

// Root reads any file whatever its mode, and CI runs as root: there the command runs as nobody,
// which is what makes a folder without read permission unreadable to it.
std::string AsUnprivileged(const std::string& args) {
  const std::string user = geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : "";
  return user + COUNTERPOISE_CLI + " " + args;
}

// A folder holding `file` that its owner can no longer read or search.
fs::path LockedFolderWith(const std::string& file, const std::string& content) {
  const fs::path dir = SharedDir("locked") / "locked";
  fs::create_directories(dir);
  testing::WriteText(dir / file, content);
  fs::permissions(dir, fs::perms::none);
  return dir;
}

void Unlock(const fs::path& dir) { fs::permissions(dir, fs::perms::owner_all); }

// --- run --------------------------------------------------------------------------------------

TEST(BadInput, RunRefusesMalformedYamlNamingTheLine) {
  const std::string file = Experiment("seed: 1\nplant: [pendulum\ncontroller: {type: hold_posture}\n");
  EXPECT_BAD_INPUT(Cli("run " + file), R"(exp\.yaml:[0-9]+:[0-9]+: not valid YAML: )");
}

TEST(BadInput, RunRefusesAWrongTypeNamingKeyExpectedAndFound) {
  std::string text = testing::PendulumYaml();
  text.replace(text.find("duration: "), 18, "duration: [1, 2]  ");
  EXPECT_BAD_INPUT(Cli("run " + Experiment(text)),
                   R"(exp\.yaml:2:11: duration: expected a number, found a list of 2 items)");
}

TEST(BadInput, RunRefusesAnOutOfRangeValue) {
  EXPECT_BAD_INPUT(Cli("run " + Experiment(testing::PendulumYaml()) + " --set control_rate=0"),
                   R"(--set control_rate=0: control_rate: expected a number > 0\.0 and <= 1e\+05, found '0')");
}

TEST(BadInput, RunRefusesAMissingFileAndAFolder) {
  const fs::path dir = testing::FreshDir("run");
  EXPECT_BAD_INPUT(Cli("run " + (dir / "missing.yaml").string()), R"(missing\.yaml: no such file)");
  EXPECT_BAD_INPUT(Cli("run " + dir.string()), "expected a YAML file, found a directory");
}

TEST(BadInput, RunRefusesAConfigInAnUnreadableFolder) {
  const fs::path dir = LockedFolderWith("exp.yaml", testing::PendulumYaml());
  const fs::path out = testing::FreshDir("run") / "out";
  const auto result = testing::RunCommand(AsUnprivileged("run " + (dir / "exp.yaml").string() + " --out " + out.string()));
  Unlock(dir);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("exp.yaml: cannot be read: Permission denied"));
}

TEST(BadInput, RunNeverReplacesAFolderWithoutForce) {
  const fs::path dir = testing::FreshDir("run");
  const std::string config = Experiment(testing::PendulumYaml(0.05));
  fs::create_directories(dir / "out");
  testing::WriteText(dir / "out/notes.txt", "mine");
  EXPECT_BAD_INPUT(Cli("run " + config + " --out " + (dir / "out").string()),
                   "the output folder exists and is not empty; choose another --out or pass --force");
  EXPECT_EQ(testing::ReadText(dir / "out/notes.txt"), "mine");
  // --force replaces a result folder only: a folder of other files is kept as it is.
  EXPECT_BAD_INPUT(Cli("run " + config + " --out " + (dir / "out").string() + " --force"),
                   "--force replaces only a result folder of `counterpoise run` \\(one with manifest\\.json\\)");
  EXPECT_EQ(testing::ReadText(dir / "out/notes.txt"), "mine");
}

TEST(BadInput, RunRefusesAnOutputThatIsAFileOrCannotBeCreated) {
  const fs::path dir = testing::FreshDir("run");
  const std::string config = Experiment(testing::PendulumYaml(0.05));
  testing::WriteText(dir / "file", "mine");
  EXPECT_BAD_INPUT(Cli("run " + config + " --out " + (dir / "file").string()), "expected a result folder, found a file");
  EXPECT_BAD_INPUT(Cli("run " + config + " --out " + (dir / "file/sub").string()), R"(file/sub: cannot be created: )");
  EXPECT_EQ(testing::ReadText(dir / "file"), "mine");
}

TEST(BadInput, RunRefusesAnOutputFolderItCannotWrite) {
  const fs::path dir = SharedDir("run");
  const std::string config = (dir / "exp.yaml").string();
  testing::WriteText(config, testing::PendulumYaml(0.05));
  fs::permissions(config, fs::perms::others_read, fs::perm_options::add);
  fs::create_directories(dir / "closed");
  // Readable and searchable, not writable (root writes anyway: AsUnprivileged).
  fs::permissions(dir / "closed", fs::perms::owner_read | fs::perms::owner_exec | fs::perms::others_read |
                                      fs::perms::others_exec);
  const auto result = testing::RunCommand(AsUnprivileged("run " + config + " --out " + (dir / "closed/out").string()));
  fs::permissions(dir / "closed", fs::perms::owner_all);
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("closed/out: cannot be created: Permission denied"));
  EXPECT_FALSE(fs::exists(dir / "closed/out"));
}

// --- validate ---------------------------------------------------------------------------------

TEST(BadInput, ValidateRefusesAWrongTypeInAComponentSection) {
  const std::string text = "plant:\n  type: pendulum\n  pendulum: {kp: fast}\ncontroller: {type: hold_posture}\n";
  EXPECT_BAD_INPUT(Cli("validate " + Experiment(text)),
                   R"(exp\.yaml:3:18: plant\.pendulum\.kp: expected a number, found 'fast')");
}

TEST(BadInput, ValidateRefusesATopLevelThatIsNoMap) {
  EXPECT_BAD_INPUT(Cli("validate " + Experiment("- plant\n- controller\n")),
                   R"(\(top level\): expected a map of keys, found a list of 2 items)");
}

TEST(BadInput, ValidateRefusesBinaryGarbage) {
  EXPECT_BAD_INPUT(Cli("validate " + Experiment(std::string("\x01\xff{[\x00:", 6))), R"(exp\.yaml)");
}

TEST(BadInput, ValidateRefusesAnEmptyFile) {
  EXPECT_BAD_INPUT(Cli("validate " + Experiment("")), "missing required key 'plant'");
}

TEST(BadInput, ValidateRefusesAnOutOfRangeValueInAComponent) {
  EXPECT_BAD_INPUT(Cli("validate " + Experiment(testing::PendulumYaml()) + " --set log.every=0"),
                   R"(--set log\.every=0: log\.every: expected a number >= 1\.0, found '0')");
}

// --- estimate ---------------------------------------------------------------------------------

class EstimateBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::FreshDir("estimate");
    testing::WriteText(dir_ / "in.csv", StaticLog(20));
  }
  testing::CommandResult Estimate(const std::string& args) {
    return Cli("estimate --estimator static_wrench --set static_wrench.tool.source=none " + args);
  }
  std::string In() const { return (dir_ / "in.csv").string(); }
  std::string Out() const { return (dir_ / "out.csv").string(); }
  fs::path dir_;
};

TEST_F(EstimateBadInput, AMalformedRowNamesTheRow) {
  testing::WriteText(dir_ / "in.csv", StaticLog(3) + "0.5,1,2\n");
  EXPECT_BAD_INPUT(Estimate("--log " + In() + " --out " + Out()),
                   R"(in\.csv:5: expected 10 cells as in the header, found 3)");
  EXPECT_FALSE(fs::exists(Out()));
}

TEST_F(EstimateBadInput, AWrongTypeNamesRowAndColumn) {
  testing::WriteText(dir_ / "in.csv", StaticLog(2) + "0.5,heavy,0,-14.7,0,0,0,0,0,-9.81\n");
  EXPECT_BAD_INPUT(Estimate("--log " + In() + " --out " + Out()),
                   R"(in\.csv:4: column 2 \(fx\): expected a number or nan, found 'heavy')");
}

TEST_F(EstimateBadInput, AnOutOfRangeKey) {
  EXPECT_BAD_INPUT(Estimate("--set static_wrench.filter_window=0 --log " + In() + " --out " + Out()),
                   R"(--set static_wrench\.filter_window=0: estimator\.static_wrench\.filter_window: expected)");
}

TEST_F(EstimateBadInput, AMissingLogAndAFolderAsLog) {
  EXPECT_BAD_INPUT(Estimate("--log " + (dir_ / "none.csv").string() + " --out " + Out()),
                   R"(none\.csv: no such file \(expected a wrist log as CSV\))");
  EXPECT_BAD_INPUT(Estimate("--log " + dir_.string() + " --out " + Out()),
                   "expected a wrist log as a CSV file, found a folder");
}

TEST_F(EstimateBadInput, ALogInAnUnreadableFolder) {
  const fs::path locked = LockedFolderWith("in.csv", StaticLog(5));
  const auto result = testing::RunCommand(
      AsUnprivileged("estimate --estimator none --log " + (locked / "in.csv").string() + " --out " +
                     (dir_ / "out.csv").string()));
  Unlock(locked);
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("in.csv: cannot be read"));
}

TEST_F(EstimateBadInput, NeverReplacesAnOutputWithoutForce) {
  testing::WriteText(Out(), "mine");
  EXPECT_BAD_INPUT(Estimate("--log " + In() + " --out " + Out()),
                   "out\\.csv: the file exists; choose another --out or pass --force to replace it");
  EXPECT_EQ(testing::ReadText(Out()), "mine");
  const auto forced = Estimate("--log " + In() + " --out " + Out() + " --force");
  EXPECT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_THAT(testing::ReadText(Out()), HasSubstr("t,mass,com_x,com_y,com_z,valid\n"));
  EXPECT_THAT(testing::TemporariesOf(dir_, "out.csv"), ::testing::IsEmpty());
}

TEST_F(EstimateBadInput, NeverOverwritesItsOwnLog) {
  const std::string before = testing::ReadText(In());
  EXPECT_BAD_INPUT(Estimate("--log " + In() + " --out " + (dir_ / "." / "in.csv").string() + " --force"),
                   "it is the --log being read");
  EXPECT_EQ(testing::ReadText(In()), before);
}

TEST_F(EstimateBadInput, AnOutputInAMissingFolderOrAFolderAsOutput) {
  EXPECT_BAD_INPUT(Estimate("--log " + In() + " --out " + (dir_ / "no/out.csv").string()),
                   "the folder .*/no does not exist");
  EXPECT_BAD_INPUT(Estimate("--log " + In() + " --out " + dir_.string()), "expected a CSV file to write, found a folder");
}

TEST_F(EstimateBadInput, AnUnknownEstimator) {
  EXPECT_BAD_INPUT(Cli("estimate --estimator static_wrenc --log " + In() + " --out " + Out()),
                   "no estimator type 'static_wrenc' is registered; registered: ");
}

// --- evaluate-estimators ----------------------------------------------------------------------
// Each of these fails before the first scenario is simulated.

TEST(BadInput, EvaluateEstimatorsRefusesUnknownNamesAndKeysBeforeSimulating) {
  const fs::path dir = testing::FreshDir("evaluate");
  const std::string out = " --out " + (dir / "out").string();
  EXPECT_BAD_INPUT(Cli("evaluate-estimators static_wrenc" + out), "static_wrenc");
  EXPECT_BAD_INPUT(Cli("evaluate-estimators static_wrench --scenarios static_2kg,nope" + out),
                   "--scenarios: no scenario named 'nope'");
  EXPECT_BAD_INPUT(Cli("evaluate-estimators static_wrench --set static_wrench.filter_window=-3" + out),
                   R"(--set static_wrench\.filter_window=-3: estimator\.static_wrench\.filter_window: expected)");
  EXPECT_BAD_INPUT(Cli("evaluate-estimators static_wrench --set static_wrench.filter_window=many" + out),
                   "expected an integer, found 'many'");
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(BadInput, EvaluateEstimatorsReadsTheScenarioFileStrictly) {
  const fs::path dir = testing::FreshDir("evaluate");
  const std::string out = " --out " + (dir / "out").string();
  const std::string base =
      "experiment:\n"
      "  plant: {type: pendulum}\n"
      "  controller: {type: hold_posture}\n"
      "simulations:\n"
      "  - name: still\n";
  auto evaluate = [&](const std::string& text) {
    testing::WriteText(dir / "scenarios.yaml", text);
    return Cli("evaluate-estimators static_wrench --scenario-file " + (dir / "scenarios.yaml").string() + out);
  };
  EXPECT_BAD_INPUT(Cli("evaluate-estimators static_wrench --scenario-file " + (dir / "none.yaml").string() + out),
                   R"(none\.yaml: no such file)");
  EXPECT_BAD_INPUT(evaluate(base + "    cases: [{name: a, eval_from: 1, eval_to: 0.5}]\n"),
                   R"(scenarios\.yaml:6:[0-9]+: simulations\[0\]\.cases\[0\]\.eval_to: expected a time after eval_from)");
  EXPECT_BAD_INPUT(evaluate(base + "    cases: [{name: a, eval_to: 1}, {name: a, eval_to: 2}]\n"),
                   R"(simulations\[0\]\.cases\[1\]\.name: expected a case name used once, found 'a' again)");
  EXPECT_BAD_INPUT(evaluate(base + "    cases: [{name: a, eval_to: 1}]\n    experiment: {duration: -1}\n"),
                   R"(scenarios\.yaml:7:[0-9]+: duration: expected)");
  EXPECT_BAD_INPUT(evaluate(base + "    cases: [{name: a, eval_to: 1}]\nsimulation: []\n"),
                   R"(scenarios\.yaml:7:[0-9]+: .*simulation)");
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(BadInput, EvaluateEstimatorsNeverReplacesAFolderWithoutForce) {
  const fs::path dir = testing::FreshDir("evaluate");
  testing::WriteText(dir / "file", "mine");
  EXPECT_BAD_INPUT(Cli("evaluate-estimators static_wrench --out " + (dir / "file").string()),
                   "expected a folder, found a file");
  fs::create_directories(dir / "out");
  testing::WriteText(dir / "out/notes.txt", "mine");
  EXPECT_BAD_INPUT(Cli("evaluate-estimators static_wrench --out " + (dir / "out").string()),
                   "the folder exists and is not empty; choose another --out or pass --force");
  EXPECT_BAD_INPUT(Cli("evaluate-estimators static_wrench --force --out " + (dir / "out").string()),
                   "--force replaces only an earlier evaluate-estimators folder");
  EXPECT_EQ(testing::ReadText(dir / "out/notes.txt"), "mine");
  EXPECT_BAD_INPUT(Cli("evaluate-estimators static_wrench --out " + (dir / "file/sub").string()),
                   "file/sub: cannot be created: ");
}

// --- model ------------------------------------------------------------------------------------

TEST(BadInput, ModelRefusesAMalformedUrdfNamingLineAndColumn) {
  const fs::path dir = testing::FreshDir("model");
  // Named like the built-in model, so that its description is found and the URDF is what fails.
  testing::WriteText(dir / "mahru.urdf", "<robot name=\"m\">\n  <link name=\"a\">\n</robot>\n");
  EXPECT_BAD_INPUT(Cli("model " + (dir / "mahru.urdf").string()), R"(mahru\.urdf:[0-9]+:[0-9]+: not valid XML: )");
}

TEST(BadInput, ModelRefusesAWrongTypeInADescription) {
  const fs::path dir = testing::FreshDir("model");
  std::string text = testing::ReadText(testing::SourcePath("plants/models/mahru.yaml"));
  text.replace(text.find("pelvis_link: pelvis"), 19, "pelvis_link: [pelvis]");
  text.replace(text.find("urdf: mahru.urdf"), 16, "urdf: " + testing::SourcePath("plants/models/mahru.urdf"));
  testing::WriteText(dir / "robot.yaml", text);
  EXPECT_BAD_INPUT(Cli("model " + (dir / "robot.yaml").string()),
                   R"(robot\.yaml:3:14: pelvis_link: expected a string, found a list of 1 items)");
}

TEST(BadInput, ModelRefusesAnAngleOutsideTheJointLimits) {
  EXPECT_BAD_INPUT(Cli("model mahru --q l_knee=7"),
                   R"(--q l_knee=7: expected an angle within the URDF limits of 'l_knee' \[)");
  EXPECT_BAD_INPUT(Cli("model mahru --q l_knee=bent"), "expected a finite angle in radians, found 'bent'");
}

TEST(BadInput, ModelRefusesMissingFilesAndUnknownNames) {
  EXPECT_BAD_INPUT(Cli("model /nonexistent/robot.urdf"), R"(/nonexistent/robot\.urdf: no such file \(expected a URDF\))");
  EXPECT_BAD_INPUT(Cli("model /nonexistent/robot.yaml"), R"(/nonexistent/robot\.yaml: no such file)");
  EXPECT_BAD_INPUT(Cli("model mahr"), "model 'mahr': expected a built-in model");
}

TEST(BadInput, ModelRefusesAUrdfInAnUnreadableFolder) {
  const fs::path locked =
      LockedFolderWith("mahru.urdf", testing::ReadText(testing::SourcePath("plants/models/mahru.urdf")));
  const auto result = testing::RunCommand(AsUnprivileged("model " + (locked / "mahru.urdf").string()));
  Unlock(locked);
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("mahru.urdf: cannot be read: Permission denied"));
}

// --- URDF loading, through an experiment ------------------------------------------------------

TEST(BadInput, UrdfWithNonFiniteOrUnphysicalNumbersIsRefusedWithItsLine) {
  const fs::path dir = testing::FreshDir("urdf");
  std::string urdf = testing::ReadText(testing::SourcePath("plants/models/mahru.urdf"));
  const auto at = urdf.find("<origin xyz=\"0 0 -0.32\"");
  ASSERT_NE(at, std::string::npos);
  urdf.replace(at, 23, "<origin xyz=\"0 0 1e999\"");
  testing::WriteText(dir / "mahru.urdf", urdf);
  const std::string text = "plant:\n  type: simbody_humanoid\n  simbody_humanoid: {model: " +
                           (dir / "mahru.urdf").string() + "}\ncontroller: {type: hold_posture}\n";
  EXPECT_BAD_INPUT(Cli("validate " + Experiment(text)), R"(mahru\.urdf(:[0-9]+:[0-9]+)?: (joint '[a-z_]+'|not a valid URDF))");
}

// --- plot -------------------------------------------------------------------------------------

// The files `plot` reads before it starts the plot script, for a run that completed.
fs::path FakeRun(const std::string& manifest) {
  const fs::path run = SharedDir("plot") / "run";
  fs::create_directories(run);
  testing::WriteText(run / "trace.csv", "t,true_com_y\n0,0\n0.1,0\n");
  testing::WriteText(run / "manifest.json", manifest);
  return run;
}

TEST(BadInput, PlotRefusesAMalformedManifest) {
  const fs::path run = FakeRun("{\"status\": \"complete\",");
  EXPECT_BAD_INPUT(Cli("plot " + run.string()), R"(manifest\.json: not valid JSON)");
}

TEST(BadInput, PlotRefusesAResolvedConfigOfAnotherShape) {
  const fs::path run = FakeRun("{\"status\": \"complete\"}");
  testing::WriteText(run / "config.resolved.yaml", "estimator: 3\n");
  EXPECT_BAD_INPUT(Cli("plot " + run.string()),
                   R"(config\.resolved\.yaml: expected the resolved config that `counterpoise run` writes)");
  testing::WriteText(run / "config.resolved.yaml", "plant: {type: [x]\n");
  EXPECT_BAD_INPUT(Cli("plot " + run.string()), R"(config\.resolved\.yaml: not valid YAML)");
}

TEST(BadInput, PlotRefusesAnOutOfRangeResolution) {
  const fs::path run = FakeRun("{\"status\": \"complete\"}");
  EXPECT_BAD_INPUT(Cli("plot " + run.string() + " --dpi 5"), R"(--dpi: Value 5 not in range 20)");
  EXPECT_BAD_INPUT(Cli("plot " + run.string() + " --dpi sharp"), R"(--dpi)");
}

TEST(BadInput, PlotReportsWhatThePlotScriptRefusesAsBadInput) {
  if (testing::RunCommand("/usr/bin/python3 -c 'import matplotlib'").exit_code != 0) {
    GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib (scripts/install-deps installs it)";
  }
  const fs::path run = FakeRun("{\"status\": \"complete\"}");
  testing::WriteText(run / "trace.csv", "t,other\n0,1\n0.1,1\n");
  EXPECT_BAD_INPUT(Cli("plot " + run.string()), R"(trace\.csv: none of the columns zmp_x, )");
}

TEST(BadInput, PlotRefusesAnUnreadableFolder) {
  const fs::path run = FakeRun("{\"status\": \"complete\"}");
  fs::permissions(run, fs::perms::none);
  const auto result = testing::RunCommand(AsUnprivileged("plot " + run.string()));
  Unlock(run);
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("cannot be read: Permission denied"));
}

// --- sweep ------------------------------------------------------------------------------------
// Its own checks are tested in sweep_test.cpp; here the same kinds of bad input as every command.

TEST(BadInput, SweepRefusesMalformedFilesWrongTypesAndAFolderOfOtherFiles) {
  const fs::path dir = testing::FreshDir("sweep");
  const std::string base = "base: " + testing::SourcePath("experiments/examples/pendulum.yaml") + "\n";
  testing::WriteText(dir / "malformed.yaml", base + "grid: {duration: [0.1\n");
  EXPECT_BAD_INPUT(Cli("sweep " + (dir / "malformed.yaml").string() + " --list"),
                   R"(malformed\.yaml:[0-9]+:[0-9]+: not valid YAML)");
  testing::WriteText(dir / "type.yaml", base + "grid: {duration: fast}\n");
  EXPECT_BAD_INPUT(Cli("sweep " + (dir / "type.yaml").string() + " --list"), R"(type\.yaml:2:18: grid\.duration: expected)");
  EXPECT_BAD_INPUT(Cli("sweep " + (dir / "missing.yaml").string()), R"(missing\.yaml: no such file)");
  testing::WriteText(dir / "ok.yaml", base + "grid: {duration: [0.05]}\n");
  fs::create_directories(dir / "out");
  testing::WriteText(dir / "out/notes.txt", "mine");
  EXPECT_BAD_INPUT(Cli("sweep " + (dir / "ok.yaml").string() + " --out " + (dir / "out").string()), "out: ");
  EXPECT_EQ(testing::ReadText(dir / "out/notes.txt"), "mine");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "out"), fs::directory_iterator()), 1);
}

// --- plugin loading ---------------------------------------------------------------------------

TEST(BadInput, PluginThatIsAnEmptyFileOrAMissingFolder) {
  const fs::path dir = testing::FreshDir("plugins");
  testing::WriteText(dir / "empty.so", "");
  EXPECT_BAD_INPUT(testing::RunCommand("COUNTERPOISE_PLUGIN_PATH=" + dir.string() + " " + COUNTERPOISE_CLI + " plugins"),
                   R"(plugin .*empty\.so refused: dlopen failed: )");
  EXPECT_BAD_INPUT(testing::RunCommand("COUNTERPOISE_PLUGIN_PATH=" + (dir / "empty.so").string() + " " +
                                       COUNTERPOISE_CLI + " plugins"),
                   "COUNTERPOISE_PLUGIN_PATH: .*empty\\.so: is not a directory: expected a directory of \\*\\.so "
                   "plugins, found a regular file");
  EXPECT_BAD_INPUT(Cli("validate " + Experiment("plugins: " + (dir / "empty.so").string() + "\n" + testing::PendulumYaml())),
                   R"(exp\.yaml:1:10: plugins: expected a list, found ')");
  EXPECT_BAD_INPUT(Cli("validate " + Experiment("plugins: [missing.so]\n" + testing::PendulumYaml())),
                   R"(exp\.yaml:1:11: plugins\[0\]: plugin .*missing\.so refused: no such file)");
}

// Root reads any folder: as nobody (AsUnprivileged), a folder without permissions cannot be read,
// and the message says so rather than "no such file".
TEST(BadInput, PluginsInAFolderThatCannotBeRead) {
  const fs::path locked = LockedFolderWith("good.so", testing::ReadText(std::string(COUNTERPOISE_TEST_PLUGIN_DIR) +
                                                                       "/good_plugin.so"));
  const auto listed = testing::RunCommand("COUNTERPOISE_PLUGIN_PATH=" + locked.string() + " " + AsUnprivileged("plugins"));
  const fs::path shared = SharedDir("input");
  testing::WriteText(shared / "exp.yaml", "plugins: [" + (locked / "good.so").string() + "]\n" + testing::PendulumYaml());
  fs::permissions(shared / "exp.yaml", fs::perms::others_read, fs::perm_options::add);
  const auto named = testing::RunCommand(AsUnprivileged("validate " + (shared / "exp.yaml").string()));
  Unlock(locked);
  EXPECT_EQ(listed.exit_code, 2) << listed.output;
  EXPECT_THAT(listed.output, HasSubstr("COUNTERPOISE_PLUGIN_PATH: " + locked.string() + ": cannot be read: Permission denied"));
  EXPECT_EQ(named.exit_code, 2) << named.output;
  EXPECT_THAT(named.output, HasSubstr("plugin " + (locked / "good.so").string() + " refused: cannot be read: Permission denied"));
  EXPECT_THAT(named.output, ::testing::Not(HasSubstr("no such file")));
}

TEST(BadInput, APluginFileThatCannotBeRead) {
  const fs::path dir = SharedDir("plugins");
  fs::copy_file(std::string(COUNTERPOISE_TEST_PLUGIN_DIR) + "/good_plugin.so", dir / "good.so");
  fs::permissions(dir / "good.so", fs::perms::none);
  testing::WriteText(dir / "exp.yaml", "plugins: [" + (dir / "good.so").string() + "]\n" + testing::PendulumYaml());
  fs::permissions(dir / "exp.yaml", fs::perms::others_read, fs::perm_options::add);
  const auto result = testing::RunCommand(AsUnprivileged("validate " + (dir / "exp.yaml").string()));
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("plugin " + (dir / "good.so").string() + " refused: cannot be read: Permission denied"));
}

}  // namespace
}  // namespace counterpoise

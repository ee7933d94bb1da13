// `counterpoise estimate | evaluate-estimators`: payload estimators on recorded logs, and every
// estimator through the same scenarios on the simulated robot.
#include <algorithm>
#include <any>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <list>
#include <map>
#include <set>
#include <sstream>

#include "core/cli/commands.h"
#include "core/experiment/estimator_log.h"
#include "core/experiment/experiment.h"
#include "core/experiment/log_estimation.h"
#include "core/framework/install_layout.h"
#include "core/framework/registry.h"
#include "core/experiment/runner.h"
#include "core/model/payload_math.h"

namespace counterpoise::cli {
namespace {


// Where `estimate` writes: refused before any work if it would replace a file unasked, overwrite
// its own input, or land in a folder that is not there.
void CheckEstimateOutput(const std::filesystem::path& out, const std::filesystem::path& log, bool force) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(out, ec);
  if (status.type() == fs::file_type::directory) {
    throw InputError("--out " + out.string() + ": expected a CSV file to write, found a folder");
  }
  if (fs::exists(status)) {
    if (fs::equivalent(out, log, ec)) {
      throw InputError("--out " + out.string() + ": it is the --log being read; choose another file");
    }
    if (!force) {
      throw InputError("--out " + out.string() + ": the file exists; choose another --out or pass --force to replace it");
    }
  }
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec)) {
    throw InputError("--out " + out.string() + ": the folder " + parent.string() + " does not exist");
  }
}

// The folder of `evaluate-estimators`: created, or reused only when asked and when it is one.
void PrepareEvaluateFolder(const std::filesystem::path& out, bool force) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(out, ec);
  if (fs::exists(status)) {
    if (!fs::is_directory(status)) throw InputError("--out " + out.string() + ": expected a folder, found a file");
    const bool empty = fs::is_empty(out, ec);
    if (ec) throw InputError("--out " + out.string() + ": cannot be read: " + ec.message());
    if (!empty) {
      if (!force) {
        throw InputError("--out " + out.string() +
                         ": the folder exists and is not empty; choose another --out or pass --force to "
                         "replace its scenario runs and estimators.csv");
      }
      if (!fs::exists(out / "estimators.csv", ec) && !fs::exists(out / "scenarios", ec)) {
        throw InputError("--out " + out.string() +
                         ": --force replaces only an earlier evaluate-estimators folder (estimators.csv, "
                         "scenarios/), and this one has neither; choose another --out");
      }
    }
  }
  fs::create_directories(out, ec);
  if (ec) throw InputError("--out " + out.string() + ": cannot be created: " + ec.message());
}

std::string FormatNumber(double v, int precision) {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return "never";
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}

// --- Scenarios -----------------------------------------------------------------------------------
// The scenarios come from a file (experiments/estimators/scenarios.yaml by default): the plant,
// its model and the joints that move are the file's, not this command's.

// One row of the table: a time window of a simulation, scored against the truth.
struct Case {
  std::string name;
  double replay_from = 0.0;  // the estimator starts here, fresh
  double eval_from = 0.0, eval_to = 0.0;
  double change = -1.0;      // a load change (end of its transfer) to time convergence from
  bool full_com = false;     // the whole CoM, or only its part perpendicular to gravity
  bool observed_com = false; // only the CoM axes the estimate says it observed (none: infinite)

  template <class A>
  void Visit(A& a) {
    a("name", name, Doc("the case's name, a row of the table").Required());
    a("replay_from", replay_from, Doc("the estimator starts here, fresh [s]").Min(0));
    a("eval_from", eval_from, Doc("start of the window scored [s]").Min(0));
    a("eval_to", eval_to, Doc("end of the window scored [s]").Required());
    a("change", change, Doc("end of a load change's transfer, to time convergence from; -1: none [s]").Min(-1));
    a("full_com", full_com, Doc("score the whole CoM, not only its part perpendicular to gravity"));
    a("observed_com", observed_com,
      Doc("score only the CoM axes the estimate marks observed (an estimate observing none scores infinite)"));
    a.Check(eval_to > eval_from, "eval_to", "a time after eval_from");
    a.Check(eval_from >= replay_from, "eval_from", "a time at or after replay_from");
  }
};

struct Simulation {
  std::string name;
  std::map<std::string, std::string> estimator_keys;  // applied where an estimator has the key
  std::vector<Case> cases;
  ExperimentConfig experiment;

  template <class A>
  void Visit(A& a) {
    a("name", name, Doc("the simulation's name (its run folder under scenarios/)").Required());
    a("estimator_keys", estimator_keys, Doc("estimator keys set where an estimator has them, e.g. tool.tare_duration or estimate_inertia"));
    a("cases", cases, Doc("the windows of this simulation to score").Required());
  }
};

// A recording made from first principles (core/model/payload_math.h, MakeStaticPoseLog), scored
// over its last pose: the mass, and the CoM on the axes the estimate says it observed. Every
// estimator gets tool.source: none (the log is the object's alone) and, where it has the key,
// estimate_bias: true.
struct Recording {
  std::string name;
  StaticPoseLogSpec log;

  template <class A>
  void Visit(A& a) {
    a("name", name, Doc("the recording's name, a row of the table").Required());
    a("log", log, Doc("how the recording is made"));
  }
};

// A map laid over another: maps merged key by key, anything else replaced. The nodes keep their
// place in the file for messages. Neither input changes: assigning to a yaml-cpp node that refers
// to another node would rewrite that one, so nodes are only ever constructed here.
YAML::Node Merge(const YAML::Node& base, const YAML::Node& over) {
  if (!base.IsMap() || !over.IsMap()) return over;
  std::list<std::pair<std::string, YAML::Node>> items;
  for (const auto& item : base) items.emplace_back(item.first.Scalar(), item.second);
  for (const auto& item : over) {
    const std::string key = item.first.Scalar();
    auto at = std::find_if(items.begin(), items.end(), [&](const auto& i) { return i.first == key; });
    if (at == items.end()) {
      items.emplace_back(key, item.second);
    } else {
      items.emplace(at, key, Merge(at->second, item.second));
      items.erase(at);
    }
  }
  YAML::Node merged(YAML::NodeType::Map);
  for (const auto& [key, node] : items) merged.force_insert(key, node);
  return merged;
}

struct ScenarioFile {
  std::vector<Simulation> simulations;
  std::vector<Recording> recordings;
};

ScenarioFile ReadScenarios(const std::string& path) {
  const YAML::Node root = LoadYamlFile(path);
  const ConfigSource source(path, std::filesystem::path(path).parent_path());
  ConfigReader top(source, root, "");
  top.Claim("experiment");
  top.Claim("simulations");
  top.Claim("recordings");
  top.Finish();
  ScenarioFile file;
  const YAML::Node recordings = Lookup(root, "recordings");
  if (recordings.IsDefined()) {
    if (!recordings.IsSequence()) top.Fail("recordings", recordings, "a list of recordings", detail::DescribeNode(recordings));
    for (std::size_t i = 0; i < recordings.size(); ++i) {
      const std::string key = "recordings[" + std::to_string(i) + "]";
      Recording rec;
      ConfigReader reader(source, recordings[i], key);
      rec.Visit(reader);
      reader.Finish();
      file.recordings.push_back(std::move(rec));
    }
  }
  const YAML::Node base = Lookup(root, "experiment");
  if (!base.IsMap()) top.Fail("experiment", base, "a map: the experiment every simulation shares", detail::DescribeNode(base));
  const YAML::Node list = Lookup(root, "simulations");
  if (!list.IsSequence() || list.size() == 0) {
    top.Fail("simulations", list, "a list of simulations", detail::DescribeNode(list));
  }
  std::vector<Simulation> simulations;
  std::set<std::string> names;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string key = "simulations[" + std::to_string(i) + "]";
    const YAML::Node node = list[i];
    if (!node.IsMap()) top.Fail(key, node, "a map with name, experiment and cases", detail::DescribeNode(node));
    Simulation sim;
    ConfigReader reader(source, node, key);
    sim.Visit(reader);
    reader.Claim("experiment");
    reader.Finish();
    for (std::size_t c = 0; c < sim.cases.size(); ++c) {
      if (!names.insert(sim.cases[c].name).second) {
        reader.Fail(key + ".cases[" + std::to_string(c) + "].name", node["cases"][c]["name"], "a case name used once",
                    "'" + sim.cases[c].name + "' again");
      }
    }
    const YAML::Node own = Lookup(node, "experiment");
    sim.experiment = ReadExperiment(own.IsDefined() ? Merge(base, own) : base, source);
    simulations.push_back(std::move(sim));
  }
  for (const Recording& rec : file.recordings) {
    if (!names.insert(rec.name).second) {
      top.Fail("recordings", recordings, "a scenario name used once", "'" + rec.name + "' again");
    }
  }
  file.simulations = std::move(simulations);
  return file;
}

std::string DefaultScenarioFile() {
  return (DataDir() / "experiments" / "estimators" / "scenarios.yaml").string();
}

struct Score {
  double mass_error_pct = NAN;   // max over the window, relative to the true mass
  double mass_error_kg = NAN;    // max over the window, absolute
  double com_error_mm = NAN;     // max over the window
  double converge_s = NAN;       // after the change; inf if never
  double update_us = NAN;        // mean per sample
};

Score ScoreCase(const Case& c, const std::vector<WristSample>& samples, const ReplayResult& replay,
                const PayloadTruth& truth) {
  Score score;
  score.update_us = replay.mean_update_us;
  double max_kg = 0, max_pct = 0, max_com = 0;
  bool any = false;
  std::size_t si = 0;
  for (const auto& te : replay.estimates) {
    while (si < samples.size() && samples[si].t < te.t) ++si;
    if (te.t < c.eval_from || te.t > c.eval_to) continue;
    const GroundTruth gt = truth.At(te.t);
    const double err = te.estimate.valid ? std::abs(te.estimate.mass - gt.hands.front().payload_mass) : INFINITY;
    max_kg = std::max(max_kg, err);
    if (gt.hands.front().payload_mass > 0) max_pct = std::max(max_pct, 100.0 * err / gt.hands.front().payload_mass);
    if (gt.hands.front().payload_mass > 0 && c.observed_com) {
      const Eigen::Vector3d d = te.estimate.com - gt.hands.front().payload_com;
      double sq = 0;
      for (int i = 0; i < 3; ++i) sq += te.estimate.com_observed[i] ? d[i] * d[i] : 0.0;
      const bool none = te.estimate.com_observed.sum() == 0;
      max_com = std::max(max_com, te.estimate.valid && !none ? 1000.0 * std::sqrt(sq) : INFINITY);
    } else if (gt.hands.front().payload_mass > 0) {
      Eigen::Vector3d d = te.estimate.com - gt.hands.front().payload_com;
      if (!c.full_com && si < samples.size()) {
        const Eigen::Vector3d down = samples[si].gravity.normalized();
        d -= down * down.dot(d);
      }
      max_com = std::max(max_com, te.estimate.valid ? 1000.0 * d.norm() : INFINITY);
    }
    any = true;
  }
  if (any) {
    score.mass_error_kg = max_kg;
    if (truth.At(c.eval_from).hands.front().payload_mass > 0) {
      score.mass_error_pct = max_pct;
      score.com_error_mm = max_com;
    }
  }
  if (c.change >= 0) {
    // The mass held after the change: the truth once the window to score has begun.
    const double m_new = truth.At(c.eval_from).hands.front().payload_mass;
    const double tol = m_new > 0 ? 0.02 * m_new : 0.02;
    double last_bad = c.change;
    bool seen = false;
    for (const auto& te : replay.estimates) {
      if (te.t < c.change || te.t > c.eval_to) continue;
      seen = true;
      const bool ok = te.estimate.valid && std::abs(te.estimate.mass - m_new) <= tol;
      if (!ok) last_bad = te.t;
    }
    score.converge_s = !seen || last_bad >= c.eval_to - 1e-9 ? INFINITY : last_bad - c.change;
  }
  return score;
}

struct EvaluateOptions {
  std::vector<std::string> estimators;
  std::vector<std::string> overrides;
  std::vector<std::string> only;
  std::string scenario_file = DefaultScenarioFile();
  std::string out_dir = "results/evaluate-estimators";
  bool force = false;
};

int EvaluateEstimators(const EvaluateOptions& o) {
  const auto& registry = GetRegistry<PayloadEstimator>();
  for (const auto& name : o.estimators) registry.Get(name);  // unknown names fail before any run
  const ScenarioFile file = ReadScenarios(o.scenario_file);
  const std::vector<Simulation>& simulations = file.simulations;
  std::vector<Case> all_cases;
  for (const auto& sim : simulations) all_cases.insert(all_cases.end(), sim.cases.begin(), sim.cases.end());
  for (const auto& rec : file.recordings) {
    Case c;
    c.name = rec.name;
    c.eval_from = (rec.log.poses - 1) * rec.log.pose_time;
    c.eval_to = rec.log.poses * rec.log.pose_time;
    c.observed_com = true;
    all_cases.push_back(c);
  }
  std::set<std::string> wanted(o.only.begin(), o.only.end());
  for (const auto& name : wanted) {
    bool known = false;
    for (const auto& c : all_cases) known |= c.name == name;
    if (!known) throw InputError("--scenarios: no scenario named '" + name + "' in " + o.scenario_file);
  }
  // Every estimator's keys are checked before the first simulation, which takes seconds.
  for (const auto& name : o.estimators) ReadEstimatorConfig(name, o.overrides, {});
  const std::filesystem::path out(o.out_dir);
  PrepareEvaluateFolder(out, o.force);

  struct Row {
    std::string scenario, estimator;
    Score score;
  };
  std::vector<Row> rows;
  for (const Simulation& sim : simulations) {
    std::vector<Case> cases;
    for (const auto& c : sim.cases) {
      if (wanted.empty() || wanted.count(c.name)) cases.push_back(c);
    }
    if (cases.empty()) continue;
    std::cerr << "counterpoise: simulating scenario " << sim.name << "\n";
    RunOptions run;
    run.out_dir = out / "scenarios" / sim.name;
    run.force = true;
    run.command_line = "evaluate-estimators";
    const RunSummary summary = RunExperiment(sim.experiment, run);
    if (summary.exit_code() != 0 || summary.outcome != Outcome::kCompleted) {
      throw RunError("scenario " + sim.name + " did not complete: " + summary.message);
    }
    const Components components = BuildComponents(sim.experiment);
    const PlantInfo& info = components.plant->info();
    if (info.wrist_sensors.empty()) {
      throw InputError(o.scenario_file + ": simulation " + sim.name + ": expected a plant with a wrist sensor, found " +
                       sim.experiment.plant.type + " with none");
    }
    const WristLog log = ReadWristLog((run.out_dir / (info.wrist_sensors.front() + ".csv")).string(), false);
    const PayloadTruth truth = ReadPayloadTruth((run.out_dir / "trace.csv").string());
    for (const auto& name : o.estimators) {
      const auto estimator = BuildEstimator(name, o.overrides, sim.estimator_keys, &info);
      for (const Case& c : cases) {
        const ReplayResult replay = ReplayWristLog(*estimator, log.samples, &truth, c.replay_from);
        rows.push_back({c.name, name, ScoreCase(c, log.samples, replay, truth)});
      }
    }
  }

  for (const Recording& rec : file.recordings) {
    if (!wanted.empty() && !wanted.count(rec.name)) continue;
    std::cerr << "counterpoise: making recording " << rec.name << "\n";
    const std::vector<WristSample> samples = MakeStaticPoseLog(rec.log);
    PayloadTruth truth;
    truth.t = {samples.front().t};
    truth.mass = {rec.log.mass};
    truth.com = {rec.log.com};
    const auto at = std::find_if(all_cases.begin(), all_cases.end(), [&](const Case& c) { return c.name == rec.name; });
    const std::map<std::string, std::string> keys = {{"estimate_bias", "true"}, {"tool.source", "none"}};
    for (const auto& name : o.estimators) {
      const auto estimator = BuildEstimator(name, o.overrides, keys, nullptr);
      const ReplayResult replay = ReplayWristLog(*estimator, samples, &truth);
      rows.push_back({rec.name, name, ScoreCase(*at, samples, replay, truth)});
    }
  }

  // The table, scenario-major, and the same as CSV.
  std::vector<Row> ordered;
  for (const auto& c : all_cases) {
    for (const auto& name : o.estimators) {
      for (const auto& r : rows) {
        if (r.scenario == c.name && r.estimator == name) ordered.push_back(r);
      }
    }
  }
  const std::filesystem::path csv_path = out / "estimators.csv";
  std::ofstream csv(csv_path);
  csv << "scenario,estimator,mass_error_pct,mass_error_kg,com_error_mm,converge_s,update_us\n";
  std::cout << std::left << std::setw(20) << "scenario" << std::setw(18) << "estimator" << std::right
            << std::setw(12) << "mass err %" << std::setw(12) << "mass err kg" << std::setw(12) << "CoM err mm"
            << std::setw(13) << "converge s" << std::setw(12) << "update us" << "\n";
  for (const auto& r : ordered) {
    const Score& s = r.score;
    std::cout << std::left << std::setw(20) << r.scenario << std::setw(18) << r.estimator << std::right
              << std::setw(12) << FormatNumber(s.mass_error_pct, 2) << std::setw(12)
              << FormatNumber(s.mass_error_kg, 4) << std::setw(12) << FormatNumber(s.com_error_mm, 2)
              << std::setw(13) << FormatNumber(s.converge_s, 3) << std::setw(12) << FormatNumber(s.update_us, 2)
              << "\n";
    auto cell = [](double v) {
      std::ostringstream t;
      t << std::setprecision(8) << v;
      return t.str();
    };
    csv << r.scenario << ',' << r.estimator << ',' << cell(s.mass_error_pct) << ',' << cell(s.mass_error_kg) << ','
        << cell(s.com_error_mm) << ',' << cell(s.converge_s) << ',' << cell(s.update_us) << '\n';
  }
  csv.close();
  if (!csv) throw InputError(csv_path.string() + ": cannot be written");
  std::cerr << "counterpoise: table written to " << csv_path.string() << "\n";
  return 0;
}

}  // namespace

void AddEstimatorCommands(CLI::App& app, std::vector<Command>* commands) {
  struct EstimateOptions {
    std::string estimator, log, out;
    std::vector<std::string> overrides;
    bool force = false;
  };
  auto e = std::make_shared<EstimateOptions>();
  CLI::App* estimate = app.add_subcommand("estimate", "run a payload estimator on a recorded wrist log");
  estimate->add_option("--estimator", e->estimator, "estimator type (built-in or from a plugin)")->required();
  estimate->add_option("--set", e->overrides, "a key of the estimator's section: --set TYPE.KEY=VALUE")
      ->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  estimate->add_option("--log", e->log,
                       "IN.csv: [# tool header lines], t, fx, fy, fz, tx, ty, tz, gx, gy, gz [, ax, ay, az, wx, wy, wz, "
                       "dwx, dwy, dwz] (docs/logs.md)")
      ->required();
  estimate->add_option("--out", e->out, "OUT.csv: t, mass, com_x, com_y, com_z, valid")->required();
  estimate->add_flag("--force", e->force, "replace an existing OUT.csv");
  commands->push_back({estimate, [e] {
    ReadEstimatorConfig(e->estimator, e->overrides, {});  // a bad key is refused before the output is checked
    CheckEstimateOutput(e->out, e->log, e->force);
    const LogEstimation result = EstimateWristLog(e->estimator, e->overrides, e->log);
    if (result.tool_taken_out) {
      const RigidBodyInertia& tool = *result.log.header.tool;
      std::cerr << "counterpoise: the tool beyond " << result.sensor << " as the log records it: "
                << tool.mass << " kg at (" << tool.com.x() << ", " << tool.com.y() << ", " << tool.com.z()
                << ") m, taken out\n";
    }
    WriteEstimates(e->out, result.replay.estimates);
    std::cerr << "counterpoise: " << result.log.samples.size() << " samples estimated, " << result.log.dropouts
              << " rows with dropouts (nan) skipped; " << e->out << "\n";
    return 0;
  }});

  auto o = std::make_shared<EvaluateOptions>();
  CLI::App* evaluate = app.add_subcommand(
      "evaluate-estimators",
      "run estimators through the same simulated scenarios and print one table (also written as CSV)");
  evaluate->add_option("estimators", o->estimators, "estimator types")->required();
  evaluate->add_option("--set", o->overrides, "a key of the estimator's section: --set TYPE.KEY=VALUE")
      ->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  evaluate->add_option("--scenarios", o->only, "only these scenarios (cases of the scenario file)")->delimiter(',');
  evaluate->add_option("--scenario-file", o->scenario_file,
                       "the simulations and cases to run (default: the shipped experiments/estimators/scenarios.yaml)");
  evaluate->add_option("--out", o->out_dir, "folder for the scenario runs and estimators.csv");
  evaluate->add_flag("--force", o->force, "replace the scenario runs and estimators.csv of an earlier --out");
  commands->push_back({evaluate, [o] { return EvaluateEstimators(*o); }});
}

}  // namespace counterpoise::cli

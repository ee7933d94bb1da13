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
#include <map>
#include <set>
#include <sstream>

#include "core/cli/commands.h"
#include "core/experiment/estimator_log.h"
#include "core/experiment/experiment.h"
#include "core/framework/registry.h"
#include "core/experiment/runner.h"

namespace counterpoise::cli {
namespace {

// Estimators that read only the static columns (they use motion when a log has it). Every other
// estimator, plugins included, needs the motion columns.
bool NeedsMotion(const std::string& type) {
  static const std::set<std::string> kStaticOnly = {"none", "static_wrench"};
  return kStaticOnly.count(type) == 0;
}

bool HasKey(const ComponentEntry<PayloadEstimator>& entry, const std::string& key) {
  for (const auto& k : entry.list_keys()) {
    if (k.key == key) return true;
  }
  return false;
}

struct EstimatorChoice {
  const ComponentEntry<PayloadEstimator>* entry = nullptr;
  std::any config;
};

// Reads the config of estimator `type` from `--set` overrides "TYPE.key.path=value" (the keys of
// an experiment's estimator section), plus `extra` keys applied first where the estimator has them.
EstimatorChoice ReadEstimatorConfig(const std::string& type, const std::vector<std::string>& overrides,
                                    const std::map<std::string, std::string>& extra) {
  const auto& registry = GetRegistry<PayloadEstimator>();
  const auto& entry = registry.Get(type);
  YAML::Node root(YAML::NodeType::Map);
  root["estimator"]["type"] = type;
  ConfigSource source("<command line>");
  for (const auto& [key, value] : extra) {
    if (HasKey(entry, key)) ApplyOverride(root, "estimator." + type + "." + key, value);
  }
  for (const auto& text : overrides) {
    const auto [key, value] = ParseOverride(text);
    const std::string head = key.substr(0, key.find('.'));
    if (head != type) {
      if (registry.Find(head) == nullptr) {
        throw InputError("--set " + text + ": expected a key of an estimator section, e.g. " + type +
                         ".KEY, found '" + head + "', which is no estimator (estimators: " +
                         [&] {
                           std::string names;
                           for (const auto& n : registry.Names()) names += (names.empty() ? "" : ", ") + n;
                           return names;
                         }() + ")");
      }
      // Another estimator's key: validated below like an experiment's unused subsections.
    }
    ApplyOverride(root, "estimator." + key, value);
    source.AddOverride("estimator." + key, text);
  }
  for (const auto& item : root["estimator"]) {
    const std::string name = item.first.Scalar();
    if (name == "type") continue;
    registry.Get(name).read_config(source, item.second, "estimator." + name);
  }
  return {&entry, entry.read_config(source, Lookup(root["estimator"], type), "estimator." + type)};
}

std::unique_ptr<PayloadEstimator> BuildEstimator(const std::string& type, const std::vector<std::string>& overrides,
                                                 const std::map<std::string, std::string>& extra,
                                                 const PlantInfo* plant) {
  const EstimatorChoice choice = ReadEstimatorConfig(type, overrides, extra);
  BuildContext context;
  context.plant = plant;
  return CreateComponent(*choice.entry, choice.config, context);
}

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

// The experiment text shared by every scenario: the default model, every joint holding its posture
// (scripted motion on top), F/T noise σ_f = 0.1 N and σ_n = 0.005 N·m.
std::string ScenarioYaml(double duration, double rate, const std::string& payloads, const std::string& sinusoids,
                         double force_bias = 0.0, double torque_bias = 0.0) {
  std::ostringstream s;
  s << "seed: 11\n"
    << "duration: " << duration << "\n"
    << "control_rate: " << rate << "\n"
    << "plant:\n  type: simbody_humanoid\n  simbody_humanoid:\n    model: mahru\n"
    << "    payloads: " << payloads << "\n"
    << "    noise:\n      ft_force: {white: 0.1, bias: " << force_bias << "}\n"
    << "      ft_torque: {white: 0.005, bias: " << torque_bias << "}\n"
    << "estimator:\n  type: none\n"
    << "controller:\n  type: hold_posture\n  hold_posture:\n    sinusoids: " << sinusoids << "\n"
    << "log:\n  every: 1\n";
  return s.str();
}

struct Simulation {
  std::string name;
  std::string yaml;
  std::map<std::string, std::string> estimator_keys;  // applied where an estimator has the key
};

// One row of the table: a time window of a simulation, scored against the truth.
struct Case {
  std::string name;
  std::string simulation;
  double replay_from = 0.0;  // the estimator starts here, fresh
  double eval_from = 0.0, eval_to = 0.0;
  double change = -1.0;      // a load change (end of its transfer) to time convergence from
  bool full_com = false;     // the whole CoM, or only its part perpendicular to gravity
};

std::vector<Simulation> Simulations() {
  auto object = [](double mass) {
    std::ostringstream s;
    s << "[{time: 0, name: object, mass: " << mass << ", action: load, position: [0.02, 0.01, 0], duration: 0}]";
    return s.str();
  };
  // Scripted motion runs at 250 Hz: every changed servo command restarts the integrator, which
  // makes moving scenarios expensive at 1 kHz.
  const std::string slow =
      "[{joint: r_shoulder_pitch, amplitude: 0.15, frequency: 0.4, start: 0.5},"
      " {joint: r_elbow, amplitude: 0.15, frequency: 0.3, start: 0.5}]";
  const std::string shaking =
      "[{joint: r_elbow, amplitude: 0.1, frequency: 1.5, start: 0.5},"
      " {joint: r_wrist_pitch, amplitude: 0.08, frequency: 2.0, start: 0.5},"
      " {joint: r_wrist_yaw, amplitude: 0.08, frequency: 1.0, start: 0.5}]";
  const std::string step =
      "[{time: 0.6005, name: object, mass: 2.0, action: load, position: [0.02, 0.01, 0], duration: 0},"
      " {time: 1.4005, name: object, mass: 2.0, action: unload, duration: 0}]";
  const std::string after_tare =
      "[{time: 0.8005, name: object, mass: 2.0, action: load, position: [0.02, 0.01, 0], duration: 0}]";
  return {
      {"static_0.5kg", ScenarioYaml(3.0, 1000, object(0.5), "[]"), {}},
      {"static_2kg", ScenarioYaml(3.0, 1000, object(2.0), "[]"), {}},
      {"static_5kg", ScenarioYaml(3.0, 1000, object(5.0), "[]"), {}},
      {"slow_motion", ScenarioYaml(2.5, 250, object(2.0), slow), {}},
      {"fast_shaking", ScenarioYaml(2.5, 250, object(2.0), shaking), {}},
      {"load_step", ScenarioYaml(2.0, 1000, step, "[]"), {}},
      {"bias_tare", ScenarioYaml(3.0, 1000, after_tare, "[]", 0.5, 0.02), {{"tool.tare_duration", "0.4"}}},
  };
}

std::vector<Case> Cases() {
  return {
      // The arm takes a while to stop swinging after the object is put in at t = 0; then each
      // estimator starts fresh and must be within tolerance after 0.1 s of data.
      {"static_0.5kg", "static_0.5kg", 2.5, 2.6, 3.0, -1, false},
      {"static_2kg", "static_2kg", 2.5, 2.6, 3.0, -1, false},
      {"static_5kg", "static_5kg", 2.5, 2.6, 3.0, -1, false},
      {"slow_motion", "slow_motion", 0.5, 1.5, 2.5, -1, false},
      {"fast_shaking", "fast_shaking", 0.4, 1.3, 2.5, -1, true},
      // Loads off the tick grid: a switch exactly at a tick makes the integrator restart at it.
      {"load_step", "load_step", 0.2, 0.8, 1.4, 0.6005, false},
      {"unload", "load_step", 0.2, 1.6, 2.0, 1.4005, false},
      {"bias_tare", "bias_tare", 0.2, 2.6, 3.0, -1, false},
  };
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
    const double err = te.estimate.valid ? std::abs(te.estimate.mass - gt.payload_mass) : INFINITY;
    max_kg = std::max(max_kg, err);
    if (gt.payload_mass > 0) max_pct = std::max(max_pct, 100.0 * err / gt.payload_mass);
    if (gt.payload_mass > 0) {
      Eigen::Vector3d d = te.estimate.com - gt.payload_com;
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
    if (truth.At(c.eval_from).payload_mass > 0) {
      score.mass_error_pct = max_pct;
      score.com_error_mm = max_com;
    }
  }
  if (c.change >= 0) {
    // The mass held after the change: the truth once the window to score has begun.
    const double m_new = truth.At(c.eval_from).payload_mass;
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
  std::string out_dir = "results/evaluate-estimators";
  bool force = false;
};

int EvaluateEstimators(const EvaluateOptions& o) {
  const auto& registry = GetRegistry<PayloadEstimator>();
  for (const auto& name : o.estimators) registry.Get(name);  // unknown names fail before any run
  std::set<std::string> wanted(o.only.begin(), o.only.end());
  for (const auto& name : wanted) {
    bool known = false;
    for (const auto& c : Cases()) known |= c.name == name;
    if (!known) throw InputError("--scenarios: no scenario named '" + name + "'");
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
  for (const Simulation& sim : Simulations()) {
    std::vector<Case> cases;
    for (const auto& c : Cases()) {
      if (c.simulation == sim.name && (wanted.empty() || wanted.count(c.name))) cases.push_back(c);
    }
    if (cases.empty()) continue;
    std::cerr << "counterpoise: simulating scenario " << sim.name << "\n";
    const ExperimentConfig config = ReadExperiment(YAML::Load(sim.yaml), ConfigSource("<scenario " + sim.name + ">"));
    RunOptions run;
    run.out_dir = out / "scenarios" / sim.name;
    run.force = true;
    run.command_line = "evaluate-estimators";
    const RunSummary summary = RunExperiment(config, run);
    if (summary.exit_code() != 0 || summary.outcome != Outcome::kCompleted) {
      throw RunError("scenario " + sim.name + " did not complete: " + summary.message);
    }
    const Components components = BuildComponents(config);
    const PlantInfo& info = components.plant->info();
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

  // The table, scenario-major, and the same as CSV.
  std::vector<Row> ordered;
  for (const auto& c : Cases()) {
    for (const auto& name : o.estimators) {
      for (const auto& r : rows) {
        if (r.scenario == c.name && r.estimator == name) ordered.push_back(r);
      }
    }
  }
  const std::filesystem::path csv_path = out / "estimators.csv";
  std::ofstream csv(csv_path);
  csv << "scenario,estimator,mass_error_pct,mass_error_kg,com_error_mm,converge_s,update_us\n";
  std::cout << std::left << std::setw(14) << "scenario" << std::setw(18) << "estimator" << std::right
            << std::setw(12) << "mass err %" << std::setw(12) << "mass err kg" << std::setw(12) << "CoM err mm"
            << std::setw(13) << "converge s" << std::setw(12) << "update us" << "\n";
  for (const auto& r : ordered) {
    const Score& s = r.score;
    std::cout << std::left << std::setw(14) << r.scenario << std::setw(18) << r.estimator << std::right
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
  estimate->add_option("--set", e->overrides, "estimator key: --set ceres_inertial.window=100")
      ->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  estimate->add_option("--log", e->log,
                       "IN.csv: t, fx, fy, fz, tx, ty, tz, gx, gy, gz [, ax, ay, az, wx, wy, wz, dwx, dwy, dwz]")
      ->required();
  estimate->add_option("--out", e->out, "OUT.csv: t, mass, com_x, com_y, com_z, valid")->required();
  estimate->add_flag("--force", e->force, "replace an existing OUT.csv");
  commands->push_back({estimate, [e] {
    const auto estimator = BuildEstimator(e->estimator, e->overrides, {}, nullptr);
    CheckEstimateOutput(e->out, e->log, e->force);
    if (estimator->needs_ground_truth()) {
      throw InputError("--estimator " + e->estimator + ": it reads ground truth, which a recorded log does not have");
    }
    const WristLog log = ReadWristLog(e->log, NeedsMotion(e->estimator));
    const ReplayResult replay = ReplayWristLog(*estimator, log.samples, nullptr);
    WriteEstimates(e->out, replay.estimates);
    std::cerr << "counterpoise: " << log.samples.size() << " samples estimated, " << log.dropouts
              << " rows with dropouts (nan) skipped; " << e->out << "\n";
    return 0;
  }});

  auto o = std::make_shared<EvaluateOptions>();
  CLI::App* evaluate = app.add_subcommand(
      "evaluate-estimators",
      "run estimators through the same simulated scenarios and print one table (also written as CSV)");
  evaluate->add_option("estimators", o->estimators, "estimator types")->required();
  evaluate->add_option("--set", o->overrides, "estimator key: --set ceres_inertial.window=100")
      ->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  evaluate->add_option("--scenarios", o->only, "only these scenarios")->delimiter(',');
  evaluate->add_option("--out", o->out_dir, "folder for the scenario runs and estimators.csv");
  evaluate->add_flag("--force", o->force, "replace the scenario runs and estimators.csv of an earlier --out");
  commands->push_back({evaluate, [o] { return EvaluateEstimators(*o); }});
}

}  // namespace counterpoise::cli

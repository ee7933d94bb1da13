#include "core/experiment/runner.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <optional>
#include <nlohmann/json.hpp>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include "core/framework/build_info.h"
#include "core/experiment/estimator_log.h"
#include "core/experiment/metrics.h"
#include "core/framework/plugin_loader.h"
#include "core/experiment/result_folder.h"
#include "core/sensing/sensor_screen.h"
#include "core/experiment/trace.h"
#include "core/sensing/host_sensing.h"

namespace counterpoise {

std::string ToString(Outcome outcome) {
  switch (outcome) {
    case Outcome::kCompleted: return "completed";
    case Outcome::kFell: return "fell";
    case Outcome::kIntegratorFailed: return "integrator_failed";
    case Outcome::kNumericalFailure: return "numerical_failure";
  }
  return "unknown";
}

const ForceTorqueSample& SensorSnapshot::ForceTorque(const std::string& name) const {
  for (const auto& sample : force_torque) {
    if (sample.sensor == name) return sample;
  }
  throw std::out_of_range("no force/torque sensor named '" + name + "'");
}

int RunSummary::exit_code() const {
  if (status != "complete") return 1;
  return (outcome == Outcome::kCompleted || outcome == Outcome::kFell) ? 0 : 1;
}

Components BuildComponents(const ExperimentConfig& config) {
  Components c;
  c.plant = CreateComponent(*config.plant.entry, config.plant.config, MakeBuildContext(config, config.plant));
  if (!config.model_error.IsZero()) {
    if (c.plant->robot_model() == nullptr) {
      throw InputError("model_error: expected a plant with a robot model, found plant '" + config.plant.type + "'");
    }
    c.model_perturbation = DrawModelPerturbation(config.model_error, *c.plant->robot_model(), c.plant->info(),
                                                 RandomStreams(config.seed));
    c.belief_model = std::make_unique<RobotModel>(ApplyModelPerturbation(c.model_perturbation, *c.plant->robot_model()));
    c.belief_info = std::make_unique<PlantInfo>(ApplyModelPerturbation(c.model_perturbation, c.plant->info()));
  }
  const PlantInfo* info = &c.robot_info();
  const RobotModel* model = c.robot_model();
  c.estimator = CreateComponent(*config.estimator.entry, config.estimator.config,
                                MakeBuildContext(config, config.estimator, info, model));
  c.controller = CreateComponent(*config.controller.entry, config.controller.config,
                                 MakeBuildContext(config, config.controller, info, model));
  return c;
}

namespace {

// A leaf of a config as JSON: a number or a bool where it reads as one, else its YAML text (a list
// in flow style).
nlohmann::json LeafJson(const YAML::Node& node) {
  if (node.IsScalar()) {
    const std::string text = node.Scalar();
    if (text == "true" || text == "false") return text == "true";
    char* end = nullptr;
    const long long whole = std::strtoll(text.c_str(), &end, 10);
    if (!text.empty() && end == text.c_str() + text.size()) return whole;
    const double value = std::strtod(text.c_str(), &end);
    if (!text.empty() && end == text.c_str() + text.size()) return value;
    return text;
  }
  YAML::Emitter out;
  out << YAML::Flow << node;
  return std::string(out.c_str());
}

// Every leaf of `actual` that `defaults` does not hold with the same value, by key path.
void CollectChanged(const YAML::Node& actual, const YAML::Node& defaults, const std::string& path,
                    nlohmann::json* changed) {
  if (actual.IsMap()) {
    for (const auto& item : actual) {
      const std::string key = item.first.Scalar();
      const YAML::Node below = defaults.IsMap() ? defaults[key] : YAML::Node();
      CollectChanged(item.second, below, path.empty() ? key : path + "." + key, changed);
    }
    return;
  }
  if (defaults.IsDefined() && EmitYaml(actual) == EmitYaml(defaults)) return;
  (*changed)[path] = LeafJson(actual);
}

// The plant's settings that differ from its type's defaults, by key path under its section: the
// realism a run switched on (noise, latency, contact, ...) beside its model and schedule. A plant
// whose config cannot be read from an empty section (a required key) records none.
nlohmann::json ChangedPlantSettings(const ExperimentConfig& config) {
  nlohmann::json changed = nlohmann::json::object();
  const auto& plant = config.plant;
  if (plant.entry == nullptr || !config.source) return changed;
  YAML::Node defaults;
  try {
    defaults = plant.entry->write_config(
        plant.entry->read_config(*config.source, YAML::Node(YAML::NodeType::Map), plant.key));
  } catch (const InputError&) {
    return changed;
  }
  CollectChanged(plant.entry->write_config(plant.config), defaults, "", &changed);
  return changed;
}

std::string IsoTime(std::chrono::system_clock::time_point when) {
  const std::time_t t = std::chrono::system_clock::to_time_t(when);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

const std::vector<std::string> kWristColumns = {
    "t",  "fx", "fy", "fz", "tx", "ty", "tz", "gx",  "gy",  "gz",
    "ax", "ay", "az", "wx", "wy", "wz", "dwx", "dwy", "dwz"};

// A walking run's record, for its plots: the averaged ZMP, its support margin, the CoM and its
// reference row by row (walking.csv), and each footstep planned and landed (footsteps.csv); nan
// where a row has no value (no support, no reference, a step not taken).
void WriteWalkingFiles(const WalkingRecord& record, const ResultFolder& folder) {
  CsvWriter rows(folder.TemporaryPath("walking.csv"),
                 {"t", "zmp_x", "zmp_y", "zmp_margin", "com_x", "com_y", "com_ref_x", "com_ref_y"});
  for (const WalkingRecord::Row& r : record.rows) {
    rows.Write({r.t, r.zmp.x(), r.zmp.y(), r.margin, r.com.x(), r.com.y(), r.com_reference.x(), r.com_reference.y()});
  }
  rows.Close();
  folder.Commit("walking.csv");
  CsvWriter steps(folder.TemporaryPath("footsteps.csv"),
                  {"step", "foot", "loaded_t", "planned_x", "planned_y", "completed", "landed_x", "landed_y"});
  for (std::size_t i = 0; i < record.steps.size(); ++i) {
    const WalkingRecord::Step& s = record.steps[i];
    steps.Write({static_cast<double>(i + 1), static_cast<double>(s.foot), s.loaded, s.planned.x(), s.planned.y(),
                 s.completed ? 1.0 : 0.0, s.landed.x(), s.landed.y()});
  }
  steps.Close();
  folder.Commit("footsteps.csv");
}

void AppendWristRow(const WristSample& s, std::vector<double>* row) {
  const double nan = std::nan("");
  row->clear();
  row->push_back(s.t);
  for (int i = 0; i < 3; ++i) row->push_back(s.wrench.force[i]);
  for (int i = 0; i < 3; ++i) row->push_back(s.wrench.torque[i]);
  for (int i = 0; i < 3; ++i) row->push_back(s.gravity[i]);
  for (const Eigen::Vector3d* v : {&s.accel, &s.omega, &s.alpha}) {
    for (int i = 0; i < 3; ++i) row->push_back(s.has_motion ? (*v)[i] : nan);
  }
}

// First non-finite entry of a command, as "q[joint]" or "qd[joint]"; empty when all are finite.
std::string FirstNonFinite(const JointCommand& cmd, const PlantInfo& info) {
  for (int i = 0; i < cmd.q.size(); ++i) {
    if (!std::isfinite(cmd.q[i])) return "command q of joint " + info.joint_names[i];
  }
  for (int i = 0; i < cmd.qd.size(); ++i) {
    if (!std::isfinite(cmd.qd[i])) return "command qd of joint " + info.joint_names[i];
  }
  return {};
}

// What of a valid estimate is not finite ("mass", "CoM"), or null.
const char* FirstNonFinite(const PayloadEstimate& e) {
  if (!e.valid) return nullptr;
  if (!std::isfinite(e.mass)) return "mass";
  if (!e.com.allFinite()) return "CoM";
  return nullptr;
}

// A model error's draw as the manifest records it: each link's mass factor and CoM offset, each
// wrist's tool mass factor.
nlohmann::json ToJson(const ModelPerturbation& p) {
  nlohmann::json j;
  j["link_mass_factor"] = nlohmann::json::object();
  j["link_com_offset_m"] = nlohmann::json::object();
  for (std::size_t i = 0; i < p.links.size(); ++i) {
    j["link_mass_factor"][p.links[i]] = p.link_mass_factor[i];
    const Eigen::Vector3d& o = p.link_com_offset[i];
    j["link_com_offset_m"][p.links[i]] = {o.x(), o.y(), o.z()};
  }
  j["tool_mass_factor"] = nlohmann::json::object();
  for (std::size_t w = 0; w < p.wrists.size(); ++w) j["tool_mass_factor"][p.wrists[w]] = p.tool_mass_factor[w];
  return j;
}

// Keeps the warnings logged during a run (by the runner or any plugin, through spdlog) for its
// manifest, besides printing them as usual.
class WarningCapture {
 public:
  WarningCapture() : sink_(std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(kKept)) {
    sink_->set_level(spdlog::level::warn);
    sink_->set_pattern("%v");
    spdlog::default_logger()->sinks().push_back(sink_);
  }
  ~WarningCapture() {
    auto& sinks = spdlog::default_logger()->sinks();
    sinks.erase(std::remove(sinks.begin(), sinks.end(), sink_), sinks.end());
  }
  WarningCapture(const WarningCapture&) = delete;
  WarningCapture& operator=(const WarningCapture&) = delete;

  nlohmann::json warnings() const {
    nlohmann::json list = nlohmann::json::array();
    for (std::string w : sink_->last_formatted()) {
      while (!w.empty() && (w.back() == '\n' || w.back() == '\r')) w.pop_back();
      list.push_back(w);
    }
    return list;
  }

 private:
  static constexpr std::size_t kKept = 100;  // a run that warns more says so often enough
  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink_;
};

class Manifest {
 public:
  Manifest(const ExperimentConfig& config, const RunOptions& options, const Components& c) {
    json_["counterpoise_version"] = build_info::kVersion;
    json_["git_commit"] = build_info::kGitCommit;
    json_["build_type"] = build_info::kBuildType;
    json_["compiler"] = build_info::kCompiler;
    for (const auto& dep : build_info::kDependencies) json_["dependencies"][dep[0]] = dep[1];
    json_["config_file"] = config.source_file;
    json_["seed"] = config.seed;
    json_["command_line"] = options.command_line;
    json_["host"] = HostName();
    json_["plugins"] = LoadedPlugins();
    json_["components"] = {
        {"plant", {{"type", config.plant.type}, {"origin", config.plant.entry->origin}}},
        {"estimator", {{"type", config.estimator.type}, {"origin", config.estimator.entry->origin}}},
        {"controller", {{"type", config.controller.type}, {"origin", config.controller.entry->origin}}}};
    nlohmann::json oracles = nlohmann::json::array();
    if (c.estimator->needs().ground_truth) oracles.push_back("estimator." + config.estimator.type);
    if (c.controller->needs().ground_truth) oracles.push_back("controller." + config.controller.type);
    json_["ground_truth_used_by"] = oracles;
    if (c.belief_model) json_["model_error"] = ToJson(c.model_perturbation);
    json_["plant_settings"] = ChangedPlantSettings(config);
    json_["start_time"] = IsoTime(std::chrono::system_clock::now());
  }

  void Write(const ResultFolder& folder, const std::string& status, const std::string& error = {}) {
    json_["status"] = status;
    if (status != "running") json_["end_time"] = IsoTime(std::chrono::system_clock::now());
    if (!error.empty()) json_["error"] = error;
    folder.WriteFile("manifest.json", json_.dump(2) + "\n");
  }

  nlohmann::json& json() { return json_; }

 private:
  nlohmann::json json_;
};

}  // namespace

RunSummary RunExperiment(const ExperimentConfig& config, const RunOptions& options) {
  Components c = BuildComponents(config);
  const PlantInfo& info = c.plant->info();
  ResultFolder folder(options.out_dir, options.force);

  Manifest manifest(config, options, c);
  manifest.Write(folder, "running");
  folder.WriteFile("config.resolved.yaml", EmitYaml(config.resolved));

  RunSummary summary;
  summary.dir = folder.dir();
  const WarningCapture warnings;
  const auto wall_start = std::chrono::steady_clock::now();
  try {
    RandomStreams random(config.seed);
    std::unique_ptr<PlantSimulation> sim = c.plant->AllocateState(RunContext{&random});

    // One estimator state and estimate per wrist sensor; the first hand's trace columns keep their
    // plain names, each further hand's are suffixed with its sensor's name.
    const std::size_t wrists = info.wrist_sensors.size();
    const std::size_t estimated = std::max<std::size_t>(1, wrists);  // a state even without a wrist: its columns
    std::vector<std::string> columns = {"t", "zmp_x", "zmp_y", "zmp_fz"};
    for (const auto& joint : info.joint_names) columns.push_back("q_" + joint);
    for (const char* name : {"est_mass", "est_com_x", "est_com_y", "est_com_z", "est_valid", "wrist_nonfinite",
                             "wrist_stale", "wrist_saturated", "sensor_repairs", "estimate_fallback", "base_x",
                             "base_y", "base_z", "base_qw", "base_qx", "base_qy", "base_qz"}) {
      columns.push_back(name);
    }
    for (const auto& name : c.plant->TraceColumns()) columns.push_back(name);
    for (const auto& name : c.estimator->TraceColumns()) columns.push_back("est_" + name);
    for (const auto& name : c.controller->TraceColumns()) columns.push_back("ctrl_" + name);
    for (std::size_t w = 1; w < wrists; ++w) {
      const std::string suffix = "_" + info.wrist_sensors[w];
      for (const char* name : {"est_mass", "est_com_x", "est_com_y", "est_com_z", "est_valid", "estimate_fallback"}) {
        columns.push_back(name + suffix);
      }
      for (const auto& name : c.estimator->TraceColumns()) columns.push_back("est_" + name + suffix);
    }
    MetricSeries series;
    auto trace_csv = std::make_unique<CsvWriter>(folder.TemporaryPath("trace.csv"), columns);
    std::vector<std::unique_ptr<CsvWriter>> wrist_csv;
    if (config.log.wrist_samples) {
      for (std::size_t w = 0; w < info.wrist_sensors.size(); ++w) {
        // The known tool beyond the sensor goes with its log, so that an offline estimate can take
        // it out as the live one does.
        std::optional<RigidBodyInertia> tool;
        const PlantInfo& belief = c.robot_info();
        if (w < belief.wrist_tool_mass.size()) {
          tool = RigidBodyInertia{belief.wrist_tool_mass[w], belief.wrist_tool_com[w], belief.wrist_tool_inertia[w]};
        }
        const std::string& name = info.wrist_sensors[w];
        wrist_csv.push_back(std::make_unique<CsvWriter>(folder.TemporaryPath(name + ".csv"), kWristColumns,
                                                        FormatWristLogHeader(name, tool ? &*tool : nullptr)));
      }
    }

    const bool truth_needed = c.estimator->needs().ground_truth || c.controller->needs().ground_truth;
    const double dt = 1.0 / config.control_rate;
    const long ticks = std::lround(config.duration * config.control_rate);
    // One tick: the plant's raw readings, screened; the host's sensing (base, wrists, ZMP); the
    // estimator behind the screen, one state per wrist sensor; each hand's estimate gate; the
    // controller (docs/architecture.md).
    SensorScreen screen(wrists);
    HostSensing host(info, c.robot_model());
    SensorSnapshot sensors;
    auto sense = [&]() {
      TakeRawReadings(sim->Sense(), &sensors);
      screen.Repair(&sensors);
      host.Update(&sensors);
      screen.ScreenZmp(&sensors.zmp);
    };
    PlantStatus status = sim->AdvanceTo(0.0);
    sense();
    std::vector<std::unique_ptr<ComponentState>> estimator_states;
    for (std::size_t w = 0; w < estimated; ++w) {
      estimator_states.push_back(c.estimator->AllocateState(RunContext{&random, &sensors, static_cast<int>(w)}));
    }
    std::unique_ptr<ComponentState> controller_state = c.controller->AllocateState(RunContext{&random, &sensors});
    const WalkingPlanInfo walk = c.controller->WalkingPlan(*controller_state);
    std::vector<double> row, wrist_row;
    std::vector<PayloadEstimate> estimates(estimated), gated(estimated);
    std::vector<EstimateGateState> gates(estimated);
    const std::vector<PayloadEstimate> no_estimates;
    const std::vector<PayloadEstimate>& controller_estimates = wrists > 0 ? gated : no_estimates;
    JointCommand command{Eigen::VectorXd::Zero(sensors.joints.q.size()), Eigen::VectorXd::Zero(sensors.joints.q.size())};
    auto last_progress = wall_start;

    for (long k = 0; k <= ticks && status.ok(); ++k) {
      const double t = static_cast<double>(k) * dt;
      if (k > 0) {
        status = sim->AdvanceTo(t);
        if (!status.ok()) break;
        sense();
      }
      GroundTruth truth;
      const bool log_row = k % config.log.every == 0;
      if (truth_needed || log_row) truth = sim->Truth();
      const GroundTruth* oracle = truth_needed ? &truth : nullptr;

      CP_CHECK(sensors.wrists.size() == wrists, "the host senses each wrist sensor at every tick");
      const char* bad = nullptr;
      for (std::size_t w = 0; w < wrists; ++w) {
        screen.UpdateEstimate(*c.estimator, EstimatorInput{sensors.wrists[w], oracle}, *estimator_states[w],
                              &estimates[w], w);
        if ((bad = FirstNonFinite(estimates[w])) != nullptr) break;
        gated[w] = GateEstimate(config.estimate_gate, info.wrist_sensors[w], t, estimates[w], &gates[w]);
      }
      if (bad != nullptr) {
        status = {Outcome::kNumericalFailure, t, std::string("non-finite ") + bad +
                                                     " of the payload estimate from estimator " + config.estimator.type};
        break;
      }
      c.controller->Update(ControllerInput{sensors, controller_estimates, oracle}, *controller_state, &command);
      if (const std::string bad = FirstNonFinite(command, info); !bad.empty()) {
        status = {Outcome::kNumericalFailure, t, "non-finite " + bad + " from controller " +
                                                     config.controller.type};
      }

      for (std::size_t w = 0; w < wrist_csv.size(); ++w) {
        AppendWristRow(sensors.wrists[w], &wrist_row);
        wrist_csv[w]->Write(wrist_row);
      }
      if (log_row) {
        row.clear();
        row.push_back(t);
        row.push_back(sensors.zmp.position.x());
        row.push_back(sensors.zmp.position.y());
        row.push_back(sensors.zmp.normal_force);
        for (int i = 0; i < sensors.joints.q.size(); ++i) row.push_back(sensors.joints.q[i]);
        auto append_estimate = [&row](const PayloadEstimate& estimate) {
          row.push_back(estimate.mass);
          for (int i = 0; i < 3; ++i) row.push_back(estimate.com[i]);
          row.push_back(estimate.valid ? 1.0 : 0.0);
        };
        append_estimate(estimates.front());
        const ScreenCounts& counts = screen.counts();
        for (long n : {counts.wrist_nonfinite, counts.wrist_stale, counts.wrist_saturated, counts.sensor_repairs}) {
          row.push_back(static_cast<double>(n));
        }
        row.push_back(gates.front().fallback ? 1.0 : 0.0);
        for (int i = 0; i < 3; ++i) row.push_back(sensors.base.position[i]);
        // The base's orientation too, so that a replay can pose the whole robot (counterpoise view).
        const Eigen::Quaterniond base_rotation(sensors.base.rotation);
        for (const double c : {base_rotation.w(), base_rotation.x(), base_rotation.y(), base_rotation.z()}) row.push_back(c);
        sim->AppendTrace(&row);
        c.estimator->AppendTrace(*estimator_states.front(), &row);
        c.controller->AppendTrace(*controller_state, &row);
        for (std::size_t w = 1; w < wrists; ++w) {
          append_estimate(estimates[w]);
          row.push_back(gates[w].fallback ? 1.0 : 0.0);
          c.estimator->AppendTrace(*estimator_states[w], &row);
        }
        CP_CHECK(row.size() == columns.size(), "trace row of " + std::to_string(row.size()) + " values for " +
                                                   std::to_string(columns.size()) + " columns");
        Eigen::Vector2d com_reference;
        const bool follows = c.controller->ComReference(*controller_state, &com_reference);
        series.Append(t, sensors.zmp, truth, follows ? &com_reference : nullptr);
        trace_csv->Write(row);
      }
      if (!status.ok()) break;
      sim->Command(command);

      if (options.progress) {
        const auto now = std::chrono::steady_clock::now();
        if (now - last_progress > std::chrono::seconds(2)) {
          last_progress = now;
          std::cerr << "  t = " << t << " / " << config.duration << " s simulated\n";
        }
      }
    }

    trace_csv->Close();
    folder.Commit("trace.csv");
    for (std::size_t w = 0; w < wrist_csv.size(); ++w) {
      wrist_csv[w]->Close();
      folder.Commit(info.wrist_sensors[w] + ".csv");
    }
    nlohmann::json metrics = ComputeMetrics(series, status, info, config.duration, &walk);
    const ScreenCounts& counts = screen.counts();
    metrics["wrist_samples_nonfinite"] = counts.wrist_nonfinite;
    metrics["wrist_samples_stale"] = counts.wrist_stale;
    metrics["wrist_samples_saturated"] = counts.wrist_saturated;
    metrics["sensor_readings_repaired"] = counts.sensor_repairs;
    metrics["zmp_readings_invalid"] = counts.zmp_invalid;
    folder.WriteFile("metrics.json", metrics.dump(2) + "\n");
    if (!walk.footsteps.empty()) WriteWalkingFiles(CalcWalkingRecord(series, walk), folder);

    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    manifest.json()["wall_time_s"] = wall;
    manifest.json()["outcome"] = ToString(status.outcome);
    manifest.json()["warnings"] = warnings.warnings();
    summary.status = "complete";
    summary.outcome = status.outcome;
    summary.message = status.message;
    manifest.Write(folder, "complete");
  } catch (const std::exception& e) {
    summary.status = "failed";
    summary.message = e.what();
    // What the run streamed before it failed is kept under partial names (trace.partial.csv):
    // the trace up to the failure is what explains it. Any other temporary is half a file.
    const std::vector<std::string> partial = folder.CommitPartial();
    if (!partial.empty()) manifest.json()["partial_files"] = partial;
    std::error_code ec;
    for (const auto& item : std::filesystem::directory_iterator(folder.dir(), ec)) {
      if (item.path().extension() == ".tmp") std::filesystem::remove(item.path(), ec);
    }
    manifest.Write(folder, "failed", e.what());
  }
  return summary;
}

}  // namespace counterpoise

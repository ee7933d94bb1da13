// `hold_posture`: every joint holds the initial posture — the paper's "no control" condition —
// optionally with scripted joint motion on top (sinusoids, or a trajectory file), so that
// wrist-motion scenarios run without any balance controller.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/framework/registry.h"

namespace counterpoise {
namespace {

struct SinusoidConfig {
  std::string joint;
  double amplitude = 0.0;
  double frequency = 0.5;
  double phase = 0.0;
  double start = 0.0;
  double stop = 1e9;

  template <class A>
  void Visit(A& a) {
    a("joint", joint, Doc("joint name").Required());
    a("amplitude", amplitude, Doc("[rad or m]"));
    a("frequency", frequency, Doc("[Hz]").Min(0));
    a("phase", phase, Doc("[rad]"));
    a("start", start, Doc("motion begins (ramped in over one period) [s]").Min(0));
    a("stop", stop, Doc("motion ends [s]").Min(0));
  }
};

struct HoldPostureConfig {
  std::vector<SinusoidConfig> sinusoids;
  std::string trajectory;

  template <class A>
  void Visit(A& a) {
    a("sinusoids", sinusoids, Doc("joint motions a·sin(2π·f·(t − start) + phase) added to the posture"));
    a("trajectory", trajectory,
      Doc("CSV file: a column t [s] and one column per joint to move, offsets from the posture, "
          "linearly interpolated (empty: none)").Path());
  }
};

// Offsets from the posture at sample times, one row per time.
std::string CellText(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

struct Trajectory {
  std::vector<int> joints;  // actuated indices of the columns
  std::vector<double> t;
  std::vector<std::vector<double>> offsets;
};

Trajectory ReadTrajectory(const std::string& path, const PlantInfo& plant) {
  Trajectory traj;
  if (path.empty()) return traj;
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot be read");
  std::string line;
  if (!std::getline(in, line)) throw InputError(path + ": empty file, expected a header row");
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) header.push_back(cell);
  if (header.empty() || header[0] != "t") {
    throw InputError(path + ":1: expected the first column to be t, found '" +
                     (header.empty() ? std::string() : header[0]) + "'");
  }
  for (std::size_t c = 1; c < header.size(); ++c) {
    const auto it = std::find(plant.joint_names.begin(), plant.joint_names.end(), header[c]);
    if (it == plant.joint_names.end()) {
      throw InputError(path + ":1: column " + std::to_string(c + 1) + ": no joint named '" + header[c] + "'");
    }
    traj.joints.push_back(static_cast<int>(it - plant.joint_names.begin()));
  }
  for (int row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    std::stringstream ls(line);
    std::vector<double> values;
    int column = 0;
    for (std::string cell; std::getline(ls, cell, ',');) {
      ++column;
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0' || !std::isfinite(v)) {
        throw InputError(path + ":" + std::to_string(row) + ": column " + header[column - 1] +
                         ": expected a number, found '" + cell + "'");
      }
      values.push_back(v);
    }
    if (values.size() != header.size()) {
      throw InputError(path + ":" + std::to_string(row) + ": expected " + std::to_string(header.size()) +
                       " values, found " + std::to_string(values.size()));
    }
    if (!traj.t.empty() && values[0] <= traj.t.back()) {
      throw InputError(path + ":" + std::to_string(row) + ": t: expected times increasing, found " +
                       CellText(values[0]) + " after " + CellText(traj.t.back()));
    }
    traj.t.push_back(values[0]);
    traj.offsets.emplace_back(values.begin() + 1, values.end());
  }
  return traj;
}

class HoldPosture final : public BalanceController {
 public:
  using Config = HoldPostureConfig;

  HoldPosture(const Config& config, const BuildContext& context)
      : initial_q_(context.plant->initial_q), trajectory_(ReadTrajectory(config.trajectory, *context.plant)) {
    const auto& names = context.plant->joint_names;
    for (const auto& s : config.sinusoids) {
      const auto it = std::find(names.begin(), names.end(), s.joint);
      if (it == names.end()) throw InputError("hold_posture.sinusoids: no joint named '" + s.joint + "'");
      sinusoids_.push_back({static_cast<int>(it - names.begin()), s});
    }
  }

  struct State : ComponentState {
    JointCommand command;
  };

  std::unique_ptr<ComponentState> AllocateState(const RunContext&) const override {
    auto state = std::make_unique<State>();
    state->command.q = initial_q_;
    state->command.qd = Eigen::VectorXd::Zero(initial_q_.size());
    return state;
  }

  void Update(const ControllerInput& input, ComponentState& state, JointCommand* command) const override {
    JointCommand& cmd = state.As<State>().command;
    if (sinusoids_.empty() && trajectory_.t.empty()) {
      *command = cmd;
      return;
    }
    const double t = input.sensors.t;
    cmd.q = initial_q_;
    cmd.qd.setZero();
    for (const auto& [joint, s] : sinusoids_) {
      if (t < s.start || t > s.stop) continue;
      const double w = 2 * M_PI * s.frequency;
      const double tau = t - s.start;
      // Ramp the amplitude in over one period so the motion starts without a velocity step.
      const double ramp_time = s.frequency > 0 ? 1.0 / s.frequency : 0.0;
      const double ramp = ramp_time > 0 ? std::min(1.0, tau / ramp_time) : 1.0;
      const double ramp_rate = ramp_time > 0 && tau < ramp_time ? 1.0 / ramp_time : 0.0;
      const double shape = std::sin(w * tau + s.phase) - std::sin(s.phase);
      cmd.q[joint] += s.amplitude * ramp * shape;
      cmd.qd[joint] += s.amplitude * (ramp * w * std::cos(w * tau + s.phase) + ramp_rate * shape);
    }
    if (!trajectory_.t.empty()) {
      const auto& tt = trajectory_.t;
      std::size_t i = std::upper_bound(tt.begin(), tt.end(), t) - tt.begin();
      i = std::clamp<std::size_t>(i, 1, tt.size() - 1);
      const double span = tt.size() > 1 ? tt[i] - tt[i - 1] : 1.0;
      const double a = tt.size() > 1 ? std::clamp((t - tt[i - 1]) / span, 0.0, 1.0) : 0.0;
      for (std::size_t c = 0; c < trajectory_.joints.size(); ++c) {
        const double lo = trajectory_.offsets[tt.size() > 1 ? i - 1 : 0][c];
        const double hi = trajectory_.offsets[tt.size() > 1 ? i : 0][c];
        cmd.q[trajectory_.joints[c]] += lo + a * (hi - lo);
        if (tt.size() > 1 && t > tt.front() && t < tt.back()) cmd.qd[trajectory_.joints[c]] += (hi - lo) / span;
      }
    }
    *command = cmd;
  }

 private:
  Eigen::VectorXd initial_q_;
  std::vector<std::pair<int, SinusoidConfig>> sinusoids_;
  Trajectory trajectory_;
};

COUNTERPOISE_REGISTER_CONTROLLER(HoldPosture, "hold_posture",
                                 "every joint holds the plant's initial posture (no balance control), "
                                 "optionally with scripted joint motion on top");

}  // namespace
}  // namespace counterpoise

#include "core/sensing/sensor_faults.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace counterpoise {

namespace {

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

SensorFaults::SensorFaults(const SensorFaultsConfig& config, std::vector<SignalSpec> signals,
                           const std::string& key_path)
    : config_(config), signals_(std::move(signals)) {
  auto resolve_all = [&](const auto& faults, const char* kind, std::vector<Target>* out) {
    for (std::size_t i = 0; i < faults.size(); ++i) {
      out->push_back(Resolve(faults[i], key_path + "." + kind + "[" + std::to_string(i) + "]"));
    }
  };
  resolve_all(config.bias, "bias", &bias_);
  resolve_all(config.drift, "drift", &drift_);
  resolve_all(config.saturation, "saturation", &saturation_);
  resolve_all(config.dropout, "dropout", &dropout_);
  resolve_all(config.spike, "spike", &spike_);
}

int SensorFaults::signal(const std::string& name) const {
  for (std::size_t i = 0; i < signals_.size(); ++i) {
    if (signals_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

SensorFaults::Target SensorFaults::Resolve(const FaultWindow& fault, const std::string& where) const {
  Target target;
  target.signal = signal(fault.sensor);
  if (target.signal < 0) {
    std::vector<std::string> names;
    for (const auto& s : signals_) names.push_back(s.name);
    throw InputError(where + ".sensor: expected one of this plant's signals (" + Join(names) + "), found '" +
                     fault.sensor + "'");
  }
  const SignalSpec& spec = signals_[target.signal];
  target.channel.assign(spec.channels.size(), fault.channels.empty() ? 1 : 0);
  for (const auto& name : fault.channels) {
    const auto it = std::find(spec.channels.begin(), spec.channels.end(), name);
    if (it == spec.channels.end()) {
      throw InputError(where + ".channels: expected channels of " + spec.name + " (" + Join(spec.channels) +
                       "), found '" + name + "'");
    }
    target.channel[it - spec.channels.begin()] = 1;
  }
  return target;
}

SensorFaults::Run SensorFaults::Start(const RandomStreams& random) const {
  Run run;
  run.faults_ = this;
  for (std::size_t i = 0; i < dropout_.size(); ++i) run.dropout_streams_.push_back(random.Stream("fault.dropout." + std::to_string(i)));
  for (std::size_t i = 0; i < spike_.size(); ++i) run.spike_streams_.push_back(random.Stream("fault.spike." + std::to_string(i)));
  for (const auto& s : signals_) run.last_.emplace_back(s.channels.size(), 0.0);
  run.has_last_.assign(signals_.size(), 0);
  return run;
}

SensorFaults::Run::Flags SensorFaults::Run::Apply(int signal, double t, double* values) {
  const SensorFaults& f = *faults_;
  const SensorFaultsConfig& c = f.config_;
  const int n = static_cast<int>(f.signals_[signal].channels.size());
  bool changed = false, saturated = false, stale = false;

  // Offsets first, then what the sensor's electronics do to the result (clip, lose, repeat).
  for (std::size_t i = 0; i < c.bias.size(); ++i) {
    if (f.bias_[i].signal != signal || !c.bias[i].Active(t)) continue;
    for (int k = 0; k < n; ++k) {
      if (f.bias_[i].channel[k]) values[k] += c.bias[i].value;
    }
    changed = true;
  }
  for (std::size_t i = 0; i < c.drift.size(); ++i) {
    if (f.drift_[i].signal != signal || !c.drift[i].Active(t)) continue;
    for (int k = 0; k < n; ++k) {
      if (f.drift_[i].channel[k]) values[k] += c.drift[i].rate * (t - c.drift[i].start);
    }
    changed = true;
  }
  // A random fault draws on its stream at every sample of its window, hit or not, so that its
  // sequence depends on the window alone.
  for (std::size_t i = 0; i < c.spike.size(); ++i) {
    if (f.spike_[i].signal != signal || !c.spike[i].Active(t)) continue;
    std::mt19937_64& rng = spike_streams_[i];
    const bool hit = std::uniform_real_distribution<double>(0.0, 1.0)(rng) < c.spike[i].probability;
    for (int k = 0; k < n; ++k) {
      const double sign = std::bernoulli_distribution(0.5)(rng) ? 1.0 : -1.0;
      if (hit && f.spike_[i].channel[k]) values[k] += sign * c.spike[i].magnitude;
    }
    changed |= hit;
  }
  for (std::size_t i = 0; i < c.saturation.size(); ++i) {
    if (f.saturation_[i].signal != signal || !c.saturation[i].Active(t)) continue;
    const double range = c.saturation[i].range;
    for (int k = 0; k < n; ++k) {
      if (!f.saturation_[i].channel[k] || std::abs(values[k]) < range) continue;
      values[k] = std::clamp(values[k], -range, range);
      saturated = true;
    }
  }
  changed |= saturated;
  std::vector<double>& last = last_[signal];
  for (std::size_t i = 0; i < c.dropout.size(); ++i) {
    if (f.dropout_[i].signal != signal || !c.dropout[i].Active(t)) continue;
    const bool lost = std::uniform_real_distribution<double>(0.0, 1.0)(dropout_streams_[i]) < c.dropout[i].probability;
    if (!lost) continue;
    // Stale: the last reading delivered comes again (NaN before there was one).
    stale = c.dropout[i].mode == "stale" && has_last_[signal];
    for (int k = 0; k < n; ++k) values[k] = stale ? last[k] : std::numeric_limits<double>::quiet_NaN();
    changed = true;
    break;
  }
  std::copy(values, values + n, last.begin());
  has_last_[signal] = 1;
  faulty_samples_ += changed ? 1 : 0;
  return {saturated && !stale, stale};
}

}  // namespace counterpoise

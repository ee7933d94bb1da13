// Sensor faults injected into a plant's readings (config `plant.<type>.faults`), seeded.
//
// A plant names its signals (e.g. "r_wrist_ft.force" with channels x, y, z, or "encoder" with one
// channel per joint) and passes every reading through Apply() after its noise. Each fault acts on
// one signal during a window of time; the random ones (dropouts, spikes) draw on their own
// substreams, so adding a fault never changes the noise or the other faults a run sees.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "core/framework/config.h"
#include "core/framework/random.h"

namespace counterpoise {

/// When and where a fault acts: one signal, some or all of its channels, from start for duration.
struct FaultWindow {
  std::string sensor;
  std::vector<std::string> channels;
  double start = 0.0;
  double duration = 0.0;

  template <class A>
  void VisitWindow(A& a, bool with_channels = true) {
    a("sensor", sensor, Doc("the signal: SENSOR.force or SENSOR.torque of an F/T sensor, encoder, encoder_velocity, gyro or accelerometer").Required());
    if (with_channels) {
      a("channels", channels, Doc("channels it affects (x, y, z, or joint names); empty: all"));
    }
    a("start", start, Doc("when it begins [s]").Min(0));
    a("duration", duration, Doc("how long it lasts; 0: to the end of the run [s]").Min(0));
  }
  bool Active(double t) const { return t >= start && (duration <= 0 || t < start + duration); }
};

struct BiasFault : FaultWindow {
  double value = 0.0;
  template <class A>
  void Visit(A& a) {
    VisitWindow(a);
    a("value", value, Doc("offset added to every reading in the window").Required());
  }
};

struct DriftFault : FaultWindow {
  double rate = 0.0;
  template <class A>
  void Visit(A& a) {
    VisitWindow(a);
    a("rate", rate, Doc("the offset grows by this much per second from start [unit/s]").Required());
  }
};

struct SaturationFault : FaultWindow {
  double range = 0.0;
  template <class A>
  void Visit(A& a) {
    VisitWindow(a);
    a("range", range, Doc("readings are clipped to ±range, and the sensor reports saturation").Required().Greater(0));
  }
};

struct DropoutFault : FaultWindow {
  double probability = 1.0;
  std::string mode = "nan";
  template <class A>
  void Visit(A& a) {
    VisitWindow(a, /*with_channels=*/false);
    a("probability", probability, Doc("chance that a sample in the window is lost").Min(0).Max(1));
    a("mode", mode, Doc("a lost sample reads NaN, or repeats the last one delivered").OneOf({"nan", "stale"}));
  }
};

struct SpikeFault : FaultWindow {
  double probability = 0.01;
  double magnitude = 0.0;
  template <class A>
  void Visit(A& a) {
    VisitWindow(a);
    a("probability", probability, Doc("chance that a sample in the window carries a spike").Min(0).Max(1));
    a("magnitude", magnitude, Doc("size of a spike, added with a random sign to each channel").Required().Greater(0));
  }
};

/// A short contact force on a link (someone bumps the basket). A physical force: every sensor
/// between the link and the ground feels it.
struct BumpFault {
  std::string link;
  double start = 0.0;
  double duration = 0.05;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  template <class A>
  void Visit(A& a) {
    a("link", link, Doc("the link it pushes, at its origin; empty: the link of the payload wrist sensor"));
    a("start", start, Doc("when it begins [s]").Min(0));
    a("duration", duration, Doc("how long it lasts [s]").Greater(0));
    a("force", force, Doc("the force, world axes [N]"));
  }
};

struct SensorFaultsConfig {
  std::vector<BiasFault> bias;
  std::vector<DriftFault> drift;
  std::vector<SaturationFault> saturation;
  std::vector<DropoutFault> dropout;
  std::vector<SpikeFault> spike;
  std::vector<BumpFault> bump;

  template <class A>
  void Visit(A& a) {
    a("bias", bias, Doc("bias steps: a constant offset from start"));
    a("drift", drift, Doc("slow drifts: an offset that grows linearly from start"));
    a("saturation", saturation, Doc("a range the readings are clipped to"));
    a("dropout", dropout, Doc("lost samples: NaN, or the last sample repeated"));
    a("spike", spike, Doc("single-sample spikes at random"));
    a("bump", bump, Doc("short contact forces on a link"));
  }
  bool empty() const {
    return bias.empty() && drift.empty() && saturation.empty() && dropout.empty() && spike.empty() && bump.empty();
  }
};

/// A plant's signal: its name and the names of its channels.
struct SignalSpec {
  std::string name;
  std::vector<std::string> channels;
};

/// The faults of a config resolved against a plant's signals. Built once with the plant, then
/// const; the per-run state (random streams, last readings) lives in SensorFaults::Run.
class SensorFaults {
 public:
  /// Throws InputError at `key_path`.<kind>[i].sensor or .channels for a name the plant lacks.
  SensorFaults(const SensorFaultsConfig& config, std::vector<SignalSpec> signals, const std::string& key_path);

  /// Index of a signal in the constructor's list.
  int signal(const std::string& name) const;

  class Run {
   public:
    /// What the sensor knows about a reading beyond its values.
    struct Flags {
      bool saturated = false;  ///< a saturation fault clipped a channel (the sensor's status says so)
      bool stale = false;      ///< the reading is the last one delivered, again (its time stamp is old)
    };

    /// Applies the faults of `signal` at time t to its readings, in place. Allocation-free.
    Flags Apply(int signal, double t, double* values);

    /// Readings the faults changed so far (a reading hit by two faults counts once).
    long faulty_samples() const { return faulty_samples_; }

   private:
    friend class SensorFaults;
    const SensorFaults* faults_ = nullptr;
    std::vector<std::mt19937_64> dropout_streams_, spike_streams_;
    std::vector<std::vector<double>> last_;  // per signal: the last reading delivered
    std::vector<char> has_last_;
    long faulty_samples_ = 0;
  };

  Run Start(const RandomStreams& random) const;

  bool empty() const { return config_.empty(); }

 private:
  struct Target {
    int signal = -1;
    std::vector<char> channel;  // 1 where the fault acts
  };
  Target Resolve(const FaultWindow& fault, const std::string& where) const;

  SensorFaultsConfig config_;
  std::vector<SignalSpec> signals_;
  std::vector<Target> bias_, drift_, saturation_, dropout_, spike_;
};

}  // namespace counterpoise

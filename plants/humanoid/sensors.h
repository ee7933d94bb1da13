// The plant's sensors: the F/T sensors' mounts, the raw readings (weld reactions, encoders, IMU),
// their noise and their faults. Separate because it changes with what a sensor measures and how it
// errs, not with how the robot moves.
#pragma once

#include <Simbody.h>

#include <string>
#include <vector>

#include "core/framework/random.h"
#include "core/framework/sensor_noise.h"
#include "core/framework/types.h"
#include "core/sensing/sensor_faults.h"

namespace counterpoise::humanoid {

class HumanoidPlant;

struct Sensor {
  std::string name;
  int link = -1;
  SimTK::MobilizedBody body;  // the distal link's body (the weld's child)
  SimTK::Transform X_BS;      // sensor frame in that body
};

/// The signals faults can act on, in the order SensorReadout::Read() indexes them: each F/T
/// sensor's force and torque, then the encoders, encoder velocities, gyro and accelerometer.
std::vector<SignalSpec> FaultSignals(const std::vector<Sensor>& sensors, const std::vector<std::string>& joint_names);
/// The index of the encoders among FaultSignals().
inline int EncoderSignal(const std::vector<Sensor>& sensors) { return 2 * static_cast<int>(sensors.size()); }

/// One run's sensor readings: the noise streams, the faults' state and the stamps of readings.
class SensorReadout {
 public:
  SensorReadout(const HumanoidPlant& plant, const RandomStreams& random);

  /// What every sensor reads in `state`, with noise and faults.
  /// With latency_ticks = L, the readings measured L reads ago (the first ones until there are
  /// L), at this read's time: one read per control tick.
  SensorSnapshot Read(const SimTK::State& state);

 private:
  SensorSnapshot Measure(const SimTK::State& state);

  const HumanoidPlant& plant_;
  NoiseSource encoder_noise_, velocity_noise_, gyro_noise_, accel_noise_, tilt_noise_;
  bool tilted_ = false;                 // imu_tilt has a bias or noise
  std::vector<SensorSnapshot> delayed_;  // latency: the last latency_ticks + 1 readings, a ring
  std::size_t reads_ = 0;
  SensorFaults::Run faults_;
  std::vector<double> delivered_stamp_;  // per F/T sensor: the time stamp of the last reading
  std::vector<NoiseSource> ft_force_noise_, ft_torque_noise_;
  SimTK::Vector_<SimTK::SpatialVec> reactions_;
};

}  // namespace counterpoise::humanoid

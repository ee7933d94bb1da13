// What the host does with sensor readings before an estimator or a controller sees them.
//
// Real sensors lose samples (NaN, or the last packet repeated) and clip at their range. The host
// screens every reading once, so that no plugin has to: a non-finite encoder, IMU or ZMP value is
// replaced by the last finite one (the ZMP marked invalid instead); a wrist sample that is
// non-finite or stale (measured no later than the one before) never reaches the estimator, whose last estimate stands; while the wrist
// sensor reports saturation the estimate is marked invalid. Every case is counted.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/framework/payload_estimator.h"
#include "core/framework/types.h"

namespace counterpoise {

enum class SampleVerdict { kUsable, kNonFinite, kStale, kSaturated };

struct ScreenCounts {
  long wrist_nonfinite = 0;   ///< wrist samples skipped: a NaN or Inf in them
  long wrist_stale = 0;       ///< wrist samples skipped: measured no later than the one before
  long wrist_saturated = 0;   ///< wrist samples skipped: the sensor reported saturation
  long sensor_repairs = 0;    ///< encoder and IMU readings replaced by their last finite value
  long zmp_invalid = 0;       ///< ZMP readings that were not finite
};

/// Per-run state of the screen (the last good readings), for a plant with `wrists` wrist sensors.
class SensorScreen {
 public:
  explicit SensorScreen(std::size_t wrists = 1) : last_t_(wrists, 0.0), has_sample_(wrists, 0) {}

  /// Repairs a snapshot's joint and IMU readings in place (see the file comment).
  void Repair(SensorSnapshot* s);

  /// Marks the host's ZMP invalid when it is not finite (an F/T reading that was not), and counts it.
  void ScreenZmp(Zmp* zmp);

  /// The verdict on a sample of wrist sensor `wrist`; remembers its time to recognise that
  /// sensor's next one as stale.
  SampleVerdict Screen(const WristSample& s, std::size_t wrist = 0);

  /// One estimator update behind the screen, for wrist sensor `wrist`. `estimate` is the last
  /// estimate on entry and the current one on return.
  void UpdateEstimate(const PayloadEstimator& estimator, const EstimatorInput& input, ComponentState& state,
                      PayloadEstimate* estimate, std::size_t wrist = 0);

  const ScreenCounts& counts() const { return counts_; }

 private:
  Eigen::VectorXd q_, qd_;
  ImuSample imu_;
  bool has_joints_ = false, has_imu_ = false;
  std::vector<double> last_t_;   // per wrist sensor
  std::vector<char> has_sample_;  // per wrist sensor
  ScreenCounts counts_;
};

}  // namespace counterpoise

#include "core/sensing/sensor_screen.h"

#include <algorithm>
#include <cmath>

#include "core/framework/errors.h"

namespace counterpoise {

namespace {

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

bool Finite(const WristSample& s) {
  if (!std::isfinite(s.t) || !Finite(s.wrench.force) || !Finite(s.wrench.torque) || !Finite(s.gravity)) return false;
  return !s.has_motion || (Finite(s.accel) && Finite(s.omega) && Finite(s.alpha));
}

// Replaces each non-finite entry of `v` by the same entry of `last`, then remembers `v`.
template <class V>
long RepairEntries(V& v, V& last, bool has_last) {
  long repaired = 0;
  for (int i = 0; i < v.size(); ++i) {
    if (std::isfinite(v[i])) continue;
    v[i] = has_last ? last[i] : 0.0;
    ++repaired;
  }
  last = v;
  return repaired;
}

}  // namespace

void SensorScreen::Repair(SensorSnapshot* s) {
  if (!has_joints_) {
    q_.setZero(s->joints.q.size());
    qd_.setZero(s->joints.qd.size());
  }
  counts_.sensor_repairs += RepairEntries(s->joints.q, q_, has_joints_);
  counts_.sensor_repairs += RepairEntries(s->joints.qd, qd_, has_joints_);
  has_joints_ = true;

  if (!s->imu.orientation.coeffs().allFinite()) {
    // An orientation is repaired whole: a quaternion mixed from two readings is no rotation.
    s->imu.orientation = imu_.orientation;
    ++counts_.sensor_repairs;
  }
  counts_.sensor_repairs += RepairEntries(s->imu.angular_velocity, imu_.angular_velocity, has_imu_);
  counts_.sensor_repairs += RepairEntries(s->imu.specific_force, imu_.specific_force, has_imu_);
  imu_.orientation = s->imu.orientation;
  has_imu_ = true;
}

void SensorScreen::ScreenZmp(Zmp* zmp) {
  if (zmp->valid && !(zmp->position.allFinite() && std::isfinite(zmp->normal_force))) {
    zmp->valid = false;
    ++counts_.zmp_invalid;
  }
}

SampleVerdict SensorScreen::Screen(const WristSample& s, std::size_t wrist) {
  CP_CHECK(wrist < last_t_.size(), "the screen was made for every wrist sensor");
  if (!Finite(s)) {
    ++counts_.wrist_nonfinite;
    return SampleVerdict::kNonFinite;
  }
  // A sample measured no later than the one before is a packet delivered again (equal readings
  // with fresh time stamps are not: a quantized sensor under a still load repeats its values).
  const bool stale = has_sample_[wrist] && s.t <= last_t_[wrist];
  last_t_[wrist] = std::max(last_t_[wrist], s.t);
  has_sample_[wrist] = 1;
  if (s.saturated) {
    ++counts_.wrist_saturated;
    return SampleVerdict::kSaturated;
  }
  if (stale) {
    ++counts_.wrist_stale;
    return SampleVerdict::kStale;
  }
  return SampleVerdict::kUsable;
}

void SensorScreen::UpdateEstimate(const PayloadEstimator& estimator, const EstimatorInput& input,
                                  ComponentState& state, PayloadEstimate* estimate, std::size_t wrist) {
  switch (Screen(input.sample, wrist)) {
    case SampleVerdict::kUsable:
      *estimate = estimator.Update(input, state);
      break;
    case SampleVerdict::kSaturated:
      // A clipped wrench says only that the load is at least this heavy: nothing to trust.
      estimate->valid = false;
      break;
    case SampleVerdict::kNonFinite:
    case SampleVerdict::kStale:
      break;  // the last estimate stands
  }
}

}  // namespace counterpoise

#include "core/model/walking_pattern.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/framework/errors.h"

namespace counterpoise {
namespace {

FootSide ParseFoot(const std::string& name) { return name == "left" ? FootSide::kLeft : FootSide::kRight; }
FootSide Other(FootSide foot) { return foot == FootSide::kLeft ? FootSide::kRight : FootSide::kLeft; }
int Index(FootSide foot) { return static_cast<int>(foot); }

double WrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

// The minimum-jerk blend from 0 to 1 over u in [0, 1]: zero velocity and acceleration at both ends.
double Blend(double u) { return u * u * u * (10.0 + u * (-15.0 + 6.0 * u)); }
double BlendRate(double u) { return 30.0 * u * u * (1.0 - u) * (1.0 - u); }

// The swing lift over u in [0, 1]: 0 at both ends with zero velocity, 1 at u = ½. It leaves and
// meets the floor with a finite acceleration (32 in u), not a zero one: near an end the sole is
// then (1 − u)² from the floor, not (1 − u)³, so a sag or tracking error ε of the real sole moves
// its contact by √(ε/16h) of the single support rather than ∛(ε/64h). For ε = 0.5 mm and
// h = 4 cm that is 18 ms of a 0.64 s single support instead of 37 ms (docs/walking.md).
double Lift(double u) { return 16.0 * u * u * (1.0 - u) * (1.0 - u); }
double LiftRate(double u) { return 32.0 * u * (1.0 - u) * (1.0 - 2.0 * u); }

Eigen::Vector2d Xy(const Eigen::Vector3d& v) { return v.head<2>(); }

}  // namespace

const char* FootName(FootSide foot) { return foot == FootSide::kLeft ? "left" : "right"; }

bool WalkingPlanConfig::FootstepsAlternate() const { return FootstepsExpected().empty(); }

std::string WalkingPlanConfig::FootstepsExpected() const {
  std::string expected = first_swing;
  for (std::size_t i = 0; i < footsteps.size(); ++i) {
    if (footsteps[i].foot != expected) {
      return "feet that alternate, starting with first_swing (" + first_swing + "); footstep " +
             std::to_string(i + 1) + " moves the " + footsteps[i].foot + " foot where the " + expected +
             " one was due";
    }
    expected = expected == "left" ? "right" : "left";
  }
  return {};
}

WalkingPattern::WalkingPattern(const WalkingPlanConfig& plan, const Stance& stance, double com_height,
                               double gravity)
    : initial_stance_(stance), final_stance_(stance) {
  CP_CHECK(com_height > 0 && gravity > 0, "a walking pattern needs a CoM above the soles and gravity");
  CP_CHECK(plan.FootstepsAlternate(), plan.FootstepsExpected());
  omega_ = std::sqrt(gravity / com_height);
  const double double_support = plan.double_support * plan.step_duration;
  single_support_ = plan.step_duration - double_support;
  swing_height_ = plan.swing_height;

  // The initial stance frame: midway between the sole centres, heading the feet's mean yaw.
  const Eigen::Vector3d left = stance.sole_centre[Index(FootSide::kLeft)];
  const Eigen::Vector3d right = stance.sole_centre[Index(FootSide::kRight)];
  const Eigen::Vector3d origin = 0.5 * (left + right);
  const double heading = std::atan2(std::sin(stance.yaw[0]) + std::sin(stance.yaw[1]),
                                    std::cos(stance.yaw[0]) + std::cos(stance.yaw[1]));
  const auto to_world = [&](double x, double y) {
    const double c = std::cos(heading), s = std::sin(heading);
    return Eigen::Vector3d(origin.x() + c * x - s * y, origin.y() + s * x + c * y, origin.z());
  };

  // Footsteps in the initial stance frame.
  std::vector<FootstepConfig> local = plan.footsteps;
  if (local.empty()) {
    const double width = plan.step_width > 0 ? plan.step_width : Xy(left - right).norm();
    FootSide foot = ParseFoot(plan.first_swing);
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    double yaw = 0.0;
    for (int i = 1; i <= plan.steps; ++i) {
      // The last footstep closes the feet side by side, beside the one before it.
      if (i < plan.steps) {
        yaw = i * plan.turn;
        centre += plan.step_length * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
      }
      const double side = foot == FootSide::kLeft ? 0.5 * width : -0.5 * width;
      FootstepConfig step;
      step.foot = FootName(foot);
      step.x = centre.x() - side * std::sin(yaw);
      step.y = centre.y() + side * std::cos(yaw);
      step.yaw = yaw;
      local.push_back(step);
      foot = Other(foot);
    }
  }

  // The ZMP's corners: (time, point). Standing, the shift onto the first support foot, then per
  // step its single support over the support foot and the shift onto the new one; the last shift
  // ends midway between the final feet.
  std::vector<std::pair<double, Eigen::Vector2d>> corners;
  const Eigen::Vector2d start_centre = Xy(origin);
  corners.emplace_back(0.0, start_centre);
  corners.emplace_back(plan.start_time, start_centre);
  double t = plan.start_time;
  for (std::size_t i = 0; i < local.size(); ++i) {
    const FootSide swing = ParseFoot(local[i].foot);
    const Eigen::Vector2d support = Xy(final_stance_.sole_centre[Index(Other(swing))]);
    t += double_support;
    corners.emplace_back(t, support);  // the shift before this step ends over the support foot
    Footstep step;
    step.foot = swing;
    step.position = to_world(local[i].x, local[i].y);
    step.yaw = WrapAngle(heading + local[i].yaw);
    step.lift_off = t;
    t += single_support_;
    step.touch_down = t;
    corners.emplace_back(t, support);
    footsteps_.push_back(step);
    final_stance_.sole_centre[Index(swing)] = step.position;
    final_stance_.yaw[Index(swing)] = step.yaw;
  }
  t += double_support;
  const Eigen::Vector2d end_centre =
      0.5 * (Xy(final_stance_.sole_centre[0]) + Xy(final_stance_.sole_centre[1]));
  corners.emplace_back(t, end_centre);
  duration_ = t + plan.end_time;

  // Segments between corners; the DCM backward from rest over the final centre, then the CoM
  // forward from rest on the initial DCM.
  for (std::size_t k = 0; k + 1 < corners.size(); ++k) {
    Segment s;
    s.start = corners[k].first;
    s.length = corners[k + 1].first - corners[k].first;
    s.zmp_start = corners[k].second;
    s.zmp_rate = (corners[k + 1].second - corners[k].second) / s.length;
    segments_.push_back(s);
  }
  Eigen::Vector2d dcm_end = corners.back().second;
  for (std::size_t k = segments_.size(); k-- > 0;) {
    Segment& s = segments_[k];
    const Eigen::Vector2d zmp_end = s.zmp_start + s.zmp_rate * s.length;
    s.dcm_tail = dcm_end - zmp_end - s.zmp_rate / omega_;
    dcm_end = s.zmp_start + s.zmp_rate / omega_ + std::exp(-omega_ * s.length) * s.dcm_tail;
  }
  Eigen::Vector2d com = dcm_end;  // the DCM at t = 0: the CoM starts there, at rest
  for (Segment& s : segments_) {
    const double decay = std::exp(-omega_ * s.length);
    s.com_transient = com - s.zmp_start - 0.5 * decay * s.dcm_tail;
    com = s.zmp_start + s.zmp_rate * s.length + 0.5 * s.dcm_tail + decay * s.com_transient;
  }
  Segment rest;
  rest.start = corners.back().first;
  rest.length = std::numeric_limits<double>::infinity();
  rest.zmp_start = corners.back().second;
  rest.zmp_rate.setZero();
  rest.dcm_tail.setZero();
  rest.com_transient = com - rest.zmp_start;
  segments_.push_back(rest);
}

WalkingReference WalkingPattern::Evaluate(double t) const {
  t = std::max(t, 0.0);
  const auto after = std::upper_bound(segments_.begin(), segments_.end(), t,
                                      [](double time, const Segment& s) { return time < s.start; });
  const Segment& s = *std::prev(after);
  const double tau = t - s.start;
  // The final segment has no tail; its infinite length would make 0·e^{-∞} a NaN.
  const double rise = std::isfinite(s.length) ? std::exp(omega_ * (tau - s.length)) : 0.0;
  const double decay = std::exp(-omega_ * tau);
  WalkingReference out;
  out.zmp = s.zmp_start + s.zmp_rate * tau;
  out.dcm = out.zmp + s.zmp_rate / omega_ + rise * s.dcm_tail;
  out.com = out.zmp + 0.5 * rise * s.dcm_tail + decay * s.com_transient;
  out.com_velocity = s.zmp_rate + 0.5 * omega_ * rise * s.dcm_tail - omega_ * decay * s.com_transient;
  out.com_acceleration = omega_ * omega_ * (out.com - out.zmp);
  EvaluateFeet(t, out);
  return out;
}

void WalkingPattern::EvaluateFeet(double t, WalkingReference& out) const {
  for (int f = 0; f < 2; ++f) {
    FootReference& foot = out.feet[f];
    foot.position = initial_stance_.sole_centre[f];
    foot.yaw = initial_stance_.yaw[f];
  }
  for (std::size_t i = 0; i < footsteps_.size(); ++i) {
    const Footstep& step = footsteps_[i];
    if (step.lift_off > t) break;
    out.step = static_cast<int>(i) + 1;
    FootReference& foot = out.feet[Index(step.foot)];
    if (t >= step.touch_down) {
      foot.position = step.position;
      foot.yaw = step.yaw;
      continue;
    }
    const double u = (t - step.lift_off) / single_support_;
    const double rate = 1.0 / single_support_;
    const Eigen::Vector3d from = foot.position;
    const double yaw_change = WrapAngle(step.yaw - foot.yaw);
    foot.position = from + Blend(u) * (step.position - from);
    foot.position.z() += swing_height_ * Lift(u);
    foot.velocity = BlendRate(u) * rate * (step.position - from);
    foot.velocity.z() += swing_height_ * LiftRate(u) * rate;
    foot.yaw = WrapAngle(foot.yaw + Blend(u) * yaw_change);
    foot.yaw_rate = BlendRate(u) * rate * yaw_change;
    foot.support = false;
    out.single_support = true;
  }
}

}  // namespace counterpoise

#include "core/sensing/host_sensing.h"

#include <spdlog/spdlog.h>

#include <cmath>

#include "core/framework/errors.h"

namespace counterpoise {

namespace {

// The floor's push on a foot is what counts it as a support: the ZMP's own contact threshold.
constexpr double kMinNormalForce = 10.0;  // [N], CalcZmpFromAnkleSensors' default

int SensorIndex(const PlantInfo& info, const std::string& name) {
  for (std::size_t i = 0; i < info.force_torque_sensors.size(); ++i) {
    if (info.force_torque_sensors[i] == name) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

void TakeRawReadings(SensorSnapshot&& raw, SensorSnapshot* into) {
  into->t = raw.t;
  into->joints.q.swap(raw.joints.q);
  into->joints.qd.swap(raw.joints.qd);
  into->imu = raw.imu;
  into->force_torque.swap(raw.force_torque);
}

HostSensing::HostSensing(const PlantInfo& info, const RobotModel* robot)
    : robot_(robot), gravity_(0, 0, -info.gravity) {
  for (const ForcePlate& plate : info.force_plates) {
    const int sensor = SensorIndex(info, plate.sensor);
    CP_CHECK(sensor >= 0, "force plate '" + plate.sensor + "' is one of the plant's F/T sensors");
    plates_.push_back(sensor);
  }
  if (robot != nullptr) {
    const RobotDescription& r = robot->robot;
    const ModelDescription& desc = robot->description;
    model_ = std::make_unique<KinematicModel>(r);
    root_frame_ = std::make_unique<KinematicData>(*model_);
    world_ = std::make_unique<KinematicData>(*model_);
    imu_link_ = r.FindLink(desc.imu_link.empty() ? desc.pelvis_link : desc.imu_link);
    CP_CHECK(imu_link_ >= 0, "the IMU link was checked at load");
    auto sensor_description = [&](const std::string& name) -> const SensorDescription* {
      for (const auto& s : desc.sensors) {
        if (s.name == name) return &s;
      }
      return nullptr;
    };
    for (const auto& f : desc.feet) {
      Foot foot;
      foot.link = r.FindLink(f.link);
      for (const auto& s : desc.sensors) {
        if (r.FindLink(s.link) != foot.link) continue;
        foot.sensor = SensorIndex(info, s.name);
        foot.sensor_in_link = Pose::FromXyzRpy(s.position, s.rpy);
      }
      feet_.push_back(foot);
    }
    for (const auto& name : info.wrist_sensors) {
      const SensorDescription* s = sensor_description(name);
      CP_CHECK(s != nullptr, "wrist sensor '" + name + "' is in the model description");
      WristKinematicsModel wk;
      wk.model = model_.get();
      wk.sensor_link = r.FindLink(s->link);
      wk.sensor_in_link = Pose::FromXyzRpy(s->position, s->rpy);
      wk.imu_link = imu_link_;
      wk.gravity = info.gravity;
      wrists_.push_back({SensorIndex(info, name), WristKinematics(wk)});
      CP_CHECK(wrists_.back().sensor >= 0, "wrist sensor '" + name + "' is one of the plant's F/T sensors");
    }
  }
  CP_CHECK(robot == nullptr || !feet_.empty(), "a model has feet (checked at load)");
  normal_force_.assign(feet_.size(), 0.0);
  for (const Foot& foot : feet_) {
    if (foot.sensor >= 0) ankles_.emplace_back();
  }
  for (const ForcePlate& plate : info.force_plates) {
    AnkleSensorReading a;
    a.sensor_in_world.rotation = plate.rotation;
    a.sensor_in_world.translation = plate.position;
    a.foot_mass = 0.0;  // a plate reads the floor's wrench itself
    ankles_.push_back(a);
  }
}

void HostSensing::UpdateBase(SensorSnapshot* s) {
  const KinematicModel& model = *model_;
  UpdateKinematics(model, s->joints.q, Pose(), root_frame_.get());
  Pose base;
  base.rotation.noalias() = s->imu.orientation.toRotationMatrix() * root_frame_->pose[imu_link_].rotation.transpose();
  if (support_ < 0) {
    // The world the robot stands in at the start, and the foot the floor pushes hardest.
    base.translation = CalcStandingRootPose(*robot_, s->joints.q).translation;
    UpdateKinematics(model, s->joints.q, base, world_.get());
    UpdateSubtrees(model, {}, world_.get());
    support_ = std::max(0, ReadFeet(*s));
    anchor_ = world_->pose[feet_[support_].link].translation;
  }
  base.translation = anchor_ - base.rotation * root_frame_->pose[feet_[support_].link].translation;
  UpdateKinematics(model, s->joints.q, base, world_.get());
  UpdateSubtrees(model, {}, world_.get());
  s->base.rotation = base.rotation;
  s->base.position = base.translation;
  s->base.support_foot = support_;
  s->base.valid = true;
}

int HostSensing::ReadFeet(const SensorSnapshot& s) {
  int most = -1;
  std::size_t next = 0;
  for (std::size_t f = 0; f < feet_.size(); ++f) {
    const Foot& foot = feet_[f];
    normal_force_[f] = 0.0;
    if (foot.sensor < 0) continue;
    AnkleSensorReading& a = ankles_[next++];
    a.wrench = s.force_torque[foot.sensor].wrench;
    a.sensor_in_world = world_->pose[foot.link] * foot.sensor_in_link;
    a.foot_mass = world_->subtree_mass[foot.link];
    a.foot_com = a.foot_mass > 0 ? Eigen::Vector3d(world_->subtree_moment[foot.link] / a.foot_mass)
                                 : a.sensor_in_world.translation;
    normal_force_[f] = CalcFloorWrench(a, gravity_).force.z();
    if (most < 0 || normal_force_[f] > normal_force_[most]) most = static_cast<int>(f);
  }
  return most;
}

void HostSensing::Update(SensorSnapshot* s) {
  if (model_) {
    UpdateBase(s);
    const int most = ReadFeet(*s);
    // A support foot the floor no longer carries hands over to the one it carries most; the new
    // one is anchored where the estimate puts it now, so the base estimate stays continuous.
    if (normal_force_[support_] < kMinNormalForce && most >= 0 && most != support_ &&
        normal_force_[most] >= kMinNormalForce) {
      support_ = most;
      anchor_ = world_->pose[feet_[support_].link].translation;
      s->base.support_foot = support_;
    }
    s->wrists.resize(wrists_.size());
    for (std::size_t w = 0; w < wrists_.size(); ++w) {
      const ForceTorqueSample& ft = s->force_torque[wrists_[w].sensor];
      WristSample& sample = s->wrists[w];
      sample = wrists_[w].kinematics.Update(s->t, ft.wrench, *world_, s->joints.qd, s->imu);
      sample.saturated = ft.saturated;
      sample.t = ft.stamp;
    }
  } else {
    s->base = BaseEstimate{};
    s->wrists.clear();
  }
  // The plates sit after the ankle sensors, their poses set once.
  for (std::size_t p = 0; p < plates_.size(); ++p) {
    ankles_[ankles_.size() - plates_.size() + p].wrench = s->force_torque[plates_[p]].wrench;
  }
  s->zmp = CalcZmpFromAnkleSensors(ankles_, gravity_, kMinNormalForce);
}

PayloadEstimate GateEstimate(const EstimateGateConfig& config, const std::string& hand, double t,
                             const PayloadEstimate& estimate, EstimateGateState* state) {
  if (estimate.valid) {
    state->held = estimate;
    state->invalid_since = -1.0;
    if (state->fallback) {
      state->fallback = false;
      spdlog::info("{}: valid payload estimate again at t = {:.3f} s", hand, t);
    }
    return estimate;
  }
  if (!state->held.valid) return estimate;  // nothing to fall back from
  if (state->invalid_since < 0) state->invalid_since = t;
  if (!state->fallback && t - state->invalid_since > config.timeout) {
    state->fallback = true;
    spdlog::warn("{}: no valid payload estimate since t = {:.3f} s; estimate given up (estimate_gate.timeout {:g} s)",
                 hand, state->invalid_since, config.timeout);
  }
  if (state->fallback) {
    PayloadEstimate none = state->held;
    none.valid = false;
    return none;
  }
  return state->held;
}

}  // namespace counterpoise

#include "core/model/payload_math.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

namespace counterpoise {
namespace {

// I·v = L(v)·p for the inertia vector p = (xx, yy, zz, xy, xz, yz).
Eigen::Matrix<double, 3, 6> InertiaTimesVectorMap(const Eigen::Vector3d& v) {
  Eigen::Matrix<double, 3, 6> L;
  L << v.x(), 0, 0, v.y(), v.z(), 0,  //
      0, v.y(), 0, v.x(), 0, v.z(),   //
      0, 0, v.z(), 0, v.x(), v.y();
  return L;
}

}  // namespace

double CalcStaticMass(const Eigen::Vector3d& force, const Eigen::Vector3d& total_acceleration) {
  const double a2 = total_acceleration.squaredNorm();
  if (a2 <= 0) return 0.0;
  return std::sqrt(force.squaredNorm() / a2);
}

double CalcSignedStaticMass(const Eigen::Vector3d& force, const Eigen::Vector3d& total_acceleration) {
  const double a2 = total_acceleration.squaredNorm();
  if (a2 <= 0) return 0.0;
  return force.dot(total_acceleration) / a2;
}

Eigen::Vector3d CalcStaticCom(const Wrench& wrench) {
  const double f2 = wrench.force.squaredNorm();
  if (f2 <= 0) return Eigen::Vector3d::Zero();
  return wrench.force.cross(wrench.torque) / f2;
}

Eigen::Vector3d CalcStaticCom(const Wrench& wrench, const Eigen::Vector3d& prior) {
  const Eigen::Vector3d axis = wrench.force.normalized();
  return CalcStaticCom(wrench) + axis * axis.dot(prior);
}

Wrench CalcBodyWrench(const RigidBodyInertia& body, const WristSample& s) {
  Wrench w;
  const Eigen::Vector3d& c = body.com;
  w.force = body.mass * (s.gravity - s.accel - s.alpha.cross(c) - s.omega.cross(s.omega.cross(c)));
  w.torque = c.cross(w.force) - body.inertia * s.alpha - s.omega.cross(body.inertia * s.omega);
  return w;
}

Wrench CalcStaticBodyWrench(const RigidBodyInertia& body, const Eigen::Vector3d& gravity) {
  Wrench w;
  w.force = body.mass * gravity;
  w.torque = body.com.cross(w.force);
  return w;
}

Wrench CompensateTool(const WristSample& sample, const RigidBodyInertia& tool, const Wrench& bias) {
  const Wrench t = sample.has_motion ? CalcBodyWrench(tool, sample) : CalcStaticBodyWrench(tool, sample.gravity);
  Wrench w;
  w.force = sample.wrench.force - bias.force - t.force;
  w.torque = sample.wrench.torque - bias.torque - t.torque;
  return w;
}

Eigen::Matrix3d InertiaFromVector(const Eigen::Matrix<double, 6, 1>& p) {
  Eigen::Matrix3d I;
  I << p[0], p[3], p[4], p[3], p[1], p[5], p[4], p[5], p[2];
  return I;
}

std::string CheckPhysicalInertia(const Eigen::Matrix3d& inertia, bool allow_zero) {
  const auto number = [](double v) {
    std::ostringstream out;
    out.precision(6);
    out << v;
    return out.str();
  };
  const std::string values = "ixx " + number(inertia(0, 0)) + ", iyy " + number(inertia(1, 1)) + ", izz " +
                             number(inertia(2, 2)) + ", ixy " + number(inertia(0, 1)) + ", ixz " +
                             number(inertia(0, 2)) + ", iyz " + number(inertia(1, 2));
  if (!inertia.allFinite()) return "the inertia has a non-finite entry (" + values + ")";
  if (inertia(0, 1) != inertia(1, 0) || inertia(0, 2) != inertia(2, 0) || inertia(1, 2) != inertia(2, 1)) {
    return "the inertia is not symmetric (" + values + ")";
  }
  // Scaled to unit size first, so that no entry near the largest double overflows the solver.
  const double scale = inertia.cwiseAbs().maxCoeff();
  if (scale == 0.0) return allow_zero ? std::string() : "the inertia is zero (" + values + ")";
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(inertia / scale, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d moments = solver.eigenvalues();  // ascending, relative to `scale`
  // Rounding in a file's digits must not reject a thin rod or a flat plate.
  const double tolerance = 1e-9 * moments.sum();
  if (allow_zero ? moments[0] < -tolerance : !(moments[0] > 0.0)) {
    return std::string("the inertia is not positive ") + (allow_zero ? "semidefinite" : "definite") +
           ": smallest principal moment " + number(moments[0] * scale) + " (" + values + ")";
  }
  if (moments[2] > moments[0] + moments[1] + tolerance) {
    return "the inertia violates the triangle inequality: principal moment " + number(moments[2] * scale) +
           " exceeds the sum of the other two, " + number((moments[0] + moments[1]) * scale) + " (" + values + ")";
  }
  return {};
}

Eigen::Matrix<double, 6, 1> CalcNewtonEulerWrench(const NewtonEulerParameters& p, const WristSample& s,
                                                   Eigen::Matrix<double, 6, 4>* d_mass_com,
                                                   Eigen::Matrix<double, 6, 6>* d_inertia) {
  // f = m·(g − a − K·c) with K = [α]× + [ω]×[ω]×, linear in c.
  const Eigen::Matrix3d W = Skew(s.omega);
  const Eigen::Matrix3d K = Skew(s.alpha) + W * W;
  const Eigen::Vector3d u = s.gravity - s.accel - K * p.com;
  const Eigen::Vector3d f = p.mass * u;
  const Eigen::Matrix3d I = InertiaFromVector(p.inertia);
  const Eigen::Vector3d n = p.com.cross(f) - I * s.alpha - s.omega.cross(I * s.omega);
  Eigen::Matrix<double, 6, 1> out;
  out << f + p.bias.head<3>(), n + p.bias.tail<3>();
  if (d_mass_com != nullptr) {
    const Eigen::Matrix3d df_dc = -p.mass * K;
    d_mass_com->block<3, 1>(0, 0) = u;
    d_mass_com->block<3, 3>(0, 1) = df_dc;
    d_mass_com->block<3, 1>(3, 0) = p.com.cross(u);
    d_mass_com->block<3, 3>(3, 1) = -Skew(f) + Skew(p.com) * df_dc;
  }
  if (d_inertia != nullptr) {
    d_inertia->topRows<3>().setZero();
    d_inertia->bottomRows<3>() = -InertiaTimesVectorMap(s.alpha) - W * InertiaTimesVectorMap(s.omega);
  }
  return out;
}

RigidBodyInertia CombineMasses(const RigidBodyInertia& hand, double object_mass, const Eigen::Vector3d& object_com) {
  RigidBodyInertia link;
  link.mass = hand.mass + object_mass;
  link.com = link.mass > 0 ? (hand.mass * hand.com + object_mass * object_com) / link.mass : hand.com;
  // Parallel-axis theorem for the hand's inertia about the combined CoM; the object as a point.
  link.inertia = hand.inertia + ParallelAxisShift(hand.mass, hand.com - link.com) +
                 ParallelAxisShift(object_mass, object_com - link.com);
  return link;
}

RigidBodyInertia ResolveTool(const ToolConfig& config, const PlantInfo* plant, std::size_t wrist) {
  RigidBodyInertia tool;
  if (config.source == "config") {
    tool.mass = config.mass;
    tool.com = config.com;
    tool.inertia = config.inertia_diagonal.asDiagonal();
  } else if (config.source == "model" && plant != nullptr && wrist < plant->wrist_tool_mass.size()) {
    tool.mass = plant->wrist_tool_mass[wrist];
    tool.com = plant->wrist_tool_com[wrist];
    tool.inertia = plant->wrist_tool_inertia[wrist];
  }
  return tool;
}

std::vector<RigidBodyInertia> ResolveTools(const ToolConfig& config, const PlantInfo* plant) {
  const std::size_t wrists = plant != nullptr ? std::max<std::size_t>(1, plant->wrist_sensors.size()) : 1;
  std::vector<RigidBodyInertia> tools;
  for (std::size_t w = 0; w < wrists; ++w) tools.push_back(ResolveTool(config, plant, w));
  return tools;
}

bool TareState::Feed(double t, const Wrench& compensated, double duration) {
  if (done || duration <= 0) return false;
  if (start < 0) start = t;
  if (t - start < duration) {
    sum += ToVector(compensated);
    ++count;
    return true;
  }
  if (count > 0) {
    bias.force = sum.head<3>() / count;
    bias.torque = sum.tail<3>() / count;
  }
  done = true;
  return false;
}

double CusumThreshold(double reference, double run_length) {
  // Solve (e^{x} − x − 1) / 2k² = L for x = 2k·b by fixed point x = ln(2k²L + x + 1), which
  // converges from below in a few steps for any L of interest (L ≫ 1).
  const double k = reference;
  const double target = 2 * k * k * std::max(run_length, 1.0);
  double x = std::log(target + 1.0);
  for (int i = 0; i < 20; ++i) x = std::log(target + x + 1.0);
  return std::max(0.0, x / (2 * k) - 1.166);
}

bool ChangeDetector::Feed(double t, double z, double false_alarms_per_hour) {
  if (samples == 0) first_t = t;
  last_t = t;
  ++samples;
  if (samples < 2) return false;
  // The in-control run length of each side, in samples: half the false alarms are each side's.
  const double dt = (last_t - first_t) / static_cast<double>(samples - 1);
  if (!(dt > 0)) return false;
  // The threshold grows with the log of the run length: solved again only when the mean sample
  // interval has moved by more than 1e-6 (the threshold then moves by less than 1e-6 too).
  const double run_length = 2.0 * 3600.0 / (false_alarms_per_hour * dt);
  if (!(std::abs(run_length - threshold_run_length) <= 1e-6 * run_length)) {
    threshold = CusumThreshold(kReference, run_length);
    threshold_run_length = run_length;
  }
  if (up <= 0) up_since = t;
  if (down <= 0) down_since = t;
  up = std::max(0.0, up + z - kReference);
  down = std::max(0.0, down - z - kReference);
  if (up > threshold || down > threshold) {
    alarm_side = up > threshold ? 1 : -1;
    onset = alarm_side > 0 ? up_since : down_since;
    up = down = 0.0;
    return true;
  }
  return false;
}

Eigen::Vector3d StaticPoseGravity(int p, int poses, double g) {
  const double yaw = 2.4 * p;
  const double tilt = 1.1 * std::sin(0.7 * p) + 0.3 * static_cast<double>(p) / std::max(1, poses);
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()) *
         Eigen::Vector3d(0, 0, -g);
}

std::vector<WristSample> MakeStaticPoseLog(const StaticPoseLogSpec& spec,
                                           const std::function<RigidBodyInertia(double)>& load) {
  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const long per_pose = std::max(1L, std::lround(spec.pose_time * spec.rate));
  std::vector<WristSample> samples;
  samples.reserve(static_cast<std::size_t>(per_pose * spec.poses));
  auto quantise = [](double v, double q) { return q > 0 ? q * std::round(v / q) : v; };
  for (int p = 0; p < spec.poses; ++p) {
    for (long k = 0; k < per_pose; ++k) {
      WristSample s;
      s.t = p * spec.pose_time + static_cast<double>(k) / spec.rate;
      s.gravity = StaticPoseGravity(p, spec.poses, spec.gravity);
      RigidBodyInertia body;
      body.mass = spec.mass;
      body.com = spec.com;
      if (load) body = load(s.t);
      const Wrench w = CalcStaticBodyWrench(body, s.gravity);
      // The bias reaches force_bias/torque_bias at drift_until and stays there.
      const double before = std::min(s.t, spec.drift_until) - spec.drift_until;
      for (int i = 0; i < 3; ++i) {
        const double f = w.force[i] + spec.force_bias[i] + spec.force_drift[i] * before + spec.force_sigma * normal(rng);
        const double n =
            w.torque[i] + spec.torque_bias[i] + spec.torque_drift[i] * before + spec.torque_sigma * normal(rng);
        s.wrench.force[i] = quantise(f, spec.force_quantum);
        s.wrench.torque[i] = quantise(n, spec.torque_quantum);
      }
      samples.push_back(s);
    }
  }
  return samples;
}

}  // namespace counterpoise

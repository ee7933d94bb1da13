// The wrench relations of a held object (section III of the paper) as free functions, shared by
// every estimator, the tests and the offline tools.
//
// Conventions (core/framework/types.h, WristSample): the wrench is what the parts beyond the sensor exert on
// it, at the sensor origin, in sensor axes; g is gravity in sensor axes; a is the acceleration of
// the sensor origin (gravity excluded), ω and α the sensor frame's angular velocity and
// acceleration, all in sensor axes.
#pragma once

#include <Eigen/Core>

#include "core/framework/config.h"
#include "core/framework/types.h"
#include "core/model/spatial.h"

namespace counterpoise {

/// Eq. 6 of the paper: m = |f| / |a_total|, with a_total the object's total acceleration
/// (gravity and motion: g − a for an object on the sensor). Zero when |a_total| is zero.
double CalcStaticMass(const Eigen::Vector3d& force, const Eigen::Vector3d& total_acceleration);

/// Eq. 7 of the paper: r = (f × n) / (fᵀf) — the part of the CoM perpendicular to the force (the
/// only part one static pose observes). Zero when f is zero.
Eigen::Vector3d CalcStaticCom(const Wrench& wrench);

/// Eq. 7 with a prior: the part of the CoM perpendicular to the force from the wrench, the part
/// along the force from `prior` (what one static pose cannot see).
Eigen::Vector3d CalcStaticCom(const Wrench& wrench, const Eigen::Vector3d& prior);

/// The Newton–Euler wrench a rigid body exerts on the sensor it hangs from:
///   f = m·(g − a − α×c − ω×(ω×c)),   n = c×f − I_c·α − ω×(I_c·ω).
Wrench CalcBodyWrench(const RigidBodyInertia& body, const WristSample& sample);

/// The same for a static sensor (a = ω = α = 0): f = m·g, n = c × m·g.
Wrench CalcStaticBodyWrench(const RigidBodyInertia& body, const Eigen::Vector3d& gravity);

/// The held object's wrench: the measured one minus the sensor bias and the known tool's own
/// wrench (its full inertial wrench when the sample has motion, its weight otherwise).
Wrench CompensateTool(const WristSample& sample, const RigidBodyInertia& tool, const Wrench& bias);

/// Parameters of the Newton–Euler model: mass, CoM, inertia about the CoM as (xx, yy, zz, xy, xz,
/// yz), and a constant sensor bias (force, torque) added to the object's wrench.
struct NewtonEulerParameters {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 1> inertia = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> bias = Eigen::Matrix<double, 6, 1>::Zero();
};

/// The symmetric matrix of (xx, yy, zz, xy, xz, yz).
Eigen::Matrix3d InertiaFromVector(const Eigen::Matrix<double, 6, 1>& p);

/// The predicted sensor wrench (f, n) of the Newton–Euler model plus bias, and, when the pointers
/// are not null, its derivatives with respect to (m, c) [6×4], the inertia vector [6×6] and the bias
/// [6×6, the identity].
Eigen::Matrix<double, 6, 1> CalcNewtonEulerWrench(const NewtonEulerParameters& p, const WristSample& sample,
                                                   Eigen::Matrix<double, 6, 4>* d_mass_com = nullptr,
                                                   Eigen::Matrix<double, 6, 6>* d_inertia = nullptr);

/// A wrench as the 6-vector (f, n).
inline Eigen::Matrix<double, 6, 1> ToVector(const Wrench& w) {
  Eigen::Matrix<double, 6, 1> v;
  v << w.force, w.torque;
  return v;
}

/// Eq. 8–9 of the paper: the hand (or tool) and the held object as one virtual link.
RigidBodyInertia CombineMasses(const RigidBodyInertia& hand, double object_mass,
                               const Eigen::Vector3d& object_com);

/// The tool beyond an estimator's wrist sensor, as an estimator's config names it (shared by the
/// built-in estimators and available to plugins).
struct ToolConfig {
  std::string source = "model";
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Vector3d inertia_diagonal = Eigen::Vector3d::Zero();
  double tare_duration = 0.0;

  template <class A>
  void Visit(A& a) {
    a("source", source,
      Doc("the known part beyond the sensor: model (the plant's description of hand and basket; "
          "offline, the wrist log's tool header), config (mass, com, inertia_diagonal below) or none "
          "(a tare takes it out in the tare pose)")
          .OneOf({"model", "config", "none"}));
    a("mass", mass, Doc("tool mass, with source: config [kg]").Min(0));
    a("com", com, Doc("tool CoM in the sensor frame, with source: config [m]"));
    a("inertia_diagonal", inertia_diagonal,
      Doc("tool inertia about its CoM, sensor axes, with source: config [kg·m²]"));
    a("tare_duration", tare_duration,
      Doc("the first seconds of a run, while nothing is held, measure the sensor bias (the mean "
          "of the measured wrench minus the tool's); 0: no tare [s]")
          .Min(0));
  }
};

/// The tool a ToolConfig names beyond wrist sensor `wrist` (index into PlantInfo::wrist_sensors):
/// from `plant` (its wrist_tool_* of that sensor) for source "model" — nothing when the plant does
/// not say, which `counterpoise estimate` refuses for a log (its plant is the log's tool header,
/// docs/logs.md) — or from the config.
RigidBodyInertia ResolveTool(const ToolConfig& config, const PlantInfo* plant, std::size_t wrist);

/// ResolveTool for every wrist sensor of `plant`, in its order; one entry (the tool of wrist 0)
/// when the plant has no wrist sensor or there is no plant, so that a state for wrist 0 always
/// finds its tool.
std::vector<RigidBodyInertia> ResolveTools(const ToolConfig& config, const PlantInfo* plant);

/// Running mean of the compensated wrench while a tare is under way; the bias it measured after.
struct TareState {
  double start = -1.0;
  int count = 0;
  Eigen::Matrix<double, 6, 1> sum = Eigen::Matrix<double, 6, 1>::Zero();
  Wrench bias;
  bool done = false;

  /// Feeds one sample (already tool-compensated with zero bias); true while the tare is running,
  /// i.e. while the sample must not be used for estimation.
  bool Feed(double t, const Wrench& compensated, double duration);
};

}  // namespace counterpoise

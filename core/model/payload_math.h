// The wrench relations of a held object (section III of the paper) as free functions, shared by
// every estimator, the tests and the offline tools.
//
// Conventions (core/framework/types.h, WristSample): the wrench is what the parts beyond the sensor exert on
// it, at the sensor origin, in sensor axes; g is gravity in sensor axes; a is the acceleration of
// the sensor origin (gravity excluded), ω and α the sensor frame's angular velocity and
// acceleration, all in sensor axes.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/framework/config.h"
#include "core/framework/types.h"
#include "core/model/spatial.h"

namespace counterpoise {

/// Eq. 6 of the paper: m = |f| / |a_total|, with a_total the object's total acceleration
/// (gravity and motion: g − a for an object on the sensor). Zero when |a_total| is zero.
double CalcStaticMass(const Eigen::Vector3d& force, const Eigen::Vector3d& total_acceleration);

/// Eq. 6 signed: the projection of the force onto the total acceleration, m = fᵀa_total / |a_total|²
/// (the least-squares mass of one sample). Zero-mean, not positive, on an empty hand; zero when
/// |a_total| is zero.
double CalcSignedStaticMass(const Eigen::Vector3d& force, const Eigen::Vector3d& total_acceleration);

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

/// Why an inertia about a body's CoM is no real body's, or empty when it is one: it must be finite,
/// positive definite (semidefinite when `allow_zero`, for a point mass or a thin rod), and no
/// principal moment may exceed the sum of the other two. The reason quotes the six entries.
std::string CheckPhysicalInertia(const Eigen::Matrix3d& inertia, bool allow_zero);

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

/// The change-of-load detector every built-in estimator shares: Page's two-sided CUSUM on a
/// standardised innovation z (zero mean, unit variance while the load stays as the fit says; the
/// estimator forms it from its innovation and the innovation's predictive covariance, noise level
/// included, see docs/estimators.md). The reference is half a predictive standard deviation (it
/// detects fastest a shift of one: the smallest a single sample cannot resolve; larger shifts are
/// found sooner still) and the threshold follows from the one key, the false-alarm rate, through
/// Siegmund's approximation of the in-control run length at the mean sample interval seen so far.
struct ChangeDetectorConfig {
  double false_alarms_per_hour = 1.0;

  template <class A>
  void Visit(A& a) {
    a("false_alarms_per_hour", false_alarms_per_hour,
      Doc("how often, on average, a load that does not change is taken for a change (both "
          "directions together); sets the test's threshold [1/h]")
          .Greater(0));
  }
};

/// The CUSUM threshold h at which the in-control average run length of one side with reference
/// k is `run_length` samples (Siegmund: ARL = (e^{2kb} − 2kb − 1) / 2k², b = h + 1.166).
double CusumThreshold(double reference, double run_length);

/// The detector's state: plain data, one per estimator state.
struct ChangeDetector {
  static constexpr double kReference = 0.5;  // half of the one-sigma shift it is tuned for
  double up = 0.0, down = 0.0;                // the two one-sided statistics
  double up_since = 0.0, down_since = 0.0;    // where each last left zero: the change's onset
  double first_t = 0.0, last_t = 0.0;
  long samples = 0;
  double threshold = 0.0;
  double threshold_run_length = 0.0;  // the run length `threshold` was solved for
  double onset = 0.0;  // of the last alarm
  int alarm_side = 0;  // +1: the innovations rose, −1: they fell (at the last alarm)

  /// Feeds one standardised innovation at time t; true on an alarm (a change of load whose onset
  /// is `onset`), after which both statistics restart at zero.
  bool Feed(double t, double z, double false_alarms_per_hour);
  /// Which side is under way: +1 when `up` is the larger statistic, −1 for `down`, 0 at rest.
  int Side() const { return up > down ? 1 : (down > up ? -1 : 0); }
};

/// A wrist recording made from first principles, shaped like a wrist sensor's calibration: a load
/// held still in `poses` poses, `pose_time` apart, sampled at `rate` (one sample a pose at 1 Hz);
/// wrench = (m·g, c × m·g) in the pose's gravity, plus a sensor bias (constant, or drifting at
/// `drift` per second until `drift_until` and constant after), white noise and quantisation. The
/// gravity directions turn about two axes and spread over half a sphere. Seeded: the same spec
/// always gives the same samples.
struct StaticPoseLogSpec {
  int poses = 30;
  double pose_time = 1.0;
  double rate = 1000.0;
  double mass = 1.166;
  Eigen::Vector3d com = Eigen::Vector3d(0.01, -0.02, 0.08);
  Eigen::Vector3d force_bias = Eigen::Vector3d(12, -7, 15);
  Eigen::Vector3d torque_bias = Eigen::Vector3d(0.6, -0.3, 0.8);
  Eigen::Vector3d force_drift = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_drift = Eigen::Vector3d::Zero();
  double drift_until = 0.0;
  double force_sigma = 0.1;
  double torque_sigma = 0.005;
  double force_quantum = 0.0;
  double torque_quantum = 0.0;
  double gravity = 9.81;
  std::uint64_t seed = 1;

  template <class A>
  void Visit(A& a) {
    a("poses", poses, Doc("static poses, one after another").Min(1));
    a("pose_time", pose_time, Doc("time from one pose to the next [s]").Greater(0));
    a("rate", rate, Doc("samples a second [Hz]").Greater(0));
    a("mass", mass, Doc("the load's mass [kg]").Min(0));
    a("com", com, Doc("the load's CoM, sensor frame [m]"));
    a("force_bias", force_bias, Doc("sensor force bias at the end of the drift [N]"));
    a("torque_bias", torque_bias, Doc("sensor torque bias at the end of the drift [N·m]"));
    a("force_drift", force_drift, Doc("rate of the force bias until drift_until [N/s]"));
    a("torque_drift", torque_drift, Doc("rate of the torque bias until drift_until [N·m/s]"));
    a("drift_until", drift_until, Doc("the bias drifts until this time, then stays [s]").Min(0));
    a("force_sigma", force_sigma, Doc("white force noise [N]").Min(0));
    a("torque_sigma", torque_sigma, Doc("white torque noise [N·m]").Min(0));
    a("force_quantum", force_quantum, Doc("force resolution: readings rounded to it; 0: none [N]").Min(0));
    a("torque_quantum", torque_quantum, Doc("torque resolution; 0: none [N·m]").Min(0));
    a("seed", seed, Doc("seed of the noise"));
  }
};

/// Gravity in the sensor frame in pose `p` of `poses`.
Eigen::Vector3d StaticPoseGravity(int p, int poses, double g = 9.81);

/// The samples of a StaticPoseLogSpec; `mass_at`/`com_at`, when given, replace the spec's load at
/// each sample's time (a change of load during the recording).
std::vector<WristSample> MakeStaticPoseLog(const StaticPoseLogSpec& spec,
                                           const std::function<RigidBodyInertia(double)>& load = nullptr);

}  // namespace counterpoise

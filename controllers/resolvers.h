// The resolvers shared by the balance controllers: from a commanded CoM velocity and pelvis angular
// velocity to the joint velocities of the whole body, the feet held still.
//
// - MECoM (eq. 3–4 of the paper; Choi, Kim, Oh, You, IEEE T-RO 23(6), 2007): the support leg
//   fixes the pelvis motion, the other foot and any Cartesian arm embed their motions, joint
//   sections hold; one 6 × 6 damped solve for the support leg, then the rest.
// - whole_body, the baseline: one damped pseudo-inverse over the pelvis twist and every joint.
//
// The resolver is built once from the model description and is then const; its work space is a
// separate ResolverWork, sized once, so a resolution allocates nothing. Derivation: docs/mecom.md.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/framework/registry.h"
#include "core/model/kinematics.h"
#include "core/model/model_description.h"
#include "core/model/spatial.h"

namespace counterpoise {

using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Twist transform from the pelvis to a point r away: [v; ω] at the point = X·[v_o; ω_o].
Matrix6d TwistTransform(const Eigen::Vector3d& r);

// Every step of the resolvers is written so that Eigen evaluates it exactly as the plain
// expression it replaces would (same kernels, same temporary types, same order of operations), so
// results are bit-for-bit those of the allocating code: where Eigen would have made a temporary,
// the temporary is named and kept in the work space.

/// Storage of a damped least-squares solve or pseudo-inverse for an A of fixed dimensions.
struct DampedWork {
  DampedWork(Eigen::Index rows, Eigen::Index cols)
      : normal(rows, rows), llt(rows), inverse(rows, rows), pinv(cols, rows) {}
  Eigen::MatrixXd normal;          // AAᵀ + λ²I (or AᵀA + λ²I for a solve)
  Eigen::LLT<Eigen::MatrixXd> llt;
  Eigen::MatrixXd inverse;         // (AAᵀ + λ²I)⁻¹
  Eigen::MatrixXd pinv;            // A⁺
};

/// x = (AᵀA + λ²I)⁻¹ Aᵀ b for the 6 × 6 system of eq. 4 (work: 6 × 6).
void DampedSolve(const Matrix6d& A, const Vector6d& b, double lambda, DampedWork* work, Eigen::VectorXd* x);

/// A⁺ = Aᵀ(AAᵀ + λ²I)⁻¹ for a wide A, into work->pinv.
void DampedPseudoInverse(const Eigen::MatrixXd& A, double lambda, DampedWork* work);

// The type Eigen evaluates −J⁺·X into when it is the left factor of a product (kept so that the
// product after it runs the same fixed-inner-size kernel as the single expression −J⁺·X·B did).
using PinvTimesTwist = Eigen::Matrix<double, Eigen::Dynamic, 6>;
static_assert(std::is_same_v<PinvTimesTwist,
                             Eigen::internal::plain_object_eval<decltype(-std::declval<const Eigen::MatrixXd&>() *
                                                                         std::declval<const Matrix6d&>())>::type>,
              "the temporary Eigen would evaluate -J+ X into");

/// Work space of one section with an embedded Cartesian motion (m joints): J_i, J_i⁺, D_i, k_i
/// and the CoM terms of eq. 4.
struct CartesianWork {
  CartesianWork(int section, Eigen::Index m)
      : section(section), Ji(6, m), pinv(6, m), neg_pinv(m, 6), pinv_twist(m, 6), D(m, 6), k(m), posture(m),
        projector(m, m), JGi(3, m), JGi_D(3, 6), JGi_k(3), qi(m) {}
  int section;
  Eigen::MatrixXd Ji;
  DampedWork pinv;
  Eigen::MatrixXd neg_pinv;    // −J_i⁺
  PinvTimesTwist pinv_twist;   // −J_i⁺·X_i
  Eigen::MatrixXd D;           // D_i = −J_i⁺·X_i·B
  Eigen::VectorXd k, posture;  // k_i and the posture velocity it projects
  Eigen::MatrixXd projector;   // I − J_i⁺·J_i
  Eigen::MatrixXd JGi, JGi_D;  // J_G,i and J_G,i·D_i
  Eigen::VectorXd JGi_k;       // J_G,i·k_i
  Eigen::VectorXd qi;          // q̇_i
};

/// A section of the model description, in actuated joint indices.
struct Section {
  std::string name, kind;
  std::vector<int> joints;  // actuated indices
  int end_link = -1;
  bool cartesian = false;
};

/// A resolver's work space for one run (allocated once).
struct ResolverWork {
  explicit ResolverWork(const KinematicModel& model)
      : point_jacobian(6, model.num_joints()),
        resolved(model.num_joints()),
        JG1(3, 6), JGM(3, 6), base_solve(6, 6), qd1(6),
        A(18, 6 + model.num_joints()), b(18), whole_body(18, 6 + model.num_joints()),
        posture(6 + model.num_joints()), A_posture(18), x(6 + model.num_joints()) {}
  Matrix6Xd point_jacobian;
  Eigen::VectorXd resolved;  // the resolver's joint velocities, before limits
  Eigen::MatrixXd JG1, JGM;  // MECoM: the base section's CoM columns and J_G,M
  std::vector<CartesianWork> cartesian;
  DampedWork base_solve;
  Eigen::VectorXd qd1;
  Eigen::MatrixXd A;         // whole body: constraints and tasks over [ẋ_o; q̇]
  Eigen::VectorXd b;
  DampedWork whole_body;
  Eigen::VectorXd posture, A_posture, x;
};

/// What a controller chooses of its resolver (keys of its own config).
struct ResolverOptions {
  std::string method = "mecom";  ///< "mecom" or "whole_body"
  std::string support_leg = "right_leg";
  std::vector<std::string> cartesian_arms;
  double damping = 1e-3;
  double k_posture = 1.0;
};

/// The sections of the model, the support leg and the other leg, and the chosen resolution.
class ComVelocityResolver {
 public:
  /// Bad sections or keys fail through `context` (keys support_leg, cartesian_arms[i] of the
  /// controller's section); `controller` names the controller in the other messages.
  ComVelocityResolver(const KinematicModel& model, const RobotModel& robot, const ResolverOptions& options,
                      const BuildContext& context, const std::string& controller);

  ResolverWork AllocateWork() const;

  /// Joint velocities for the CoM velocity and pelvis angular velocity (world frame) at the poses
  /// of `d`; the posture task pulls q_cmd toward q0 in the null spaces. Writes work->resolved.
  void Resolve(const KinematicData& d, const Eigen::VectorXd& q0, const Eigen::VectorXd& q_cmd,
               const Eigen::Vector3d& com_velocity, const Eigen::Vector3d& omega, ResolverWork* work) const;

  const std::vector<Section>& sections() const { return sections_; }
  int support_leg() const { return base_; }
  int root() const { return root_; }

 private:
  int FindSection(const std::string& name) const;
  void ResolveMecom(const KinematicData& d, const Eigen::VectorXd& q0, const Eigen::VectorXd& q_cmd,
                    const Eigen::Vector3d& com_velocity, const Eigen::Vector3d& omega, ResolverWork& st) const;
  void ResolveWholeBody(const KinematicData& d, const Eigen::VectorXd& q0, const Eigen::VectorXd& q_cmd,
                        const Eigen::Vector3d& com_velocity, const Eigen::Vector3d& omega, ResolverWork& st) const;

  const KinematicModel* model_;
  ResolverOptions options_;
  std::vector<Section> sections_;
  std::vector<int> cartesian_;  // sections with an embedded Cartesian motion (the other leg, Cartesian arms)
  int base_ = -1, other_leg_ = -1, root_ = -1;
  bool mecom_ = true;
};

/// Scales `qd` down as a whole to `max_speed` (so the motion keeps its direction), integrates it
/// over dt into q_cmd and clamps q_cmd to [lower, upper], zeroing the velocity of a clamped joint.
/// Returns how many limits were hit (the speed limit counts once).
int IntegrateJointVelocities(const Eigen::VectorXd& qd, double max_speed, const Eigen::VectorXd& lower,
                             const Eigen::VectorXd& upper, double dt, Eigen::VectorXd* q_cmd, Eigen::VectorXd* qd_out);

/// A payload hand, named by its wrist sensor: the link the held object rides on.
struct PayloadHand {
  std::string name;  // its wrist sensor
  int link = -1;     // the sensor's link, which the held object rides on
  Pose sensor_in_link;
};

/// The payload hands in the plant's wrist order (PlantInfo::wrist_sensors), from the description's
/// sensors; an unknown sensor is an InputError naming `controller`.
std::vector<PayloadHand> FindPayloadHands(const RobotModel& robot, const std::vector<std::string>& wrist_sensors,
                                          const std::string& controller);

}  // namespace counterpoise

// The shared resolvers (resolvers.h). Derivation in the code's notation: docs/mecom.md.
#include "controllers/resolvers.h"

#include <algorithm>

namespace counterpoise {

Matrix6d TwistTransform(const Eigen::Vector3d& r) {
  Matrix6d X = Matrix6d::Identity();
  X.topRightCorner<3, 3>() = -Skew(r);
  return X;
}

void DampedSolve(const Matrix6d& A, const Vector6d& b, double lambda, DampedWork* work, Eigen::VectorXd* x) {
  work->normal.noalias() = A.transpose() * A;
  work->normal.diagonal().array() += lambda * lambda;
  work->llt.compute(work->normal);
  *x = work->llt.solve(A.transpose() * b);
}

void DampedPseudoInverse(const Eigen::MatrixXd& A, double lambda, DampedWork* work) {
  work->normal.noalias() = A * A.transpose();
  work->normal.diagonal().array() += lambda * lambda;
  work->llt.compute(work->normal);
  work->inverse = work->llt.solve(Eigen::MatrixXd::Identity(A.rows(), A.rows()));
  work->pinv.noalias() = A.transpose() * work->inverse;
}

ComVelocityResolver::ComVelocityResolver(const KinematicModel& model, const RobotModel& robot_model,
                                         const ResolverOptions& options, const BuildContext& context,
                                         const std::string& controller)
    : model_(&model), options_(options) {
  const RobotDescription& robot = robot_model.robot;
  const ModelDescription& desc = robot_model.description;
  for (const auto& s : desc.sections) {
    Section section;
    section.name = s.name;
    section.kind = s.kind;
    section.end_link = s.end_link.empty() ? -1 : robot.FindLink(s.end_link);
    for (const auto& j : s.joints) section.joints.push_back(robot.FindActuated(j));
    section.cartesian = std::find(options.cartesian_arms.begin(), options.cartesian_arms.end(), s.name) !=
                        options.cartesian_arms.end();
    if (section.cartesian && s.kind != "arm") {
      const auto at = std::find(options.cartesian_arms.begin(), options.cartesian_arms.end(), s.name);
      context.Fail("cartesian_arms[" + std::to_string(at - options.cartesian_arms.begin()) + "]", "an arm section",
                   "'" + s.name + "', a " + s.kind + " section");
    }
    sections_.push_back(section);
  }
  for (std::size_t i = 0; i < options.cartesian_arms.size(); ++i) {
    if (FindSection(options.cartesian_arms[i]) < 0) {
      context.Fail("cartesian_arms[" + std::to_string(i) + "]", "a section of the model",
                   "'" + options.cartesian_arms[i] + "'");
    }
  }
  base_ = FindSection(options.support_leg);
  if (base_ < 0 || sections_[base_].kind != "leg") {
    context.Fail("support_leg", "a leg section of the model", "'" + options.support_leg + "'");
  }
  for (std::size_t i = 0; i < sections_.size(); ++i) {
    if (sections_[i].kind == "leg" && static_cast<int>(i) != base_) other_leg_ = static_cast<int>(i);
  }
  if (other_leg_ < 0) throw InputError("controller " + controller + ": the model has no second leg section");
  for (const Section* leg : {&sections_[base_], &sections_[other_leg_]}) {
    if (leg->joints.size() != 6 || leg->end_link < 0) {
      throw InputError("controller " + controller + ": leg section '" + leg->name + "' needs 6 joints and an end link");
    }
  }
  root_ = robot.root_link;
  // The sections with an embedded Cartesian motion, in section order (the order eq. 4 sums them).
  for (std::size_t i = 0; i < sections_.size(); ++i) {
    if (static_cast<int>(i) == base_) continue;
    if (static_cast<int>(i) == other_leg_ || sections_[i].cartesian) cartesian_.push_back(static_cast<int>(i));
  }
  mecom_ = options.method == "mecom";
}

ResolverWork ComVelocityResolver::AllocateWork() const {
  ResolverWork work(*model_);
  for (int i : cartesian_) work.cartesian.emplace_back(i, static_cast<Eigen::Index>(sections_[i].joints.size()));
  return work;
}

int ComVelocityResolver::FindSection(const std::string& name) const {
  for (std::size_t i = 0; i < sections_.size(); ++i) {
    if (sections_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

void ComVelocityResolver::Resolve(const KinematicData& d, const Eigen::VectorXd& q0, const Eigen::VectorXd& q_cmd,
                                  const Eigen::Vector3d& com_velocity, const Eigen::Vector3d& omega,
                                  ResolverWork* work) const {
  if (mecom_) {
    ResolveMecom(d, q0, q_cmd, com_velocity, omega, *work);
  } else {
    ResolveWholeBody(d, q0, q_cmd, com_velocity, omega, *work);
  }
}

// MECoM (eq. 3–4): the support leg fixes the pelvis motion, the other foot and any Cartesian arm
// embed their motions, joint sections hold; solve for the support leg, then the rest.
void ComVelocityResolver::ResolveMecom(const KinematicData& d, const Eigen::VectorXd& q0, const Eigen::VectorXd& q_cmd,
                                       const Eigen::Vector3d& com_velocity, const Eigen::Vector3d& omega,
                                       ResolverWork& st) const {
  const Eigen::Vector3d p_o = d.pose[root_].translation;
  Matrix6Xd& J = st.point_jacobian;
  // J_i: the section's columns of the end frame's point Jacobian; J_G,i: its CoM columns.
  auto section_jacobian = [&](const Section& sec, auto* Ji) {
    CalcPointJacobian(*model_, d, sec.end_link, Eigen::Vector3d::Zero(), &J);
    for (std::size_t k = 0; k < sec.joints.size(); ++k) Ji->col(k) = J.col(sec.joints[k]);
  };
  auto com_columns = [&](const Section& sec, Eigen::MatrixXd* JG) {
    for (std::size_t k = 0; k < sec.joints.size(); ++k) JG->col(k) = d.com_jacobian.col(sec.joints[k]);
  };

  const Section& leg1 = sections_[base_];
  Matrix6d J1;
  section_jacobian(leg1, &J1);
  const Matrix6d X1 = TwistTransform(d.pose[leg1.end_link].translation - p_o);
  // Support foot still: X1·ẋ_o + J1·q̇1 = 0  →  ẋ_o = B·q̇1.
  const Matrix6d B = -X1.inverse() * J1;

  com_columns(leg1, &st.JG1);
  st.JGM = d.com_base_jacobian * B + st.JG1;
  Eigen::Vector3d known = Eigen::Vector3d::Zero();
  // Embedded Cartesian motions: q̇_i = J_i⁺(ẋ_di − X_i·B·q̇1) (+ a posture task in J_i's null
  // space) = D_i·q̇1 + k_i. A held joint section adds nothing: q̇_di = 0.
  for (CartesianWork& w : st.cartesian) {
    const Section& sec = sections_[w.section];
    section_jacobian(sec, &w.Ji);
    const Matrix6d Xi = TwistTransform(d.pose[sec.end_link].translation - p_o);
    DampedPseudoInverse(w.Ji, options_.damping, &w.pinv);
    const Eigen::MatrixXd& Ji_pinv = w.pinv.pinv;
    // Eigen evaluates the negated factor into a matrix of its own before the lazy product.
    w.neg_pinv = -Ji_pinv;
    w.pinv_twist.noalias() = w.neg_pinv * Xi;
    w.D.noalias() = w.pinv_twist * B;
    w.k.setZero();
    if (sec.joints.size() > 6) {
      for (std::size_t m = 0; m < sec.joints.size(); ++m) {
        w.posture[m] = options_.k_posture * (q0[sec.joints[m]] - q_cmd[sec.joints[m]]);
      }
      w.projector = Eigen::MatrixXd::Identity(w.Ji.cols(), w.Ji.cols());
      w.projector.noalias() -= Ji_pinv * w.Ji;
      w.k.noalias() = w.projector * w.posture;
    }
    com_columns(sec, &w.JGi);
    w.JGi_D.noalias() = w.JGi * w.D;
    st.JGM += w.JGi_D;
    w.JGi_k.noalias() = w.JGi * w.k;
    known += w.JGi_k;
  }
  Matrix6d A;
  A.topRows<3>() = st.JGM;
  A.bottomRows<3>() = B.bottomRows<3>();  // ω_o = [0 I]·B·q̇1
  Vector6d b;
  b.head<3>() = com_velocity - known;
  b.tail<3>() = omega;
  DampedSolve(A, b, options_.damping, &st.base_solve, &st.qd1);
  const Eigen::VectorXd& qd1 = st.qd1;

  Eigen::VectorXd& qd = st.resolved;
  qd.setZero();
  for (std::size_t k = 0; k < leg1.joints.size(); ++k) qd[leg1.joints[k]] = qd1[k];
  for (CartesianWork& w : st.cartesian) {
    const Section& sec = sections_[w.section];
    w.qi.noalias() = w.D * qd1;
    w.qi += w.k;
    for (std::size_t k = 0; k < sec.joints.size(); ++k) qd[sec.joints[k]] = w.qi[k];
  }
}

// The baseline: one damped pseudo-inverse over the pelvis twist and every joint, the feet held
// still, the CoM velocity and the pelvis orientation as the task, the posture in its null space.
void ComVelocityResolver::ResolveWholeBody(const KinematicData& d, const Eigen::VectorXd& q0,
                                           const Eigen::VectorXd& q_cmd, const Eigen::Vector3d& com_velocity,
                                           const Eigen::Vector3d& omega, ResolverWork& st) const {
  const int n = model_->num_joints();
  const Eigen::Vector3d p_o = d.pose[root_].translation;
  Eigen::MatrixXd& A = st.A;
  Eigen::VectorXd& b = st.b;
  A.setZero();
  b.setZero();
  Matrix6Xd& J = st.point_jacobian;
  int row = 0;
  for (int leg : {base_, other_leg_}) {
    const int foot = sections_[leg].end_link;
    CalcPointJacobian(*model_, d, foot, Eigen::Vector3d::Zero(), &J);
    A.block<6, 6>(row, 0) = TwistTransform(d.pose[foot].translation - p_o);
    A.block(row, 6, 6, n) = J;
    row += 6;
  }
  A.block<3, 6>(row, 0) = d.com_base_jacobian;
  A.block(row, 6, 3, n) = d.com_jacobian;
  b.segment<3>(row) = com_velocity;
  row += 3;
  A.block<3, 3>(row, 3) = Eigen::Matrix3d::Identity();
  b.segment<3>(row) = omega;
  DampedPseudoInverse(A, options_.damping, &st.whole_body);
  const Eigen::MatrixXd& A_pinv = st.whole_body.pinv;
  st.posture.setZero();
  st.posture.tail(n) = options_.k_posture * (q0 - q_cmd);
  // x = A⁺b + posture − A⁺(A·posture), in the order Eigen evaluates that expression.
  st.x.noalias() = A_pinv * b;
  st.x += st.posture;
  st.A_posture.noalias() = A * st.posture;
  st.x.noalias() -= A_pinv * st.A_posture;
  st.resolved = st.x.tail(n);
}

int IntegrateJointVelocities(const Eigen::VectorXd& qd, double max_speed, const Eigen::VectorXd& lower,
                             const Eigen::VectorXd& upper, double dt, Eigen::VectorXd* q_cmd, Eigen::VectorXd* qd_out) {
  const double fastest = qd.cwiseAbs().maxCoeff();
  const double scale = fastest > max_speed ? max_speed / fastest : 1.0;
  *qd_out = scale * qd;
  int saturated = scale < 1.0 ? 1 : 0;
  for (int j = 0; j < q_cmd->size(); ++j) {
    const double next = (*q_cmd)[j] + dt * (*qd_out)[j];
    const double clamped = std::clamp(next, lower[j], upper[j]);
    if (clamped != next) {
      ++saturated;
      (*qd_out)[j] = 0.0;
    }
    (*q_cmd)[j] = clamped;
  }
  return saturated;
}

std::vector<PayloadHand> FindPayloadHands(const RobotModel& robot_model, const std::vector<std::string>& wrist_sensors,
                                          const std::string& controller) {
  const RobotDescription& robot = robot_model.robot;
  std::vector<PayloadHand> hands;
  for (const auto& name : wrist_sensors) {
    PayloadHand hand;
    hand.name = name;
    for (const auto& s : robot_model.description.sensors) {
      if (s.name == name) {
        hand.link = robot.FindLink(s.link);
        hand.sensor_in_link = Pose::FromXyzRpy(s.position, s.rpy);
      }
    }
    if (hand.link < 0) throw InputError("controller " + controller + ": the model has no sensor named '" + name + "'");
    hands.push_back(hand);
  }
  return hands;
}

}  // namespace counterpoise

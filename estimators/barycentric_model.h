// The held object's wrench, linear in its barycentric parameters (Atkeson, An, Hollerbach 1986),
// shared by the linear estimators (`recursive_ls`, `kalman`): θ = (m, h = m·c, [I_o], [b₀], [b₁]),
//   f = m·(g − a) − ([α]× + [ω]×[ω]×)·h,   n = h×(g − a) − I_o·α − ω×(I_o·ω)   (+ b₀ + b₁·t),
// with I_o the inertia about the sensor origin and b₀ + b₁·t a sensor bias with an optional
// linear drift. Fixed-capacity storage: nothing here allocates.
#pragma once

#include <Eigen/Core>
#include <Eigen/Cholesky>
#include <cmath>

#include "core/framework/types.h"
#include "core/model/payload_math.h"
#include "core/model/spatial.h"

namespace counterpoise {

constexpr int kMaxBarycentricParams = 22;  // m, h (4) + I_o (6) + b₀ (6) + b₁ (6)
using MatP = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxBarycentricParams, kMaxBarycentricParams>;
using VecP = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxBarycentricParams, 1>;
using Regressor = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxBarycentricParams>;

/// Information sums of samples, the force rows and the torque rows apart (each group is weighted
/// by its own noise level).
struct Sums {
  MatP force_info, torque_info;  // Φᵀ_f Φ_f, Φᵀ_n Φ_n
  VecP force_rhs, torque_rhs;    // Φᵀ_f y_f, Φᵀ_n y_n
  double force_yy = 0.0, torque_yy = 0.0;
  double count = 0.0;  // samples (weighted, with forgetting)

  void Clear(int p) {
    force_info.setZero(p, p);
    torque_info.setZero(p, p);
    force_rhs.setZero(p);
    torque_rhs.setZero(p);
    force_yy = torque_yy = count = 0.0;
  }
  void Add(const Regressor& phi, const Eigen::Matrix<double, 6, 1>& y) {
    force_info.noalias() += phi.topRows<3>().transpose() * phi.topRows<3>();
    torque_info.noalias() += phi.bottomRows<3>().transpose() * phi.bottomRows<3>();
    force_rhs.noalias() += phi.topRows<3>().transpose() * y.head<3>();
    torque_rhs.noalias() += phi.bottomRows<3>().transpose() * y.tail<3>();
    force_yy += y.head<3>().squaredNorm();
    torque_yy += y.tail<3>().squaredNorm();
    count += 1.0;
  }
  void Scale(double s) {
    force_info *= s;
    torque_info *= s;
    force_rhs *= s;
    torque_rhs *= s;
    force_yy *= s;
    torque_yy *= s;
    count *= s;
  }
  void Subtract(const Sums& o) {
    force_info -= o.force_info;
    torque_info -= o.torque_info;
    force_rhs -= o.force_rhs;
    torque_rhs -= o.torque_rhs;
    force_yy -= o.force_yy;
    torque_yy -= o.torque_yy;
    count -= o.count;
  }
  // Residual sums of squares of each group at θ.
  double ForceRss(const VecP& th) const {
    return std::max(0.0, force_yy - 2 * th.dot(force_rhs) + th.dot(force_info * th));
  }
  double TorqueRss(const VecP& th) const {
    return std::max(0.0, torque_yy - 2 * th.dot(torque_rhs) + th.dot(torque_info * th));
  }
};

/// Which parameters are fitted, where they sit in θ, and the broad prior that acts only where the
/// data is blind: wider than any load a hand holds, than any bias a sensor carries, than any drift
/// over an hour.
struct BarycentricModel {
  bool inertia = false, bias = false, drift = false;
  int inertia_at = 4, bias_at = 4, drift_at = 4, params = 4;
  int load_params = 4;  // m, h and I_o: what a change of load replaces
  VecP prior_std;

  BarycentricModel(bool estimate_inertia, bool estimate_bias, bool linear_drift)
      : inertia(estimate_inertia), bias(estimate_bias), drift(estimate_bias && linear_drift) {
    bias_at = inertia_at + (inertia ? 6 : 0);
    drift_at = bias_at + (bias ? 6 : 0);
    params = drift_at + (drift ? 6 : 0);
    load_params = bias_at;
    prior_std.setZero(params);
    prior_std[0] = 100.0;                                                // m [kg]
    prior_std.segment<3>(1).setConstant(10.0);                          // h [kg·m]
    if (inertia) prior_std.segment<6>(inertia_at).setConstant(1.0);    // I_o [kg·m²]
    if (bias) {
      prior_std.segment<3>(bias_at).setConstant(50.0);                  // [N]
      prior_std.segment<3>(bias_at + 3).setConstant(5.0);               // [N·m]
    }
    if (drift) {
      prior_std.segment<3>(drift_at).setConstant(0.1);                  // [N/s]
      prior_std.segment<3>(drift_at + 3).setConstant(0.01);             // [N·m/s]
    }
  }

  /// The 6 × params regressor of one sample, `tau` seconds after the drift's reference time.
  void Fill(const WristSample& s, double tau, Regressor* phi_out) const {
    Regressor& phi = *phi_out;
    phi.setZero(6, params);
    const Eigen::Vector3d u = s.gravity - (s.has_motion ? s.accel : Eigen::Vector3d::Zero());
    phi.block<3, 1>(0, 0) = u;
    phi.block<3, 3>(3, 1) = -Skew(u);
    if (s.has_motion) {
      const Eigen::Matrix3d W = Skew(s.omega);
      phi.block<3, 3>(0, 1) = -(Skew(s.alpha) + W * W);
      if (inertia) {
        Eigen::Matrix<double, 6, 6> d_inertia;
        CalcNewtonEulerWrench(NewtonEulerParameters{}, s, nullptr, &d_inertia);
        phi.block<3, 6>(3, inertia_at) = d_inertia.bottomRows<3>();
      }
    }
    if (bias) phi.block<6, 6>(0, bias_at).setIdentity();
    if (drift) phi.block<6, 6>(0, drift_at) = tau * Eigen::Matrix<double, 6, 6>::Identity();
  }

  /// The innovation y − Φθ along the direction a change of mass (the CoM kept) moves the wrench,
  /// standardised by its predictive covariance Φ·P·Φᵀ + noise: N(0, 1) while the load is the fit's.
  double StandardisedInnovation(const Regressor& phi, const Eigen::Matrix<double, 6, 1>& y, const VecP& theta,
                                const MatP& covariance, double force_var, double torque_var,
                                const Eigen::Vector3d& com) const {
    const Eigen::Matrix<double, 6, 1> e = y - phi * theta;
    Eigen::Matrix<double, 6, 6> S = phi * covariance * phi.transpose();
    S.diagonal().head<3>().array() += force_var;
    S.diagonal().tail<3>().array() += torque_var;
    const Eigen::Matrix<double, 6, 1> d = phi.col(0) + phi.middleCols<3>(1) * com;
    const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(S);
    const Eigen::Matrix<double, 6, 1> Sd = llt.solve(d);
    const double dSd = d.dot(Sd);
    return dSd > 0 ? Sd.dot(e) / std::sqrt(dSd) : 0.0;
  }

  /// The estimate from θ and its covariance: the mass (valid once its std is under
  /// `valid_mass_std`), c = h/m with its first-order covariance (an axis is observed when its std
  /// is under `observable_std`), and the inertia about the CoM, I_c = I_o + m·[c]×[c]×.
  void FillEstimate(const VecP& theta, const MatP& covariance, double observable_std, double valid_mass_std,
                    PayloadEstimate* out) const {
    PayloadEstimate& e = *out;
    const double m = theta[0];
    const Eigen::Vector3d h = theta.segment<3>(1);
    const double mass_std = std::sqrt(std::max(0.0, covariance(0, 0)));
    e.mass = std::max(0.0, m);
    e.valid = mass_std < valid_mass_std;
    if (m > 0 && m > 3 * mass_std) {
      e.com = h / m;
      Eigen::Matrix<double, 3, 4> J;
      J << -h / (m * m), Eigen::Matrix3d::Identity() / m;
      const Eigen::Matrix3d cov = J * covariance.topLeftCorner<4, 4>() * J.transpose();
      for (int i = 0; i < 3; ++i) e.com_observed[i] = std::sqrt(std::max(0.0, cov(i, i))) < observable_std;
    } else {
      e.com.setZero();
      e.com_observed.setZero();
    }
    e.has_inertia = inertia;
    if (inertia) {
      const Eigen::Matrix3d C = Skew(e.com);
      e.inertia = InertiaFromVector(theta.segment<6>(inertia_at)) + e.mass * C * C;
    }
  }
};

}  // namespace counterpoise

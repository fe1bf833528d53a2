#include "topspin/estimation/ekf_step.h"

#include <Eigen/Cholesky>

namespace topspin {
namespace estimation {

StateCovariance processNoise(const EkfConfig& config, double dt) {
  StateCovariance Q = StateCovariance::Zero();
  const double q2 = config.accel_noise * config.accel_noise;
  for (int i = 0; i < 3; ++i) {
    Q(kPx + i, kPx + i) = q2 * dt * dt * dt / 3.0;
    Q(kPx + i, kVx + i) = Q(kVx + i, kPx + i) = q2 * dt * dt / 2.0;
    Q(kVx + i, kVx + i) = q2 * dt;
    if (config.spin_as_state) Q(kWx + i, kWx + i) = config.spin_noise * config.spin_noise * dt;
  }
  return Q;
}

bool predictStep(const EkfModel& m, const SpinInput& spin, double t1, bool bounces, EkfPoint* f) {
  const EkfConfig& config = m.config;
  const double dt = t1 - f->t;
  const double max_step = 0.01;
  Matrix9 F;
  int nb = 0;
  StateVector xn = bounces ? flowWithBounces(m.model, m.c, f->x, dt, max_step, &F, &nb)
                           : flow(m.c, f->x, dt, max_step, &F);
  const bool bounced = nb > 0;
  if (!config.spinInState()) {
    // Spin is an input: its row/column carry the input covariance, not filter correlations.
    F.block<3, 3>(kWx, kWx).setIdentity();
    F.block<3, 6>(kWx, kPx).setZero();
  }
  StateCovariance& P = f->P;
  P = F * P * F.transpose() + processNoise(config, dt);  // P⁻ = F P Fᵀ + Q
  if (bounced) {
    const double sv = config.bounce_velocity_sigma, sw = config.bounce_spin_sigma;
    for (int i = 0; i < 3; ++i) {
      P(kVx + i, kVx + i) += sv * sv;
      if (config.spinInState()) P(kWx + i, kWx + i) += sw * sw;
    }
  }
  if (!config.spinInState()) {
    P.block<3, 6>(kWx, kPx).setZero();
    P.block<6, 3>(kPx, kWx).setZero();
    P.block<3, 3>(kWx, kWx) = spin.cov;
    xn.segment<3>(kWx) = spin.w;
  }
  f->x = xn;
  f->t = t1;
  return bounced;
}

double innovationNis(const EkfPoint& f, const Eigen::Vector3d& z, const Eigen::Matrix3d& R) {
  const Eigen::Vector3d y = z - f.x.segment<3>(kPx);          // z - Hx
  const Eigen::Matrix3d S = f.P.block<3, 3>(kPx, kPx) + R;   // S = H P Hᵀ + R
  return y.dot(S.ldlt().solve(y));
}

double updateStep(const EkfModel& m, const Eigen::Vector3d& z, const Eigen::Matrix3d& R, bool gate,
                  EkfPoint* f) {
  StateVector& x = f->x;
  StateCovariance& P = f->P;
  const Eigen::Vector3d y = z - x.segment<3>(kPx);                  // z - Hx
  const Eigen::Matrix3d S = P.block<3, 3>(kPx, kPx) + R;           // S = H P Hᵀ + R
  const Eigen::LDLT<Eigen::Matrix3d> Sf(S);
  const double d2 = y.dot(Sf.solve(y));                            // yᵀ S⁻¹ y
  if (gate && !(d2 <= m.config.gate_chi2)) return -1.0;
  Eigen::Matrix<double, kStateSize, 3> K =
      Sf.solve(P.block<kStateSize, 3>(0, kPx).transpose()).transpose();  // K = P Hᵀ S⁻¹
  if (!m.config.spinInState()) K.block<3, 3>(kWx, 0).setZero();
  x += K * y;
  // Joseph form: P = (I - K H) P (I - K H)ᵀ + K R Kᵀ
  StateCovariance IKH = StateCovariance::Identity();
  IKH.block<kStateSize, 3>(0, kPx) -= K;
  P = IKH * P * IKH.transpose() + K * R * K.transpose();
  P = 0.5 * (P + P.transpose());
  return d2;
}

}  // namespace estimation
}  // namespace topspin

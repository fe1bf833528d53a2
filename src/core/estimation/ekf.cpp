#include "topspin/estimation/ekf.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Cholesky>

#include "topspin/estimation/flight_dynamics.h"

namespace topspin {
namespace estimation {

const char* toString(UpdateResult r) {
  switch (r) {
    case UpdateResult::kInitialized:
      return "initialized";
    case UpdateResult::kAccepted:
      return "accepted";
    case UpdateResult::kGated:
      return "gated";
    case UpdateResult::kBounce:
      return "bounce";
    case UpdateResult::kRestarted:
      return "restarted";
    case UpdateResult::kInvalid:
      return "invalid";
  }
  return "?";
}

namespace {

struct Observation {
  double t;
  Eigen::Vector3d z;
  Eigen::Matrix3d R;
};

/// Upper bound of the observation buffer kept for re-filtering (001 section V.A) [samples].
constexpr size_t kMaxReplay = 2000;

}  // namespace

struct BallEkf::Impl {
  physics::Model model;
  EkfConfig config;
  DynamicsConstants c;
  bool initialized = false;
  double t = 0.0;
  StateVector x = StateVector::Zero();            // x̂
  StateCovariance P = StateCovariance::Zero();    // P
  Eigen::Vector3d spin_input = Eigen::Vector3d::Zero();
  Eigen::Matrix3d spin_cov = Eigen::Matrix3d::Zero();
  int trajectory_id = 0;
  int bounces = 0;
  int rejections = 0;
  double nis = 0.0;
  std::vector<Observation> flight;  // observations of the current flight (re-filtering)

  Impl(const physics::Model& m, const EkfConfig& cfg)
      : model(m), config(cfg), c(dynamicsConstants(m.flight)) {}

  void start(double t0, const Eigen::Vector3d& z, const Eigen::Matrix3d& R) {
    initialized = true;
    t = t0;
    x.setZero();
    x.segment<3>(kPx) = z;
    P.setZero();
    P.block<3, 3>(kPx, kPx) = R;
    P.block<3, 3>(kVx, kVx) =
        Eigen::Matrix3d::Identity() * config.init_velocity_sigma * config.init_velocity_sigma;
    if (config.spin_as_state) {
      x.segment<3>(kWx) = spin_input;
      P.block<3, 3>(kWx, kWx) =
          Eigen::Matrix3d::Identity() * config.init_spin_sigma * config.init_spin_sigma;
    } else {
      x.segment<3>(kWx) = spin_input;
      P.block<3, 3>(kWx, kWx) = spin_cov;
    }
    bounces = 0;
    rejections = 0;
    nis = 0.0;
  }

  /// Q for a step of dt: white acceleration noise (per axis [[dt³/3, dt²/2], [dt²/2, dt]] q²)
  /// and a spin random walk when spin is state.
  StateCovariance processNoise(double dt) const {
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

  /// Time update to t1: x̂⁻ = φ(x̂), P⁻ = F P Fᵀ + Q, the flow crossing the table when the ball
  /// bounces (saltation matrix, extra rebound uncertainty). Returns true on a bounce.
  bool predictTo(double t1) {
    const double dt = t1 - t;
    const double max_step = 0.01;
    Matrix9 F;
    int nb = 0;
    StateVector xn = flowWithBounces(model, c, x, dt, max_step, &F, &nb);
    const bool bounced = nb > 0;
    if (!config.spin_as_state) {
      // Spin is an input: its row/column carry the input covariance, not filter correlations.
      F.block<3, 3>(kWx, kWx).setIdentity();
      F.block<3, 6>(kWx, kPx).setZero();
    }
    P = F * P * F.transpose() + processNoise(dt);  // P⁻ = F P Fᵀ + Q
    if (bounced) {
      const double sv = config.bounce_velocity_sigma, sw = config.bounce_spin_sigma;
      for (int i = 0; i < 3; ++i) {
        P(kVx + i, kVx + i) += sv * sv;
        if (config.spin_as_state) P(kWx + i, kWx + i) += sw * sw;
      }
    }
    if (!config.spin_as_state) {
      P.block<3, 6>(kWx, kPx).setZero();
      P.block<6, 3>(kPx, kWx).setZero();
      P.block<3, 3>(kWx, kWx) = spin_cov;
      xn.segment<3>(kWx) = spin_input;
    }
    x = xn;
    t = t1;
    return bounced;
  }

  /// Measurement update with H = [I₃ 0 0]; returns the NIS, or -1 when gated (state kept).
  double update(const Eigen::Vector3d& z, const Eigen::Matrix3d& R, bool gate) {
    const Eigen::Vector3d y = z - x.segment<3>(kPx);                  // z - Hx
    const Eigen::Matrix3d S = P.block<3, 3>(kPx, kPx) + R;           // S = H P Hᵀ + R
    const Eigen::LDLT<Eigen::Matrix3d> Sf(S);
    const double d2 = y.dot(Sf.solve(y));                            // yᵀ S⁻¹ y
    if (gate && !(d2 <= config.gate_chi2)) return -1.0;
    Eigen::Matrix<double, kStateSize, 3> K =
        Sf.solve(P.block<kStateSize, 3>(0, kPx).transpose()).transpose();  // K = P Hᵀ S⁻¹
    if (!config.spin_as_state) K.block<3, 3>(kWx, 0).setZero();
    x += K * y;
    // Joseph form: P = (I - K H) P (I - K H)ᵀ + K R Kᵀ
    StateCovariance IKH = StateCovariance::Identity();
    IKH.block<kStateSize, 3>(0, kPx) -= K;
    P = IKH * P * IKH.transpose() + K * R * K.transpose();
    P = 0.5 * (P + P.transpose());
    return d2;
  }

  UpdateResult add(double t_obs, const Eigen::Vector3d& z, const Eigen::Matrix3d& R,
                   bool record) {
    auto restart = [&](UpdateResult result) {
      if (initialized) ++trajectory_id;
      start(t_obs, z, R);
      flight.clear();
      if (record) flight.push_back({t_obs, z, R});
      return result;
    };
    if (!initialized) return restart(UpdateResult::kInitialized);
    if (t_obs - t > config.max_gap) return restart(UpdateResult::kRestarted);
    const StateVector x_saved = x;
    const StateCovariance P_saved = P;
    const double t_saved = t;
    const int bounces_saved = bounces;
    const bool bounced = predictTo(t_obs);
    if (bounced) ++bounces;
    const double d2 = update(z, R, true);
    if (record) {
      // Every valid observation is kept, gated ones included: a re-filter with a new spin
      // judges them again.
      if (flight.size() >= kMaxReplay) flight.erase(flight.begin());
      flight.push_back({t_obs, z, R});
    }
    if (d2 < 0.0) {
      // Gated: the observation is not used; the filter keeps its earlier estimate.
      x = x_saved;
      P = P_saved;
      t = t_saved;
      bounces = bounces_saved;
      if (++rejections >= config.max_consecutive_rejections)
        return restart(UpdateResult::kRestarted);
      return UpdateResult::kGated;
    }
    rejections = 0;
    nis = d2;
    return bounced ? UpdateResult::kBounce : UpdateResult::kAccepted;
  }

  /// Re-filters the current flight from its first observation (001 section V.A).
  void refilter() {
    if (flight.empty()) return;
    const std::vector<Observation> obs = flight;
    const int id = trajectory_id;
    start(obs.front().t, obs.front().z, obs.front().R);
    for (size_t i = 1; i < obs.size(); ++i) add(obs[i].t, obs[i].z, obs[i].R, false);
    trajectory_id = id;
    flight = obs;
  }
};

BallEkf::BallEkf(const physics::Model& model, const EkfConfig& config)
    : impl_(std::make_shared<Impl>(model, config)) {}

UpdateResult BallEkf::addObservation(double t, const Eigen::Vector3d& z,
                                     const Eigen::Matrix3d& R) {
  if (!std::isfinite(t) || !z.allFinite() || !R.allFinite()) return UpdateResult::kInvalid;
  if (!(R.diagonal().array() > 0.0).all() || (R - R.transpose()).cwiseAbs().maxCoeff() > 1e-12)
    return UpdateResult::kInvalid;
  if (impl_->initialized && !(t > impl_->t)) return UpdateResult::kInvalid;
  return impl_->add(t, z, R, true);
}

void BallEkf::setSpin(const Eigen::Vector3d& w, const Eigen::Matrix3d& cov) {
  if (!w.allFinite() || !cov.allFinite()) return;
  Impl& m = *impl_;
  if (m.config.spin_as_state) {
    // Spin as state: a measurement of ω (H = [0 0 I]).
    if (!m.initialized) {
      m.spin_input = w;
      return;
    }
    const Eigen::Vector3d y = w - m.x.segment<3>(kWx);
    const Eigen::Matrix3d S = m.P.block<3, 3>(kWx, kWx) + cov;
    const Eigen::LDLT<Eigen::Matrix3d> Sf(S);
    const Eigen::Matrix<double, kStateSize, 3> K =
        Sf.solve(m.P.block<kStateSize, 3>(0, kWx).transpose()).transpose();
    m.x += K * y;
    StateCovariance IKH = StateCovariance::Identity();
    IKH.block<kStateSize, 3>(0, kWx) -= K;
    m.P = IKH * m.P * IKH.transpose() + K * cov * K.transpose();
    return;
  }
  m.spin_input = w;
  m.spin_cov = cov;
  if (m.initialized) m.refilter();
}

bool BallEkf::initialized() const { return impl_->initialized; }

physics::BallState BallEkf::state() const { return fromState9(impl_->x, impl_->t); }

StateCovariance BallEkf::covariance() const { return impl_->P; }

int BallEkf::trajectoryId() const { return impl_->trajectory_id; }

int BallEkf::bounces() const { return impl_->bounces; }

double BallEkf::lastNis() const { return impl_->nis; }

void BallEkf::reset() {
  impl_->initialized = false;
  impl_->flight.clear();
  impl_->bounces = 0;
  impl_->rejections = 0;
}

}  // namespace estimation
}  // namespace topspin

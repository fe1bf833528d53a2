#include "topspin/pantilt/pan_tilt.h"

#include "topspin/physics/propagator.h"

#include <algorithm>
#include <cmath>

#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpRotationMatrix.h>
#include <visp3/core/vpThetaUVector.h>
#include <visp3/core/vpTranslationVector.h>

namespace topspin {
namespace pantilt {

namespace {

vpHomogeneousMatrix toVisp(const Eigen::Isometry3d& T) {
  vpHomogeneousMatrix M;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) M[r][c] = T.linear()(r, c);
    M[r][3] = T.translation()(r);
  }
  return M;
}

Eigen::Isometry3d fromVisp(const vpHomogeneousMatrix& M) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = M[r][c];
    T.translation()(r) = M[r][3];
  }
  return T;
}

/// Optical frame in the tilt frame: z_opt = x_tilt, x_opt = -y_tilt, y_opt = -z_tilt.
Eigen::Matrix3d tiltToOptical() {
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return R;
}

}  // namespace

std::string PanTiltLimits::validate() const {
  if (!(pan_min < pan_max)) return "pan_min must be below pan_max [rad]";
  if (!(tilt_min < tilt_max)) return "tilt_min must be below tilt_max [rad]";
  if (!(velocity_max > 0)) return "velocity_max must be positive [rad/s]";
  if (!(acceleration_max > 0)) return "acceleration_max must be positive [rad/s^2]";
  if (!(latency >= 0 && latency < 1)) return "latency must be in [0, 1) s";
  return "";
}

PanTiltKinematics::PanTiltKinematics(const Eigen::Isometry3d& T_table_base,
                                     const Eigen::Vector3d& camera_offset)
    : T_table_base_(T_table_base), offset_(camera_offset) {}

Eigen::Isometry3d PanTiltKinematics::cameraPose(const Eigen::Vector2d& q) const {
  const vpHomogeneousMatrix bMp(0, 0, 0, 0, 0, q(kPan));   // pan about base z
  const vpHomogeneousMatrix pMt(0, 0, 0, 0, q(kTilt), 0);  // tilt about pan y
  Eigen::Isometry3d tMc = Eigen::Isometry3d::Identity();
  tMc.linear() = tiltToOptical();
  tMc.translation() = offset_;
  return fromVisp(toVisp(T_table_base_) * bMp * pMt * toVisp(tMc));
}

Eigen::Matrix3d PanTiltKinematics::extrinsicEq15(const Eigen::Vector2d& q) const {
  const Eigen::Matrix3d R0 = cameraPose(Eigen::Vector2d::Zero()).linear().transpose();
  // r: the pan axis (base z) in initial camera coordinates.
  const Eigen::Vector3d r = R0 * T_table_base_.linear().col(2);
  const double beta = q(kPan), alpha = q(kTilt);
  Eigen::Matrix3d rx;  // skew(r)
  rx << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  // 001 eq (13): Rodrigues.
  const Eigen::Matrix3d Rr =
      std::cos(beta) * Eigen::Matrix3d::Identity() + (1 - std::cos(beta)) * r * r.transpose() +
      std::sin(beta) * rx;
  // 001 eq (14), about the camera x axis; our positive tilt (down) turns about -x_opt.
  Eigen::Matrix3d Rx;
  Rx << 1, 0, 0, 0, std::cos(-alpha), -std::sin(-alpha), 0, std::sin(-alpha), std::cos(-alpha);
  return (Rr * Rx).inverse() * R0;  // 001 eq (15)
}

Eigen::Vector2d PanTiltKinematics::aim(const Eigen::Vector3d& p_table) const {
  // Closed form for a camera on both axes, then Gauss-Newton on the normalised image point
  // (x, y) = (X/Z, Y/Z) through the point's interaction matrix when the camera is offset.
  const Eigen::Vector3d d = T_table_base_.inverse() * p_table;
  Eigen::Vector2d q(std::atan2(d.y(), d.x()), std::atan2(-d.z(), std::hypot(d.x(), d.y())));
  for (int it = 0; it < (offset_.isZero() ? 0 : 5); ++it) {
    const Eigen::Vector3d pc = cameraPose(q).inverse() * p_table;
    if (pc.z() <= 0) break;
    const double x = pc.x() / pc.z(), y = pc.y() / pc.z(), Z = pc.z();
    Eigen::Matrix<double, 2, 6> L;  // point interaction matrix (ViSP's vpFeaturePoint)
    L << -1 / Z, 0, x / Z, x * y, -(1 + x * x), y, 0, -1 / Z, y / Z, 1 + y * y, -x * y, -x;
    const Eigen::Matrix2d Jq = L * cameraJacobian(q);
    q -= Jq.inverse() * Eigen::Vector2d(x, y);
  }
  return q;
}

Eigen::Matrix<double, 6, 2> PanTiltKinematics::cameraJacobian(const Eigen::Vector2d& q) const {
  const Eigen::Isometry3d T_tc = cameraPose(q);
  const Eigen::Matrix3d R_ct = T_tc.linear().transpose();
  // Axes (unit, table frame) and a point on each.
  const Eigen::Vector3d pan_axis = T_table_base_.linear().col(2);
  const Eigen::Vector3d tilt_axis =
      T_table_base_.linear() * (Eigen::AngleAxisd(q(kPan), Eigen::Vector3d::UnitZ()) *
                                Eigen::Vector3d::UnitY());
  const Eigen::Vector3d o = T_table_base_.translation();  // both axes pass the base origin
  Eigen::Matrix<double, 6, 2> J;
  const Eigen::Vector3d axes[2] = {pan_axis, tilt_axis};
  for (int j = 0; j < 2; ++j) {
    const Eigen::Vector3d w = axes[j];
    const Eigen::Vector3d v = w.cross(T_tc.translation() - o);  // camera origin velocity
    J.block<3, 1>(0, j) = R_ct * v;
    J.block<3, 1>(3, j) = R_ct * w;
  }
  return J;
}

PanTiltHead::PanTiltHead(const PanTiltKinematics& kinematics, const PanTiltLimits& limits,
                         const Eigen::Vector2d& q0)
    : kin_(kinematics), limits_(limits), q_(q0) {
  q_(kPan) = std::clamp(q_(kPan), limits_.pan_min, limits_.pan_max);
  q_(kTilt) = std::clamp(q_(kTilt), limits_.tilt_min, limits_.tilt_max);
}

bool PanTiltHead::command(double t, const Eigen::Vector2d& qdot) {
  if (!qdot.allFinite() || !std::isfinite(t)) return false;
  pending_.push_back({t + limits_.latency, qdot});
  return true;
}

void PanTiltHead::step(double h) {
  const double lo[2] = {limits_.pan_min, limits_.tilt_min};
  const double hi[2] = {limits_.pan_max, limits_.tilt_max};
  for (int j = 0; j < kPanTiltJoints; ++j) {
    const double target = std::clamp(target_(j), -limits_.velocity_max, limits_.velocity_max);
    const double dv = std::clamp(target - qdot_(j), -limits_.acceleration_max * h,
                                 limits_.acceleration_max * h);
    qdot_(j) += dv;
    double qn = q_(j) + qdot_(j) * h;
    at_limit_[j] = false;
    if (qn <= lo[j] || qn >= hi[j]) {
      qn = std::clamp(qn, lo[j], hi[j]);
      qdot_(j) = 0.0;
      at_limit_[j] = true;
    }
    q_(j) = qn;
  }
}

void PanTiltHead::advanceTo(double t, double dt) {
  if (std::isfinite(t) && std::isfinite(dt) && dt > 0.0) {
    double last = t_;  // the last pending command acts here
    for (const auto& c : pending_) last = std::max(last, c.t_apply);
    // Long enough for the velocity to reach any target under the acceleration limit.
    const double settle = 2.0 * limits_.velocity_max / limits_.acceleration_max + 0.1;
    if (t - last > 2.0 * settle) {
      stepTo(last + settle, dt);
      bool settled = pending_.empty();
      for (int j = 0; j < kPanTiltJoints && settled; ++j) {
        const double target = std::clamp(target_(j), -limits_.velocity_max, limits_.velocity_max);
        settled = at_limit_[j] || std::abs(qdot_(j) - target) < 1e-12;
      }
      if (settled) {
        // Constant velocity to one step before t (stopped at a limit), then one true step.
        const double lo[2] = {limits_.pan_min, limits_.tilt_min};
        const double hi[2] = {limits_.pan_max, limits_.tilt_max};
        const double span = (t - dt) - t_;
        for (int j = 0; j < kPanTiltJoints && span > 0; ++j) {
          const double qn = q_(j) + qdot_(j) * span;
          if (qn <= lo[j] || qn >= hi[j]) {
            q_(j) = std::clamp(qn, lo[j], hi[j]);
            qdot_(j) = 0.0;
            at_limit_[j] = true;
          } else {
            q_(j) = qn;
          }
        }
        if (span > 0) t_ = t - dt;
      }
    }
  }
  stepTo(t, dt);
}

void PanTiltHead::stepTo(double t, double dt) {
  // Bounded (issue 20 item 3): the span's steps plus one per pending command; a span that is
  // not finite or too long to step (a stamp a day ahead at 1 ms: 8.6e7 steps) jumps instead.
  const size_t margin = 4 + 2 * pending_.size();
  size_t bound = physics::stepBound(t - t_, dt, margin);
  if (bound == 0 && std::isfinite(t) && t > t_ && dt > 0.0) {
    t_ = t - dt;
    bound = margin + 2;
  }
  for (size_t n = 0; n < bound && t_ < t - 1e-12; ++n) {
    const double t_before = t_;
    while (!pending_.empty() && pending_.front().t_apply <= t_ + 1e-12) {
      target_ = pending_.front().qdot;
      pending_.pop_front();
    }
    double h = std::min(dt, t - t_);
    if (!pending_.empty()) h = std::min(h, std::max(1e-9, pending_.front().t_apply - t_));
    step(h);
    t_ += h;
    if (!(t_ > t_before)) break;  // t + h == t: the time cannot advance
  }
}

void PanTiltHead::sync(double t, const Eigen::Vector2d& q, const Eigen::Vector2d& qdot) {
  if (!std::isfinite(t) || !q.allFinite() || !qdot.allFinite()) return;
  while (!pending_.empty() && pending_.front().t_apply <= t + 1e-12) {
    target_ = pending_.front().qdot;
    pending_.pop_front();
  }
  const double lo[2] = {limits_.pan_min, limits_.tilt_min};
  const double hi[2] = {limits_.pan_max, limits_.tilt_max};
  for (int j = 0; j < kPanTiltJoints; ++j) {
    q_(j) = std::clamp(q(j), lo[j], hi[j]);
    at_limit_[j] = q_(j) <= lo[j] + 1e-6 || q_(j) >= hi[j] - 1e-6;
  }
  qdot_ = qdot;
  t_ = t;
}

Eigen::Vector2d PanTiltHead::predictQ(double t) const {
  PanTiltHead copy = *this;
  copy.advanceTo(t);
  return copy.q_;
}

}  // namespace pantilt
}  // namespace topspin

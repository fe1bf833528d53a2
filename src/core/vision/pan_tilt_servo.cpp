#include "topspin/vision/pan_tilt_servo.h"

#include <cmath>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/core/vpVelocityTwistMatrix.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpServo.h>

namespace topspin {
namespace vision {

std::string PanTiltServoConfig::validate() const {
  if (!(lambda > 0)) return "lambda must be positive [1/s]";
  if (!(pointing_gain > 0)) return "pointing_gain must be positive [1/s]";
  if (!(lost_after > 0)) return "lost_after must be positive [s]";
  if (!(period > 0)) return "period must be positive [s]";
  return "";
}

const char* toString(TrackingMode m) {
  switch (m) {
    case TrackingMode::kServo: return "servo";
    case TrackingMode::kPointing: return "pointing";
    case TrackingMode::kLost: return "lost";
  }
  return "lost";
}

struct PanTiltServo::Impl {
  LongLensIntrinsics cam;
  PanTiltServoConfig cfg;
  vpServo task;
  vpFeaturePoint s, sd;  // current and desired (image centre) features, owned here
  double last_seen = -1e300;
};

PanTiltServo::PanTiltServo(const LongLensIntrinsics& camera, const PanTiltServoConfig& config)
    : impl_(new Impl) {
  impl_->cam = camera;
  impl_->cfg = config;
  impl_->task.setServo(vpServo::EYEINHAND_L_cVe_eJe);
  impl_->task.setInteractionMatrixType(vpServo::CURRENT, vpServo::PSEUDO_INVERSE);
  impl_->task.setLambda(config.lambda);
  impl_->sd.buildFrom(0.0, 0.0, 1.0);
  impl_->s.buildFrom(0.0, 0.0, 1.0);
  impl_->task.addFeature(impl_->s, impl_->sd);
  impl_->task.set_cVe(vpVelocityTwistMatrix());  // e = camera frame
}

PanTiltServo::~PanTiltServo() { impl_->task.kill(); }

ServoOutput PanTiltServo::update(double t, const std::optional<Eigen::Vector2d>& ball_px,
                                 const PanTiltHead& head, const BallPredictor& predict) {
  Impl& m = *impl_;
  ServoOutput out;
  out.at_joint_limit = head.atLimit(kPan) || head.atLimit(kTilt);
  // A command acts from t + latency for one period: aim for the middle of that interval.
  const double L = head.limits().latency + 0.5 * m.cfg.period;
  const PanTiltKinematics& kin = head.kinematics();
  std::optional<Eigen::Vector3d> p_now, p_late, p_late2;
  if (predict) {
    p_now = predict(t);
    p_late = predict(t + L);
    p_late2 = predict(t + L + 1e-3);
  }
  const bool have_pred = p_now && p_late && p_late2 && p_now->allFinite() &&
                         p_late->allFinite() && p_late2->allFinite();
  const bool seen = ball_px && ball_px->allFinite();
  if (seen) {
    m.last_seen = t;
    out.error_px = (*ball_px - m.cam.centre()).norm();
  }
  // Feed-forward: joint rates that keep aiming at the predicted ball when the command lands.
  Eigen::Vector2d qdot_ff = Eigen::Vector2d::Zero();
  if (have_pred) qdot_ff = (kin.aim(*p_late2) - kin.aim(*p_late)) / 1e-3;
  const Eigen::Vector2d q_late = head.predictQ(head.time() + L);
  if (seen) {
    // The measured point moved over the latency by what the prediction and the commands in
    // flight say (latency compensation), in normalised coordinates.
    double x = (ball_px->x() - m.cam.cx) / m.cam.fx, y = (ball_px->y() - m.cam.cy) / m.cam.fy;
    double Z = 2.0;
    if (have_pred) {
      const Eigen::Vector3d a = kin.cameraPose(head.q()).inverse() * *p_now;
      const Eigen::Vector3d b = kin.cameraPose(q_late).inverse() * *p_late;
      if (a.z() > 0 && b.z() > 0) {
        x += b.x() / b.z() - a.x() / a.z();
        y += b.y() / b.z() - a.y() / a.z();
        Z = b.z();
      }
    }
    m.s.buildFrom(x, y, Z);
    const Eigen::Matrix<double, 6, 2> J = kin.cameraJacobian(q_late);
    vpMatrix eJe(6, 2);
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 2; ++c) eJe[r][c] = J(r, c);
    m.task.set_eJe(eJe);
    const vpColVector qd = m.task.computeControlLaw();
    out.qdot = Eigen::Vector2d(qd[0], qd[1]) + qdot_ff;
    out.mode = TrackingMode::kServo;
  } else if (have_pred) {
    // Not in view (yet): point at the predicted position.
    Eigen::Vector2d e = kin.aim(*p_late) - q_late;
    e(kPan) = std::remainder(e(kPan), 2 * M_PI);
    out.qdot = m.cfg.pointing_gain * e + qdot_ff;
    out.mode = TrackingMode::kPointing;
    out.message = t - m.last_seen > m.cfg.lost_after ? "ball not in view: pointing at prediction"
                                                      : "ball missed this frame: pointing at prediction";
  } else {
    out.qdot.setZero();
    out.mode = TrackingMode::kLost;
    out.message = "ball lost and no prediction: holding";
  }
  if (!out.qdot.allFinite()) {
    out.qdot.setZero();
    out.mode = TrackingMode::kLost;
    out.message = "servo produced a non-finite command: holding";
  }
  if (out.at_joint_limit && out.message.empty()) out.message = "head at a joint limit";
  return out;
}

}  // namespace vision
}  // namespace topspin

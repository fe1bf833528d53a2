#include "topspin/pantilt/pan_tilt_servo.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/core/vpVelocityTwistMatrix.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpServo.h>

#include "topspin/pantilt/joint_preview.h"

namespace topspin {
namespace pantilt {

std::string PanTiltServoConfig::validate() const {
  if (!(lambda > 0)) return "lambda must be positive [1/s]";
  if (!(pointing_gain > 0)) return "pointing_gain must be positive [1/s]";
  if (!(lost_after > 0)) return "lost_after must be positive [s]";
  if (!(period > 0)) return "period must be positive [s]";
  if (!(image_rate_gain >= 0 && image_rate_gain <= 2)) return "image_rate_gain must be in [0, 2]";
  if (!(preview_periods >= 0 && preview_periods <= 10)) return "preview_periods must be in [0, 10]";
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
  vision::LongLensIntrinsics cam;
  PanTiltServoConfig cfg;
  vpServo task;
  vpFeaturePoint s, sd;  // current and desired (image centre) features, owned here
  double last_seen = -1e300;
  // The last two measurements (newest first): time [s] and the aim at the ball's ray [rad].
  int seen_count = 0;
  double seen_t[2] = {-1e300, -1e300};
  Eigen::Vector2d seen_aim[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
};

PanTiltServo::PanTiltServo(const vision::LongLensIntrinsics& camera, const PanTiltServoConfig& config)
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

namespace {

/// Pan wrapped to (-π, π].
Eigen::Vector2d wrapPan(Eigen::Vector2d d) {
  d(kPan) = std::remainder(d(kPan), 2 * M_PI);
  return d;
}

/// The predicted ball at the instants one cycle reads: now, after the latency L, and at both
/// ends of the slot [t_a, t_a + T) the command acts on.
struct CyclePrediction {
  std::optional<Eigen::Vector3d> now, late, a, b;
  bool usable = false;  ///< all four present and finite
};

CyclePrediction readPrediction(const BallPredictor& predict, double t, double L, double t_a,
                               double T) {
  CyclePrediction p;
  if (predict) {
    p.now = predict(t);
    p.late = predict(t + L);
    p.a = predict(t_a);
    p.b = predict(t_a + T);
  }
  p.usable = p.now && p.late && p.a && p.b && p.now->allFinite() && p.late->allFinite() &&
             p.a->allFinite() && p.b->allFinite();
  return p;
}

}  // namespace

struct PanTiltServo::Cycle {
  double t, L, t_a, T;
  const PanTiltHead& head;
  const PanTiltKinematics& kin;
  const BallPredictor& predict;
  CyclePrediction pred;
  Eigen::Vector2d qdot_ff = Eigen::Vector2d::Zero();
  Eigen::Vector2d residual_rate = Eigen::Vector2d::Zero();
};

Eigen::Vector2d PanTiltServo::measuredErrorRate(Cycle& c, const Eigen::Vector2d& ball_px) {
  // The prediction's own error rate, measured: the aim at the ball's measured ray against the
  // predicted aim over the last three frames (all against the current prediction, so that a
  // new prediction is not read as motion), the two rates combined by minmod (the smaller where
  // they agree in sign, else none): a prediction that missed the bounce or its rebound drifts
  // off the ball at a steady rate, which the feedback alone would trail by rate / lambda, while
  // the one interval that holds the bounce (true and predicted a little apart) gives a spike
  // that minmod drops.
  Impl& m = *impl_;
  Eigen::Vector2d residual_rate = Eigen::Vector2d::Zero();
  const Eigen::Vector3d ray = c.head.cameraPose() * (m.cam.ray(ball_px.x(), ball_px.y()) * 2.0);
  const Eigen::Vector2d aim_meas = c.kin.aim(ray);
  auto rate = [&](double t0, const Eigen::Vector2d& m0, double t1, const Eigen::Vector2d& m1,
                  Eigen::Vector2d* r) {
    if (!(t1 - t0 > 1e-6 && t1 - t0 <= 1.5 * c.T)) return false;
    const std::optional<Eigen::Vector3d> p0 = c.predict(t0), p1 = c.predict(t1);
    if (!p0 || !p1) return false;
    *r = wrapPan((m1 - m0) - (c.kin.aim(*p1) - c.kin.aim(*p0))) / (t1 - t0);
    return r->allFinite();
  };
  Eigen::Vector2d r1, r2;
  if (c.pred.usable && m.cfg.image_rate_gain > 0 && m.seen_count >= 2 &&
      rate(m.seen_t[1], m.seen_aim[1], m.seen_t[0], m.seen_aim[0], &r1) &&
      rate(m.seen_t[0], m.seen_aim[0], c.t, aim_meas, &r2)) {
    for (int j = 0; j < kPanTiltJoints; ++j)
      residual_rate(j) = r1(j) * r2(j) <= 0 ? 0.0
                         : (r1(j) > 0 ? std::min(r1(j), r2(j)) : std::max(r1(j), r2(j)));
    residual_rate *= m.cfg.image_rate_gain;
  }
  m.seen_t[1] = m.seen_t[0];
  m.seen_aim[1] = m.seen_aim[0];
  m.seen_t[0] = c.t;
  m.seen_aim[0] = aim_meas;
  m.seen_count = std::min(m.seen_count + 1, 2);
  return residual_rate;
}

Eigen::Vector2d PanTiltServo::servoOnImage(const Cycle& c, const Eigen::Vector2d& ball_px,
                                           const Eigen::Vector2d& q_late) {
  // The measured point moved over the latency by what the prediction (corrected by its
  // measured error rate) and the commands in flight say (latency compensation), in
  // normalised coordinates.
  Impl& m = *impl_;
  const PanTiltKinematics& kin = c.kin;
  double x = (ball_px.x() - m.cam.cx) / m.cam.fx, y = (ball_px.y() - m.cam.cy) / m.cam.fy;
  double Z = 2.0;
  if (c.pred.usable) {
    const Eigen::Vector3d a = kin.cameraPose(c.head.q()).inverse() * *c.pred.now;
    Eigen::Vector3d b = kin.cameraPose(q_late).inverse() * *c.pred.late;
    if (c.residual_rate.squaredNorm() > 0 && b.z() > 0) {
      // Where the corrected aim points at t + L, at the predicted depth.
      const Eigen::Vector2d aim_b = kin.aim(*c.pred.late) + c.residual_rate * c.L;
      const double depth = (*c.pred.late - kin.cameraPose(q_late).translation()).norm();
      b = kin.cameraPose(q_late).inverse() * (kin.cameraPose(aim_b) * Eigen::Vector3d(0, 0, depth));
    }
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
    for (int col = 0; col < 2; ++col) eJe[r][col] = J(r, col);
  m.task.set_eJe(eJe);
  const vpColVector qd = m.task.computeControlLaw();
  return Eigen::Vector2d(qd[0], qd[1]) + c.qdot_ff + c.residual_rate;
}

Eigen::Vector2d PanTiltServo::pointAtPrediction(const Cycle& c, const Eigen::Vector2d& q_late) const {
  const Impl& m = *impl_;
  const Eigen::Vector2d e = wrapPan(c.kin.aim(*c.pred.late) - q_late);
  // Toward the target no faster than the head can stop there (acceleration limit, with a
  // margin for the latency): a head that slews past the ball at full speed overshoots by
  // more than the view.
  Eigen::Vector2d approach = m.cfg.pointing_gain * e;
  for (int j = 0; j < kPanTiltJoints; ++j) {
    // sqrt(2 a |e|) with half the acceleration limit a.
    const double stop = std::sqrt(c.head.limits().acceleration_max * std::abs(e(j)));
    approach(j) = std::clamp(approach(j), -stop, stop);
  }
  return approach + c.qdot_ff;
}

void PanTiltServo::previewWithinAcceleration(const Cycle& c, ServoOutput* out) const {
  // Within the acceleration limit: the law's velocity for this period and the next ones
  // (the chord of the predicted aim per period, the measured error rate, the feedback
  // decaying at its gain), planned from the head's velocity when this command acts.
  const Impl& m = *impl_;
  const double T = c.T;
  const int K = m.cfg.preview_periods + 1;
  std::vector<Eigen::Vector2d> ff = {c.qdot_ff};
  std::optional<Eigen::Vector3d> p0 = c.pred.b;
  for (int k = 1; k < K && p0; ++k) {
    const std::optional<Eigen::Vector3d> p1 = c.predict(c.t_a + (k + 1) * T);
    if (!p1 || !p1->allFinite()) break;
    ff.push_back(wrapPan(c.kin.aim(*p1) - c.kin.aim(*p0)) / T);
    p0 = p1;
  }
  if (static_cast<int>(ff.size()) != K) return;
  const Eigen::Vector2d fb = out->qdot - c.qdot_ff - c.residual_rate;
  PanTiltHead ahead = c.head;
  ahead.advanceTo(c.t_a);
  JointPreviewConfig pc;
  pc.period = T;
  pc.acceleration_max = c.head.limits().acceleration_max;
  pc.velocity_max = c.head.limits().velocity_max;
  // The head's next exposures: t + k T, i.e. T - latency (mod T) into the first period.
  pc.frame_offset = T - std::fmod(c.head.limits().latency, T);
  if (!(pc.frame_offset > 1e-6 && pc.frame_offset <= T)) pc.frame_offset = T;
  const double gain = out->mode == TrackingMode::kServo ? m.cfg.lambda : m.cfg.pointing_gain;
  for (int j = 0; j < kPanTiltJoints; ++j) {
    std::vector<double> nominal(K);
    for (int k = 0; k < K; ++k)
      nominal[k] = ff[k](j) + c.residual_rate(j) + fb(j) * std::exp(-gain * k * T);
    out->qdot(j) = previewCommand(ahead.qdot()(j), nominal, pc);
  }
}

ServoOutput PanTiltServo::update(double t, const std::optional<Eigen::Vector2d>& ball_px,
                                 const PanTiltHead& head, const BallPredictor& predict) {
  Impl& m = *impl_;
  ServoOutput out;
  out.at_joint_limit = head.atLimit(kPan) || head.atLimit(kTilt);
  // A command acts from t + latency for one period: the feedback aims for the middle of that
  // interval with the head held at its last command; with the preview it aims for the start,
  // where the head's state is known exactly (the commands in flight), and the preview plans
  // the period itself.
  const bool preview = m.cfg.preview_periods > 0;
  const double L = head.limits().latency + (preview ? 0.0 : 0.5 * m.cfg.period);
  // The command acts on [t_a, t_a + T): the slot the feed-forward spans.
  const double t_a = t + head.limits().latency, T = m.cfg.period;
  Cycle c{t, L, t_a, T, head, head.kinematics(), predict, readPrediction(predict, t, L, t_a, T)};
  const bool seen = ball_px && ball_px->allFinite();
  if (seen) {
    m.last_seen = t;
    out.error_px = (*ball_px - m.cam.centre()).norm();
  }
  // Feed-forward: the chord of the predicted aim over the slot the command acts on. Through a
  // bounce the line of sight turns within the slot; the chord follows the arc's kink where the
  // rate at one instant (before or after it) would miss it by up to half a slot's turn.
  if (c.pred.usable) c.qdot_ff = wrapPan(c.kin.aim(*c.pred.b) - c.kin.aim(*c.pred.a)) / T;
  const Eigen::Vector2d q_late = head.predictQ(head.time() + L);
  if (seen) {
    c.residual_rate = measuredErrorRate(c, *ball_px);
    out.qdot = servoOnImage(c, *ball_px, q_late);
    out.mode = TrackingMode::kServo;
  } else if (c.pred.usable) {
    // Not in view (yet): point at the predicted position.
    out.qdot = pointAtPrediction(c, q_late);
    out.mode = TrackingMode::kPointing;
    out.message = t - m.last_seen > m.cfg.lost_after ? "ball not in view: pointing at prediction"
                                                      : "ball missed this frame: pointing at prediction";
  } else {
    out.qdot.setZero();
    out.mode = TrackingMode::kLost;
    out.message = "ball lost and no prediction: holding";
  }
  if (c.pred.usable && out.mode != TrackingMode::kLost && preview && !out.at_joint_limit &&
      out.qdot.allFinite())
    previewWithinAcceleration(c, &out);
  if (!out.qdot.allFinite()) {
    out.qdot.setZero();
    out.mode = TrackingMode::kLost;
    out.message = "servo produced a non-finite command: holding";
  }
  if (out.at_joint_limit && out.message.empty()) out.message = "head at a joint limit";
  return out;
}

}  // namespace pantilt
}  // namespace topspin

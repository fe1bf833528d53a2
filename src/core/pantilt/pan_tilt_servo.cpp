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
  const PanTiltKinematics& kin = head.kinematics();
  std::optional<Eigen::Vector3d> p_now, p_late, p_a, p_b;
  if (predict) {
    p_now = predict(t);
    p_late = predict(t + L);
    p_a = predict(t_a);
    p_b = predict(t_a + T);
  }
  const bool have_pred = p_now && p_late && p_a && p_b && p_now->allFinite() &&
                         p_late->allFinite() && p_a->allFinite() && p_b->allFinite();
  const bool seen = ball_px && ball_px->allFinite();
  if (seen) {
    m.last_seen = t;
    out.error_px = (*ball_px - m.cam.centre()).norm();
  }
  // Feed-forward: the chord of the predicted aim over the slot the command acts on. Through a
  // bounce the line of sight turns within the slot; the chord follows the arc's kink where the
  // rate at one instant (before or after it) would miss it by up to half a slot's turn.
  Eigen::Vector2d qdot_ff = Eigen::Vector2d::Zero();
  if (have_pred) {
    Eigen::Vector2d d = kin.aim(*p_b) - kin.aim(*p_a);
    d(kPan) = std::remainder(d(kPan), 2 * M_PI);
    qdot_ff = d / T;
  }
  const Eigen::Vector2d q_late = head.predictQ(head.time() + L);
  // The prediction's own error rate, measured: the aim at the ball's measured ray against the
  // predicted aim over the last three frames (all against the current prediction, so that a
  // new prediction is not read as motion), the two rates combined by minmod (the smaller where
  // they agree in sign, else none): a prediction that missed the bounce or its rebound drifts
  // off the ball at a steady rate, which the feedback alone would trail by rate / lambda, while
  // the one interval that holds the bounce (true and predicted a little apart) gives a spike
  // that minmod drops.
  Eigen::Vector2d residual_rate = Eigen::Vector2d::Zero();
  if (seen) {
    const Eigen::Vector3d ray = head.cameraPose() * (m.cam.ray(ball_px->x(), ball_px->y()) * 2.0);
    const Eigen::Vector2d aim_meas = kin.aim(ray);
    auto rate = [&](double t0, const Eigen::Vector2d& m0, double t1, const Eigen::Vector2d& m1,
                    Eigen::Vector2d* r) {
      if (!(t1 - t0 > 1e-6 && t1 - t0 <= 1.5 * T)) return false;
      const std::optional<Eigen::Vector3d> p0 = predict(t0), p1 = predict(t1);
      if (!p0 || !p1) return false;
      Eigen::Vector2d d = (m1 - m0) - (kin.aim(*p1) - kin.aim(*p0));
      d(kPan) = std::remainder(d(kPan), 2 * M_PI);
      *r = d / (t1 - t0);
      return r->allFinite();
    };
    Eigen::Vector2d r1, r2;
    if (have_pred && m.cfg.image_rate_gain > 0 && m.seen_count >= 2 &&
        rate(m.seen_t[1], m.seen_aim[1], m.seen_t[0], m.seen_aim[0], &r1) &&
        rate(m.seen_t[0], m.seen_aim[0], t, aim_meas, &r2)) {
      for (int j = 0; j < kPanTiltJoints; ++j)
        residual_rate(j) = r1(j) * r2(j) <= 0 ? 0.0
                           : (r1(j) > 0 ? std::min(r1(j), r2(j)) : std::max(r1(j), r2(j)));
      residual_rate *= m.cfg.image_rate_gain;
    }
    m.seen_t[1] = m.seen_t[0];
    m.seen_aim[1] = m.seen_aim[0];
    m.seen_t[0] = t;
    m.seen_aim[0] = aim_meas;
    m.seen_count = std::min(m.seen_count + 1, 2);
  }
  if (seen) {
    // The measured point moved over the latency by what the prediction (corrected by its
    // measured error rate) and the commands in flight say (latency compensation), in
    // normalised coordinates.
    double x = (ball_px->x() - m.cam.cx) / m.cam.fx, y = (ball_px->y() - m.cam.cy) / m.cam.fy;
    double Z = 2.0;
    if (have_pred) {
      const Eigen::Vector3d a = kin.cameraPose(head.q()).inverse() * *p_now;
      Eigen::Vector3d b = kin.cameraPose(q_late).inverse() * *p_late;
      if (residual_rate.squaredNorm() > 0 && b.z() > 0) {
        // Where the corrected aim points at t + L, at the predicted depth.
        const Eigen::Vector2d aim_b = kin.aim(*p_late) + residual_rate * L;
        const double depth = (*p_late - kin.cameraPose(q_late).translation()).norm();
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
      for (int c = 0; c < 2; ++c) eJe[r][c] = J(r, c);
    m.task.set_eJe(eJe);
    const vpColVector qd = m.task.computeControlLaw();
    out.qdot = Eigen::Vector2d(qd[0], qd[1]) + qdot_ff + residual_rate;
    out.mode = TrackingMode::kServo;
  } else if (have_pred) {
    // Not in view (yet): point at the predicted position.
    Eigen::Vector2d e = kin.aim(*p_late) - q_late;
    e(kPan) = std::remainder(e(kPan), 2 * M_PI);
    // Toward the target no faster than the head can stop there (acceleration limit, with a
    // margin for the latency): a head that slews past the ball at full speed overshoots by
    // more than the view.
    Eigen::Vector2d approach = m.cfg.pointing_gain * e;
    for (int j = 0; j < kPanTiltJoints; ++j) {
      // sqrt(2 a |e|) with half the acceleration limit a.
      const double stop = std::sqrt(head.limits().acceleration_max * std::abs(e(j)));
      approach(j) = std::clamp(approach(j), -stop, stop);
    }
    out.qdot = approach + qdot_ff;
    out.mode = TrackingMode::kPointing;
    out.message = t - m.last_seen > m.cfg.lost_after ? "ball not in view: pointing at prediction"
                                                      : "ball missed this frame: pointing at prediction";
  } else {
    out.qdot.setZero();
    out.mode = TrackingMode::kLost;
    out.message = "ball lost and no prediction: holding";
  }
  if (have_pred && out.mode != TrackingMode::kLost && preview &&
      !out.at_joint_limit && out.qdot.allFinite()) {
    // Within the acceleration limit: the law's velocity for this period and the next ones
    // (the chord of the predicted aim per period, the measured error rate, the feedback
    // decaying at its gain), planned from the head's velocity when this command acts.
    const int K = m.cfg.preview_periods + 1;
    std::vector<Eigen::Vector2d> ff = {qdot_ff};
    std::optional<Eigen::Vector3d> p0 = p_b;
    for (int k = 1; k < K && p0; ++k) {
      const std::optional<Eigen::Vector3d> p1 = predict(t_a + (k + 1) * T);
      if (!p1 || !p1->allFinite()) break;
      Eigen::Vector2d d = kin.aim(*p1) - kin.aim(*p0);
      d(kPan) = std::remainder(d(kPan), 2 * M_PI);
      ff.push_back(d / T);
      p0 = p1;
    }
    if (static_cast<int>(ff.size()) == K) {
      const Eigen::Vector2d fb = out.qdot - qdot_ff - residual_rate;
      PanTiltHead ahead = head;
      ahead.advanceTo(t_a);
      JointPreviewConfig pc;
      pc.period = T;
      pc.acceleration_max = head.limits().acceleration_max;
      pc.velocity_max = head.limits().velocity_max;
      // The head's next exposures: t + k T, i.e. T - latency (mod T) into the first period.
      pc.frame_offset = T - std::fmod(head.limits().latency, T);
      if (!(pc.frame_offset > 1e-6 && pc.frame_offset <= T)) pc.frame_offset = T;
      const double gain = out.mode == TrackingMode::kServo ? m.cfg.lambda : m.cfg.pointing_gain;
      for (int j = 0; j < kPanTiltJoints; ++j) {
        std::vector<double> nominal(K);
        for (int k = 0; k < K; ++k)
          nominal[k] = ff[k](j) + residual_rate(j) + fb(j) * std::exp(-gain * k * T);
        out.qdot(j) = previewCommand(ahead.qdot()(j), nominal, pc);
      }
    }
  }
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

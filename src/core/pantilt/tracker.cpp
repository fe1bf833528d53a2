#include "topspin/pantilt/tracker.h"

#include <algorithm>
#include <cmath>

#include "topspin/vision/brand_recognition.h"

namespace topspin {
namespace pantilt {

std::string TrackerConfig::validate() const {
  const std::string s = servo.validate();
  if (!s.empty()) return s;
  if (!(prediction_timeout > 0)) return "prediction_timeout must be positive [s]";
  if (!(max_velocity_sigma > 0)) return "max_velocity_sigma must be positive [m/s]";
  if (!(max_prediction_px > 0)) return "max_prediction_px must be positive [px]";
  if (!(home_after >= 0)) return "home_after must be non-negative [s]";
  if (!(search_px > 0)) return "search_px must be positive [px]";
  if (!(ball_radius > 0)) return "ball_radius must be positive [m]";
  if (!home.allFinite()) return "home must be finite [m]";
  return "";
}

Tracker::Tracker(const TrackerConfig& config, const physics::Model& model,
                 const PanTiltKinematics& kinematics, const PanTiltLimits& limits)
    : cfg_(config), model_(model), prop_(model), kinematics_(kinematics), limits_(limits) {
  // Pointing needs no intrinsics; the servo takes the camera's from setCamera().
  servo_ = std::make_unique<PanTiltServo>(K_, cfg_.servo);
}

void Tracker::setCamera(const vision::LongLensIntrinsics& K) {
  if (!have_camera_ || K.fx != K_.fx || K.cx != K_.cx || K.cy != K_.cy || K.width != K_.width) {
    K_ = K;
    servo_ = std::make_unique<PanTiltServo>(K_, cfg_.servo);
  }
  have_camera_ = true;
}

void Tracker::ensureHead() {
  if (!head_) head_ = std::make_unique<PanTiltHead>(kinematics_, limits_);
}

bool Tracker::readyForImages() {
  if (!have_camera_) return false;
  ensureHead();
  return true;
}

std::optional<TrackerCycle> Tracker::joints(double t, const Eigen::Vector2d& q,
                                            const Eigen::Vector2d& qdot) {
  have_joints_ = true;
  ensureHead();
  head_->sync(t, q, qdot);
  // No image this frame (ball not in view): the joint state drives the cycle.
  if (t - last_cycle_ >= 0.75 * cfg_.servo.period) return cycle(t, std::nullopt);
  return std::nullopt;
}

StartUse Tracker::takeStart(const TrackerStart& next, bool spin_valid) {
  // judgeStart: a start whose velocity σ is above max_velocity_sigma drops the arc in use only
  // for a new flight (the filter restarted); in the same flight (a bounce just taken) the arc
  // that flew through the bounce stays, as it does for a start below the contact height still
  // descending (an observation just after the contact taken as one before it).
  TrackerStart current;
  current.state = start_;
  current.trajectory_id = start_id_;
  const StartUse use =
      judgeStart(next, have_start_ ? &current : nullptr, cfg_.max_velocity_sigma, model_);
  if (use == StartUse::kDrop) have_start_ = false;
  if (use != StartUse::kUse) return use;
  start_ = next.state;
  if (!spin_valid) start_.w.setZero();
  start_id_ = next.trajectory_id;
  have_start_ = true;
  last_usable_ = start_.t;
  return use;
}

std::optional<Eigen::Vector3d> Tracker::predicted(double t) const {
  if (!have_start_ || t - start_.t > cfg_.prediction_timeout || t < start_.t - 0.05)
    return std::nullopt;
  if (t < start_.t) {
    // The servo reads the arc at its last images' times, a frame or two before the newest
    // start: one RK4 step back; none across the table (a bounce between t and the start).
    const physics::BallState b = prop_.rk4Step(start_, t - start_.t);
    const physics::TableGeometry& g = model_.table;
    const bool over_table = std::abs(b.p.x()) <= g.halfLength() && std::abs(b.p.y()) <= g.halfWidth();
    if (!b.p.allFinite() || (over_table && b.p.z() < g.surface_z + model_.flight.ball.radius))
      return std::nullopt;
    return b.p;
  }
  const Eigen::Vector3d p = prop_.statesAt(start_, {t})[0].p;
  if (!p.allFinite()) return std::nullopt;
  return p;
}

std::optional<TrackerCycle> Tracker::image(double t, const cv::Mat& gray) {
  ensureHead();
  if (t < head_->time() - cfg_.servo.period) return std::nullopt;
  if (t > head_->time()) head_->advanceTo(t);
  // Where the prediction puts the ball in this image, then the disc itself.
  const double full = std::max(K_.width, K_.height);
  vision::BallImage guess{K_.cx, K_.cy, 10.0, 1.0}, found;
  double search = full;
  const std::optional<Eigen::Vector3d> p = predicted(t);
  if (p) {
    const Eigen::Vector3d pc = head_->cameraPose().inverse() * *p;
    if (pc.z() > 3 * cfg_.ball_radius) {
      const Eigen::Vector2d uv = K_.project(pc);
      guess = {uv.x(), uv.y(), K_.fx * cfg_.ball_radius / pc.z(), 1.0};
      search = cfg_.search_px + 2 * guess.radius;
    }
  }
  const bool have_guess = search < full;
  bool ok = vision::locateBall(gray, guess, search, &found);
  if (!ok && have_guess) ok = vision::locateBall(gray, {K_.cx, K_.cy, 10.0, 1.0}, full, &found);
  if (!ok) return cycle(t, std::nullopt);
  const Eigen::Vector2d px(found.u, found.v);
  // Depth along the ray from the prediction, else the last one, else a table-sized guess.
  double depth = sight_.lastDepth().value_or(2.0);
  if (p) depth = (*p - head_->cameraPose().translation()).norm();
  sight_.add(t, head_->cameraPose(), K_, px, depth);
  trust_prediction_ =
      !have_guess || (px - Eigen::Vector2d(guess.u, guess.v)).norm() <= cfg_.max_prediction_px;
  last_image_t_ = t;
  return cycle(t, px);
}

TrackerCycle Tracker::cycle(double t, const std::optional<Eigen::Vector2d>& px) {
  ensureHead();
  last_cycle_ = t;
  TrackerCycle c;
  BallPredictor predict = [this](double tq) { return predicted(tq); };
  bool have_pred = predicted(t).has_value();
  // Lead with the line of sight where the prediction is missing or disagrees with the image.
  const bool trust = trust_prediction_ || t - last_image_t_ > cfg_.servo.lost_after;
  c.led_by_sight = (!have_pred || !trust) && sight_.predict(t).has_value();
  if (c.led_by_sight) {
    predict = [this](double tq) { return sight_.predict(tq); };
    have_pred = true;
  } else if (!trust) {
    predict = nullptr;
    have_pred = false;
  }
  const Eigen::Vector3d home = cfg_.home;
  const bool go_home = !have_pred && !px && t - last_usable_ > cfg_.home_after;
  if (go_home) predict = [home](double) { return std::optional<Eigen::Vector3d>(home); };
  c.out = servo_->update(t, px, *head_, predict);
  ServoOutput& out = c.out;
  if (go_home) {
    out.mode = TrackingMode::kLost;
    out.message = "ball lost and no prediction: looking at home";
  } else if (c.led_by_sight) {
    out.message += std::string(out.message.empty() ? "" : "; ") +
                   (trust ? "no prediction" : "prediction disagrees with the image") +
                   ": led by the line of sight";
  }
  if (out.qdot.cwiseAbs().maxCoeff() > limits_.velocity_max) {
    // The head saturates: the ball crosses the view faster than the head can turn.
    c.beyond_velocity = true;
    out.message += std::string(out.message.empty() ? "" : "; ") +
                   "command beyond the velocity limit: the ball is faster than the head";
  }
  head_->command(t, out.qdot);
  return c;
}

}  // namespace pantilt
}  // namespace topspin

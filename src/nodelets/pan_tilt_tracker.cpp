/// @file topspin/PanTiltTracker: one pan-tilt head's tracking loop. Inputs: the head's
/// `<head>/joint_states`, its long-lens `<head>/image_raw` + `<head>/camera_info`, the predicted
/// trajectory `prediction` (PredictedTrajectory) and the filter's `state` (BallState, published
/// every frame, also while a prediction is held back), the newer of the two extended with the
/// flight model; the head's base pose and limits from the heads' description (`~heads_ns`,
/// config/pan_tilt_heads.yaml, bridge::readHeadConfigs: the one BallSimulator's heads and their
/// tf are made from). Each camera frame: the ball's disc is located (vision::locateBall,
/// around the predicted image point, else the full frame) and vision::PanTiltServo (ViSP vpServo
/// IBVS on the image point + feed-forward from the prediction over the command latency,
/// anticipating the head's acceleration limit along the predicted arc through its bounce) gives
/// the joint velocity command on `<head>/command` (sensor_msgs/JointState velocity). Without an
/// image (ball not in view) the joint state drives the cycle and the head points at the
/// predicted position; with no usable prediction it holds, and looks at ~home after ~home_after. Reports every cycle on
/// `<head>/tracking` (TrackingStatus) and the tracking error, mode and joint limits on
/// diagnostics. When the prediction disagrees with the image (a filter that missed a bounce or
/// restarted) or is missing, the head is led by the camera's own line of sight
/// (vision::SightLinePredictor). While someone subscribes to `markers/pantilt` (rviz), every cycle
/// publishes the head's line of sight there (bridge::lineOfSightMarker, ns = the head): the
/// camera's optical axis in the tracker's model of the head, as long as the distance to the
/// predicted ball (else the last depth along the ray, else 2 m). All logic is in core
/// (vision/pan_tilt*.h); this file converts and routes.
#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>

#include <cv_bridge/cv_bridge.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>

#include <topspin/BallState.h>
#include <topspin/PredictedTrajectory.h>
#include <topspin/TrackingStatus.h>

#include "topspin/io/stamp_gate.h"
#include "topspin/physics/propagator.h"
#include "topspin/ros/converters.h"
#include "topspin/ros/markers.h"
#include "topspin/ros/node_params.h"
#include "topspin/ros/pan_tilt_head_config.h"
#include "topspin/ros/pan_tilt_tracker_params.h"
#include "topspin/vision/brand_recognition.h"
#include "topspin/vision/pan_tilt_servo.h"
#include "topspin/vision/sight_line_predictor.h"
#include "topspin/vision/tracker_start.h"

namespace topspin {
namespace nodelets {

class PanTiltTracker : public nodelet::Nodelet {
 private:
  void onInit() override;
  bool readParameters(std::string* error);
  void onJointState(const sensor_msgs::JointState::ConstPtr& m);
  void onInfo(const sensor_msgs::CameraInfo::ConstPtr& m);
  void onImage(const sensor_msgs::Image::ConstPtr& m);
  void onPrediction(const topspin::PredictedTrajectory::ConstPtr& m);
  void onState(const topspin::BallState::ConstPtr& m);
  /// A start state (prediction or filter state) in; the newest usable one drives the prediction.
  void takeStart(const topspin::BallState& m, const std::string& frame, const char* what);
  void onTimer(const ros::WallTimerEvent&);
  /// One control cycle at t [s] with the ball's image point (nullopt: not seen).
  void cycle(double t, const std::optional<Eigen::Vector2d>& px);
  vision::SightLinePredictor sight_;
  bool trust_prediction_ = true;   ///< the last image agreed with the prediction
  double last_image_t_ = -1e300;   ///< [s]
  int sight_cycles_ = 0, fast_cycles_ = 0;
  bool haveHead();
  std::optional<Eigen::Vector3d> predicted(double t) const;
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);

  bridge::PanTiltTrackerParams params_;
  bridge::PanTiltHeadConfig head_config_;  ///< base pose and limits from the heads' description
  physics::Model model_;
  std::unique_ptr<physics::Propagator> prop_;
  vision::LongLensIntrinsics K_;
  bool have_info_ = false;
  std::unique_ptr<vision::PanTiltHead> head_;   ///< the tracker's model of the head
  std::unique_ptr<vision::PanTiltServo> servo_;
  bool have_joints_ = false;
  double last_cycle_ = -1e300;
  // The latest prediction's start state.
  bool have_prediction_ = false;
  physics::BallState pred_start_;
  int pred_id_ = -1;             ///< trajectory_id of pred_start_ (a new one: the filter restarted)
  double last_usable_ = -1e300;  ///< time of the last usable start state [s]
  ros::Subscriber joint_sub_, info_sub_, image_sub_, pred_sub_, state_sub_;
  ros::Publisher command_pub_, status_pub_, sight_pub_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::WallTimer timer_;
  std::mutex mutex_;
  // Diagnostics since the last update.
  std::vector<double> errors_;
  int cycles_ = 0, servo_cycles_ = 0, limit_cycles_ = 0, bad_inputs_ = 0;
  /// The image stream's stamp gate against ros::Time::now() (a future image would advance the
  /// head's clock and make every real image "older than the joint state").
  io::StampGate image_gate_;
  long stamp_future_ = 0, stamp_order_ = 0, lagging_ = 0;
  double max_lag_ = 0.0;  ///< largest image lag since the last diagnostics [s]
  std::string last_mode_ = "none", last_message_;
};

bool PanTiltTracker::readParameters(std::string* error) {
  bridge::ParamSet set;
  bridge::declare(&params_, &set);
  *error = set.read(getPrivateNodeHandle());
  if (error->empty()) *error = bridge::servoConfig(params_).validate();
  if (error->empty()) *error = bridge::checkStampGate(params_.stamps);
  if (!error->empty()) return false;
  image_gate_.setConfig(params_.stamps);
  // The head's base pose and limits: the heads' description, read as the simulated heads read it.
  std::vector<bridge::PanTiltHeadConfig> heads;
  *error = bridge::readHeadConfigs(ros::NodeHandle(getNodeHandle(), params_.heads_ns), &heads);
  if (!error->empty()) return false;
  const bridge::PanTiltHeadConfig* own = bridge::findHead(heads, params_.head);
  if (!own) {
    *error = "parameter ~head: '" + params_.head + "' is not one of the heads in " +
             ros::NodeHandle(getNodeHandle(), params_.heads_ns).getNamespace() + "/heads";
    return false;
  }
  head_config_ = *own;
  return bridge::loadModelParam(params_.model, params_.setup, &model_, error);
}

void PanTiltTracker::onInit() {
  std::string error;
  if (!readParameters(&error)) {
    NODELET_FATAL("PanTiltTracker: %s", error.c_str());
    throw std::runtime_error(error);
  }
  prop_ = std::make_unique<physics::Propagator>(model_);
  // Pointing needs no intrinsics; the servo takes the camera's from its first camera_info.
  servo_ = std::make_unique<vision::PanTiltServo>(K_, bridge::servoConfig(params_));
  // getNodeHandle(): this nodelet's callbacks run one at a time, in the order published.
  ros::NodeHandle& nh = getNodeHandle();
  const std::string& h = params_.head;
  command_pub_ = nh.advertise<sensor_msgs::JointState>(h + "/command", 10);
  status_pub_ = nh.advertise<topspin::TrackingStatus>(h + "/tracking", 50);
  sight_pub_ = nh.advertise<visualization_msgs::Marker>("markers/pantilt", 20);
  const ros::TransportHints fast = ros::TransportHints().tcpNoDelay();
  joint_sub_ = nh.subscribe(h + "/joint_states", 20, &PanTiltTracker::onJointState, this, fast);
  info_sub_ = nh.subscribe(h + "/camera_info", 2, &PanTiltTracker::onInfo, this);
  image_sub_ = nh.subscribe(h + "/image_raw", 5, &PanTiltTracker::onImage, this, fast);
  pred_sub_ = nh.subscribe("prediction", 20, &PanTiltTracker::onPrediction, this, fast);
  state_sub_ = nh.subscribe("state", 20, &PanTiltTracker::onState, this, fast);
  updater_ = std::make_unique<diagnostic_updater::Updater>(nh, getPrivateNodeHandle(), getName());
  updater_->setHardwareID(h);
  updater_->add("pan-tilt tracking " + h, this, &PanTiltTracker::diagnose);
  timer_ = nh.createWallTimer(ros::WallDuration(1.0), &PanTiltTracker::onTimer, this);
  const Eigen::Vector3d& b = head_config_.base.position;
  NODELET_INFO("PanTiltTracker: head %s at (%.2f, %.2f, %.2f) m, %.0f Hz, latency %.1f ms",
               h.c_str(), b.x(), b.y(), b.z(), params_.rate_hz, 1e3 * head_config_.limits.latency);
}

bool PanTiltTracker::haveHead() {
  if (head_) return true;
  if (!have_joints_ && !have_info_) return false;
  head_ = std::make_unique<vision::PanTiltHead>(head_config_.base.kinematics(), head_config_.limits);
  return true;
}

void PanTiltTracker::onInfo(const sensor_msgs::CameraInfo::ConstPtr& m) {
  vision::LongLensIntrinsics K;
  K.fx = m->K[0];
  K.fy = m->K[4];
  K.cx = m->K[2];
  K.cy = m->K[5];
  K.width = static_cast<int>(m->width);
  K.height = static_cast<int>(m->height);
  const std::string err = K.validate();
  std::lock_guard<std::mutex> lock(mutex_);
  if (!err.empty()) {
    ++bad_inputs_;
    NODELET_WARN_THROTTLE(2.0, "PanTiltTracker: %s/camera_info dropped: %s", params_.head.c_str(),
                          err.c_str());
    return;
  }
  if (!have_info_ || K.fx != K_.fx || K.cx != K_.cx || K.cy != K_.cy || K.width != K_.width) {
    K_ = K;
    servo_ = std::make_unique<vision::PanTiltServo>(K_, bridge::servoConfig(params_));
  }
  have_info_ = true;
}

void PanTiltTracker::onJointState(const sensor_msgs::JointState::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  const double t = bridge::toSec(m->header.stamp);
  const bool named = m->name.empty() || (m->name.size() == 2 && m->name[0] == "pan" && m->name[1] == "tilt");
  if (m->position.size() != 2 || !named || !std::isfinite(t) ||
      !std::isfinite(m->position[0]) || !std::isfinite(m->position[1])) {
    ++bad_inputs_;
    NODELET_WARN_THROTTLE(2.0, "PanTiltTracker: %s/joint_states dropped: expected finite "
                          "position [pan, tilt]", params_.head.c_str());
    return;
  }
  have_joints_ = true;
  if (!haveHead()) return;
  Eigen::Vector2d qdot = Eigen::Vector2d::Zero();
  if (m->velocity.size() == 2 && std::isfinite(m->velocity[0]) && std::isfinite(m->velocity[1]))
    qdot = Eigen::Vector2d(m->velocity[0], m->velocity[1]);
  head_->sync(t, Eigen::Vector2d(m->position[0], m->position[1]), qdot);
  // No image this frame (ball not in view): the joint state drives the cycle.
  if (t - last_cycle_ >= 0.75 / params_.rate_hz) cycle(t, std::nullopt);
}

void PanTiltTracker::onPrediction(const topspin::PredictedTrajectory::ConstPtr& m) {
  takeStart(m->start, m->header.frame_id, "prediction");
}

void PanTiltTracker::onState(const topspin::BallState::ConstPtr& m) {
  takeStart(*m, m->header.frame_id, "state");
}

void PanTiltTracker::takeStart(const topspin::BallState& m, const std::string& frame,
                               const char* what) {
  physics::BallState s;
  estimation::StateCovariance cov;
  bridge::StateInfo info;
  std::string err = bridge::fromMsg(m, &s, &cov, &info);
  if (err.empty() && frame != params_.frame) err = "frame is '" + frame + "', not " + params_.frame;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!err.empty()) {
    ++bad_inputs_;
    NODELET_WARN_THROTTLE(2.0, "PanTiltTracker: %s dropped: %s", what, err.c_str());
    return;
  }
  // vision::judgeStart: a start whose velocity σ is above max_velocity_sigma drops the arc in
  // use only for a new flight (the filter restarted); in the same flight (a bounce just taken)
  // the arc that flew through the bounce stays, as it does for a start below the contact
  // height still descending (an observation just after the contact taken as one before it).
  vision::TrackerStart next;
  next.state = s;
  next.velocity_sigma = std::sqrt(cov.diagonal().segment<3>(estimation::kVx).maxCoeff());
  next.trajectory_id = info.trajectory_id;
  vision::TrackerStart current;
  current.state = pred_start_;
  current.trajectory_id = pred_id_;
  const vision::StartUse use = vision::judgeStart(next, have_prediction_ ? &current : nullptr,
                                                  params_.max_velocity_sigma, model_);
  if (use == vision::StartUse::kDrop) have_prediction_ = false;
  if (use != vision::StartUse::kUse) return;
  if (!info.spin_valid) s.w.setZero();
  pred_start_ = s;
  pred_id_ = info.trajectory_id;
  have_prediction_ = true;
  last_usable_ = s.t;
}

std::optional<Eigen::Vector3d> PanTiltTracker::predicted(double t) const {
  if (!have_prediction_ || t - pred_start_.t > params_.prediction_timeout || t < pred_start_.t - 0.05)
    return std::nullopt;
  if (t < pred_start_.t) {
    // The servo reads the arc at its last images' times, a frame or two before the newest
    // start: one RK4 step back; none across the table (a bounce between t and the start).
    const physics::BallState b = prop_->rk4Step(pred_start_, t - pred_start_.t);
    const physics::TableGeometry& g = model_.table;
    const bool over_table = std::abs(b.p.x()) <= g.halfLength() && std::abs(b.p.y()) <= g.halfWidth();
    if (!b.p.allFinite() || (over_table && b.p.z() < g.surface_z + model_.flight.ball.radius))
      return std::nullopt;
    return b.p;
  }
  const Eigen::Vector3d p = prop_->statesAt(pred_start_, {t})[0].p;
  if (!p.allFinite()) return std::nullopt;
  return p;
}

void PanTiltTracker::onImage(const sensor_msgs::Image::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  const double t = bridge::toSec(m->header.stamp);
  if (!have_info_ || !haveHead()) {
    NODELET_WARN_THROTTLE(2.0, "PanTiltTracker: %s image before camera_info and joint state",
                          params_.head.c_str());
    return;
  }
  const double now = ros::Time::now().toSec();
  const io::StampGate::Result g = image_gate_.check(t, now);
  if (!g.accepted()) {
    ++bad_inputs_;
    if (g.verdict == io::StampGate::Verdict::kFuture) ++stamp_future_;
    if (g.verdict == io::StampGate::Verdict::kNotAfter) ++stamp_order_;
    NODELET_WARN_THROTTLE(2.0, "PanTiltTracker: %s image dropped: header.%s", params_.head.c_str(),
                          image_gate_.describe(g, t, now).c_str());
    return;
  }
  if (g.lagging) {
    ++lagging_;
    NODELET_WARN_THROTTLE(2.0, "PanTiltTracker: %s image %s", params_.head.c_str(),
                          image_gate_.describe(g, t, now).c_str());
  }
  max_lag_ = std::max(max_lag_, g.lag);
  cv_bridge::CvImageConstPtr img;
  try {
    img = cv_bridge::toCvShare(m, "mono8");
  } catch (const std::exception& e) {
    ++bad_inputs_;
    NODELET_WARN_THROTTLE(2.0, "PanTiltTracker: %s image dropped: %s", params_.head.c_str(), e.what());
    return;
  }
  if (t < head_->time() - 1.0 / params_.rate_hz) {
    ++bad_inputs_;
    NODELET_WARN_THROTTLE(2.0, "PanTiltTracker: %s image older than the joint state, dropped",
                          params_.head.c_str());
    return;
  }
  if (t > head_->time()) head_->advanceTo(t);
  // Where the prediction puts the ball in this image, then the disc itself.
  vision::BallImage guess{K_.cx, K_.cy, 10.0, 1.0}, found;
  double search = std::max(K_.width, K_.height);
  if (const auto p = predicted(t)) {
    const Eigen::Vector3d pc = head_->cameraPose().inverse() * *p;
    if (pc.z() > 3 * params_.ball_radius) {
      const Eigen::Vector2d uv = K_.project(pc);
      guess = {uv.x(), uv.y(), K_.fx * params_.ball_radius / pc.z(), 1.0};
      search = params_.search_px + 2 * guess.radius;
    }
  }
  const bool have_guess = search < std::max(K_.width, K_.height);
  bool ok = vision::locateBall(img->image, guess, search, &found);
  if (!ok && have_guess)
    ok = vision::locateBall(img->image, {K_.cx, K_.cy, 10.0, 1.0}, std::max(K_.width, K_.height), &found);
  if (!ok) {
    cycle(t, std::nullopt);
    return;
  }
  const Eigen::Vector2d px(found.u, found.v);
  // Depth along the ray from the prediction, else the last one, else a table-sized guess.
  double depth = sight_.lastDepth().value_or(2.0);
  if (const auto p = predicted(t)) depth = (*p - head_->cameraPose().translation()).norm();
  sight_.add(t, head_->cameraPose(), K_, px, depth);
  trust_prediction_ =
      !have_guess || (px - Eigen::Vector2d(guess.u, guess.v)).norm() <= params_.max_prediction_px;
  last_image_t_ = t;
  cycle(t, px);
}

void PanTiltTracker::cycle(double t, const std::optional<Eigen::Vector2d>& px) {
  if (!head_ || !servo_) return;
  last_cycle_ = t;
  vision::BallPredictor predict = [this](double tq) { return predicted(tq); };
  bool have_pred = predicted(t).has_value();
  // Lead with the line of sight where the prediction is missing or disagrees with the image.
  const bool trust = trust_prediction_ || t - last_image_t_ > params_.lost_after;
  const bool use_sight = (!have_pred || !trust) && sight_.predict(t).has_value();
  if (use_sight) {
    predict = [this](double tq) { return sight_.predict(tq); };
    have_pred = true;
    ++sight_cycles_;
  } else if (!trust) {
    predict = nullptr;
    have_pred = false;
  }
  const Eigen::Vector3d home(params_.home_x, params_.home_y, params_.home_z);
  const bool go_home = !have_pred && !px && t - last_usable_ > params_.home_after;
  if (go_home) predict = [home](double) { return std::optional<Eigen::Vector3d>(home); };
  vision::ServoOutput out = servo_->update(t, px, *head_, predict);
  if (go_home) {
    out.mode = vision::TrackingMode::kLost;
    out.message = "ball lost and no prediction: looking at home";
  } else if (use_sight) {
    out.message += std::string(out.message.empty() ? "" : "; ") +
                   (trust ? "no prediction" : "prediction disagrees with the image") +
                   ": led by the line of sight";
  }
  if (out.qdot.cwiseAbs().maxCoeff() > head_config_.limits.velocity_max) {
    // The head saturates: the ball crosses the view faster than the head can turn.
    ++fast_cycles_;
    out.message += std::string(out.message.empty() ? "" : "; ") +
                   "command beyond the velocity limit: the ball is faster than the head";
  }
  head_->command(t, out.qdot);
  sensor_msgs::JointStatePtr cmd(new sensor_msgs::JointState);
  cmd->header.stamp = bridge::toRosTime(t);
  cmd->name = {"pan", "tilt"};
  cmd->velocity = {out.qdot(vision::kPan), out.qdot(vision::kTilt)};
  command_pub_.publish(cmd);
  topspin::TrackingStatusPtr st(new topspin::TrackingStatus);
  st->header.stamp = cmd->header.stamp;
  st->header.frame_id = params_.head + "_optical";
  st->head = params_.head;
  st->mode = out.mode == vision::TrackingMode::kServo      ? topspin::TrackingStatus::MODE_SERVO
             : out.mode == vision::TrackingMode::kPointing ? topspin::TrackingStatus::MODE_POINTING
                                                           : topspin::TrackingStatus::MODE_LOST;
  st->error_px = out.error_px;
  st->at_joint_limit = out.at_joint_limit;
  st->command = {out.qdot(vision::kPan), out.qdot(vision::kTilt)};
  st->message = out.message;
  status_pub_.publish(st);
  if (sight_pub_.getNumSubscribers() > 0) {
    const Eigen::Isometry3d pose = head_->cameraPose();
    double depth = sight_.lastDepth().value_or(2.0);
    if (const auto p = predicted(t)) depth = (*p - pose.translation()).norm();
    const Eigen::Vector3d end = pose.translation() + depth * pose.linear().col(2);
    sight_pub_.publish(bridge::lineOfSightMarker(
        params_.head, pose.translation(), end, out.mode == vision::TrackingMode::kServo,
        params_.frame));
  }
  ++cycles_;
  if (out.mode == vision::TrackingMode::kServo) ++servo_cycles_, errors_.push_back(out.error_px);
  if (out.at_joint_limit) {
    ++limit_cycles_;
    NODELET_WARN_THROTTLE(2.0, "PanTiltTracker: %s at a joint limit (pan %.3f, tilt %.3f rad): "
                          "the ball may be out of reach", params_.head.c_str(),
                          head_->q()(vision::kPan), head_->q()(vision::kTilt));
  }
  last_mode_ = vision::toString(out.mode);
  last_message_ = out.message;
}

void PanTiltTracker::onTimer(const ros::WallTimerEvent&) { updater_->update(); }

void PanTiltTracker::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  std::lock_guard<std::mutex> lock(mutex_);
  double median = -1, worst = -1;
  if (!errors_.empty()) {
    std::vector<double> e = errors_;
    std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
    median = e[e.size() / 2];
    worst = *std::max_element(errors_.begin(), errors_.end());
  }
  stat.add("mode", last_mode_);
  stat.add("cycles", cycles_);
  stat.add("cycles tracking the ball (servo)", servo_cycles_);
  stat.add("tracking error median [px]", median);
  stat.add("tracking error max [px]", worst);
  stat.add("cycles at a joint limit", limit_cycles_);
  stat.add("cycles led by the line of sight", sight_cycles_);
  stat.add("cycles beyond the velocity limit", fast_cycles_);
  stat.add("bad inputs dropped", bad_inputs_);
  stat.add("images ahead of the clock, dropped (total)", stamp_future_);
  stat.add("images out of order, dropped (total)", stamp_order_);
  stat.add("stamp order restarts (total)", image_gate_.resets());
  stat.add("lagging images (total)", lagging_);
  stat.add("max image lag [s]", max_lag_);
  stat.add("last message", last_message_);
  if (!head_ || !have_info_)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "waiting for joint states, camera_info and tf");
  else if (limit_cycles_ > 0)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "head at a joint limit");
  else if (worst > params_.max_error_px)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "tracking error above max_error_px");
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, last_mode_);
  errors_.clear();
  cycles_ = servo_cycles_ = limit_cycles_ = bad_inputs_ = sight_cycles_ = fast_cycles_ = 0;
  max_lag_ = 0.0;
}

}  // namespace nodelets
}  // namespace topspin

PLUGINLIB_EXPORT_CLASS(topspin::nodelets::PanTiltTracker, nodelet::Nodelet)

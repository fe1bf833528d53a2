/// @file topspin/PanTiltTracker: one pan-tilt head's tracking loop. Inputs: the head's
/// `<head>/joint_states`, its long-lens `<head>/image_raw` + `<head>/camera_info`, the predicted
/// trajectory `prediction` (PredictedTrajectory) and the filter's `state` (BallState, published
/// every frame, also while a prediction is held back), the newer of the two extended with the
/// flight model; the head's base pose and limits from the heads' description (`~heads_ns`,
/// config/pan_tilt_heads.yaml, bridge::readHeadConfigs: the one BallSimulator's heads and their
/// tf are made from). Each camera frame: the ball's disc is located (vision::locateBall,
/// around the predicted image point, else the full frame) and pantilt::PanTiltServo (ViSP vpServo
/// IBVS on the image point + feed-forward from the prediction over the command latency,
/// anticipating the head's acceleration limit along the predicted arc through its bounce) gives
/// the joint velocity command on `<head>/command` (sensor_msgs/JointState velocity). Without an
/// image (ball not in view) the joint state drives the cycle and the head points at the
/// predicted position; with no usable prediction it holds, and looks at ~home after ~home_after. Reports every cycle on
/// `<head>/tracking` (TrackingStatus) and the tracking error, mode and joint limits on
/// diagnostics. When the prediction disagrees with the image (a filter that missed a bounce or
/// restarted) or is missing, the head is led by the camera's own line of sight
/// (pantilt::SightLinePredictor). The policy is pantilt::Tracker (core, pantilt/tracker.h, tested
/// without a master); this file converts messages, gates stamps, publishes and diagnoses. While
/// someone subscribes to `markers/pantilt` (rviz), every cycle publishes the head's line of sight
/// there (bridge::lineOfSightMarker, ns = the head): the camera's optical axis in the tracker's
/// model of the head, as long as the distance to the predicted ball (else the last depth along
/// the ray, else 2 m).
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
#include "topspin/pantilt/tracker.h"
#include "topspin/ros/converters.h"
#include "topspin/ros/markers.h"
#include "topspin/ros/node_params.h"
#include "topspin/ros/pan_tilt_head_config.h"
#include "topspin/ros/pan_tilt_tracker_params.h"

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
  /// Publishes one control cycle at t [s] (command and status) and counts it.
  void publish(double t, const pantilt::TrackerCycle& c);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);

  bridge::PanTiltTrackerParams params_;
  bridge::PanTiltHeadConfig head_config_;  ///< base pose and limits from the heads' description
  physics::Model model_;
  std::unique_ptr<pantilt::Tracker> tracker_;
  ros::Subscriber joint_sub_, info_sub_, image_sub_, pred_sub_, state_sub_;
  ros::Publisher command_pub_, status_pub_, sight_pub_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::WallTimer timer_;
  std::mutex mutex_;
  // Diagnostics since the last update.
  std::vector<double> errors_;
  int cycles_ = 0, servo_cycles_ = 0, limit_cycles_ = 0, bad_inputs_ = 0;
  int sight_cycles_ = 0, fast_cycles_ = 0;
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
  if (error->empty()) *error = bridge::trackerConfig(params_).validate();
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
  tracker_ = std::make_unique<pantilt::Tracker>(bridge::trackerConfig(params_), model_,
                                                head_config_.base.kinematics(), head_config_.limits);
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
  tracker_->setCamera(K);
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
  Eigen::Vector2d qdot = Eigen::Vector2d::Zero();
  if (m->velocity.size() == 2 && std::isfinite(m->velocity[0]) && std::isfinite(m->velocity[1]))
    qdot = Eigen::Vector2d(m->velocity[0], m->velocity[1]);
  const std::optional<pantilt::TrackerCycle> c =
      tracker_->joints(t, Eigen::Vector2d(m->position[0], m->position[1]), qdot);
  if (c) publish(t, *c);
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
  pantilt::TrackerStart next;
  next.state = s;
  next.velocity_sigma = std::sqrt(cov.diagonal().segment<3>(estimation::kVx).maxCoeff());
  next.trajectory_id = info.trajectory_id;
  tracker_->takeStart(next, info.spin_valid);
}

void PanTiltTracker::onImage(const sensor_msgs::Image::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  const double t = bridge::toSec(m->header.stamp);
  if (!tracker_->readyForImages()) {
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
  const std::optional<pantilt::TrackerCycle> c = tracker_->image(t, img->image);
  if (!c) {
    ++bad_inputs_;
    NODELET_WARN_THROTTLE(2.0, "PanTiltTracker: %s image older than the joint state, dropped",
                          params_.head.c_str());
    return;
  }
  publish(t, *c);
}

void PanTiltTracker::publish(double t, const pantilt::TrackerCycle& c) {
  const pantilt::ServoOutput& out = c.out;
  sensor_msgs::JointStatePtr cmd(new sensor_msgs::JointState);
  cmd->header.stamp = bridge::toRosTime(t);
  cmd->name = {"pan", "tilt"};
  cmd->velocity = {out.qdot(pantilt::kPan), out.qdot(pantilt::kTilt)};
  command_pub_.publish(cmd);
  topspin::TrackingStatusPtr st(new topspin::TrackingStatus);
  st->header.stamp = cmd->header.stamp;
  st->header.frame_id = params_.head + "_optical";
  st->head = params_.head;
  st->mode = out.mode == pantilt::TrackingMode::kServo      ? topspin::TrackingStatus::MODE_SERVO
             : out.mode == pantilt::TrackingMode::kPointing ? topspin::TrackingStatus::MODE_POINTING
                                                            : topspin::TrackingStatus::MODE_LOST;
  st->error_px = out.error_px;
  st->at_joint_limit = out.at_joint_limit;
  st->command = {out.qdot(pantilt::kPan), out.qdot(pantilt::kTilt)};
  st->message = out.message;
  status_pub_.publish(st);
  if (sight_pub_.getNumSubscribers() > 0 && tracker_->head()) {
    const Eigen::Isometry3d pose = tracker_->head()->cameraPose();
    double depth = tracker_->sight().lastDepth().value_or(2.0);
    if (const auto p = tracker_->predicted(t)) depth = (*p - pose.translation()).norm();
    const Eigen::Vector3d end = pose.translation() + depth * pose.linear().col(2);
    sight_pub_.publish(bridge::lineOfSightMarker(
        params_.head, pose.translation(), end, out.mode == pantilt::TrackingMode::kServo,
        params_.frame));
  }
  ++cycles_;
  if (c.led_by_sight) ++sight_cycles_;
  if (c.beyond_velocity) ++fast_cycles_;
  if (out.mode == pantilt::TrackingMode::kServo) ++servo_cycles_, errors_.push_back(out.error_px);
  if (out.at_joint_limit) {
    ++limit_cycles_;
    const Eigen::Vector2d& q = tracker_->head()->q();
    NODELET_WARN_THROTTLE(2.0, "PanTiltTracker: %s at a joint limit (pan %.3f, tilt %.3f rad): "
                          "the ball may be out of reach", params_.head.c_str(),
                          q(pantilt::kPan), q(pantilt::kTilt));
  }
  last_mode_ = pantilt::toString(out.mode);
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
  if (!tracker_->haveHead() || !tracker_->haveCamera())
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

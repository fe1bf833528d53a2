/// @file topspin/BallSimulator: the embedded default scene. Flies shots with the core simulator
/// (sim::LiveScene) and publishes what the camera system would: BallObservation at the camera
/// rate with noise, drops and outliers, the ground truth, and the static camera frames on tf2.
/// Time is ros::Time, so it follows /use_sim_time (a /clock from rosbag or a simulator).
#include <memory>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <std_msgs/Int32.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include <topspin/ShotTruth.h>

#include "topspin/physics/model.h"
#include "topspin/ros/camera_frames.h"
#include "topspin/ros/converters.h"
#include "topspin/ros/node_params.h"
#include "topspin/sim/live_scene.h"

namespace topspin {
namespace nodelets {

class BallSimulator : public nodelet::Nodelet {
 private:
  void onInit() override;
  /// Reads and validates every parameter; false (with *error) on the first bad one.
  bool readParameters(std::string* error);
  void tick(const ros::TimerEvent&);
  void publishTruth();

  bridge::SimulatorParams params_;
  physics::Model model_;
  std::unique_ptr<sim::LiveScene> scene_;
  ros::Publisher observation_pub_, truth_pub_, true_state_pub_, spin_pub_, finished_pub_;
  ros::Timer timer_;
  std::unique_ptr<tf2_ros::StaticTransformBroadcaster> static_tf_;
  bool finished_ = false;
  double first_tick_ = -1.0;  ///< time of the first tick [s]
};

bool BallSimulator::readParameters(std::string* error) {
  bridge::ParamSet set;
  bridge::declare(&params_, &set);
  *error = set.read(getPrivateNodeHandle());
  if (!error->empty()) return false;
  if (params_.speed_max < params_.speed_min) {
    *error = "parameter ~speed_max must be >= ~speed_min";
    return false;
  }
  if (params_.spin_max < params_.spin_min) {
    *error = "parameter ~spin_max must be >= ~spin_min";
    return false;
  }
  try {
    model_ = physics::loadModel(params_.model);
  } catch (const std::exception& e) {
    *error = std::string("parameter ~model: ") + e.what();
    return false;
  }
  return true;
}

void BallSimulator::onInit() {
  std::string error;
  if (!readParameters(&error)) {
    NODELET_FATAL("BallSimulator: %s", error.c_str());
    throw std::runtime_error(error);
  }
  ros::NodeHandle& nh = getNodeHandle();
  observation_pub_ = nh.advertise<topspin::BallObservation>("observation", 100);
  truth_pub_ = nh.advertise<topspin::ShotTruth>("sim/truth", 20, true);
  true_state_pub_ = nh.advertise<topspin::BallState>("sim/true_state", 100);
  spin_pub_ = nh.advertise<topspin::BallSpin>("spin", 20);
  finished_pub_ = nh.advertise<std_msgs::Int32>("sim/finished", 1, true);

  static_tf_ = std::make_unique<tf2_ros::StaticTransformBroadcaster>();
  if (!params_.cameras_file.empty()) {
    std::vector<geometry_msgs::TransformStamped> frames;
    error = bridge::loadCameraFrames(params_.cameras_file, &frames);
    if (!error.empty()) {
      NODELET_FATAL("BallSimulator: parameter ~cameras_file: %s", error.c_str());
      throw std::runtime_error(error);
    }
    for (auto& f : frames) f.header.stamp = ros::Time::now();
    static_tf_->sendTransform(frames);
  }

  sim::ShotConfig shots;
  shots.shots = params_.shots;
  shots.seed = static_cast<std::uint64_t>(params_.seed);
  shots.speed_min = params_.speed_min;
  shots.speed_max = params_.speed_max;
  shots.spin_min = params_.spin_min;
  shots.spin_max = params_.spin_max;
  shots.spin_axes = params_.spin_axes;
  shots.serve_fraction = params_.serve_fraction;
  sim::MeasurementConfig meas;
  meas.rate_hz = params_.rate_hz;
  meas.noise_sigma = params_.noise_sigma;
  meas.drop_prob = params_.drop_prob;
  meas.outlier_prob = params_.outlier_prob;
  meas.outlier_sigma = params_.outlier_sigma;
  meas.tail_s = params_.tail_s;
  // Under /use_sim_time the clock may still be zero here: the scene starts on the first tick.
  try {
    scene_ = std::make_unique<sim::LiveScene>(model_, shots, meas, params_.gap_s, 0.0);
  } catch (const std::exception& e) {
    NODELET_FATAL("BallSimulator: %s", e.what());
    throw;
  }
  timer_ = nh.createTimer(ros::Duration(1.0 / params_.rate_hz), &BallSimulator::tick, this);
  NODELET_INFO("BallSimulator: %s shots at %.0f Hz, noise %.1f mm, model %s",
               params_.shots > 0 ? std::to_string(params_.shots).c_str() : "endless",
               params_.rate_hz, 1e3 * params_.noise_sigma, model_.name.c_str());
}

void BallSimulator::publishTruth() {
  const sim::ShotTruth& t = scene_->truth();
  topspin::ShotTruth m;
  m.header.stamp = bridge::toRosTime(t.initial.t);
  m.header.frame_id = params_.frame;
  m.shot_id = t.id;
  m.shot_index = scene_->shotsStarted() - 1;
  const estimation::StateCovariance zero = estimation::StateCovariance::Zero();
  bridge::StateInfo info;
  info.trajectory_id = m.shot_index;
  info.spin_valid = true;
  info.phase = topspin::BallState::PHASE_INCOMING;
  m.initial = bridge::toMsg(t.initial, zero, info, params_.frame);
  m.has_bounce = t.has_bounce;
  if (t.has_bounce) m.bounce = bridge::toMsg(t.bounce.before, zero, info, params_.frame);
  m.has_hit = t.has_hit;
  info.phase = topspin::BallState::PHASE_AFTER_BOUNCE;
  if (t.has_hit) m.hit = bridge::toMsg(t.hit.before, zero, info, params_.frame);
  m.hit_plane_x = -1.37;
  m.end = bridge::toRosTime(scene_->shotEnd());
  truth_pub_.publish(m);
}

void BallSimulator::tick(const ros::TimerEvent&) {
  const ros::Time now = ros::Time::now();
  if (now.isZero()) return;  // sim time not started
  const double t = now.toSec();
  if (first_tick_ < 0.0) first_tick_ = t;
  if (t < first_tick_ + params_.start_delay) return;
  const sim::LiveFrame f = scene_->frameAt(t);
  if (f.finished && !finished_) {
    finished_ = true;
    std_msgs::Int32 n;
    n.data = scene_->shotsStarted();
    finished_pub_.publish(n);
    NODELET_INFO("BallSimulator: all %d shots flown", n.data);
  }
  if (!f.in_shot) return;
  if (f.new_shot) publishTruth();
  bridge::StateInfo info;
  info.trajectory_id = f.shot_index;
  info.spin_valid = true;
  true_state_pub_.publish(
      bridge::toMsg(f.truth, estimation::StateCovariance::Zero(), info, params_.frame));
  if (params_.publish_spin) {
    bridge::Spin s;
    s.t = t;
    s.w = f.truth.w;
    s.cov = Eigen::Matrix3d::Identity();
    s.method = topspin::BallSpin::METHOD_GIVEN;
    s.trajectory_id = f.shot_index;
    spin_pub_.publish(bridge::toMsg(s, params_.frame));
  }
  if (f.dropped) return;
  bridge::Observation o;
  o.t = t;
  o.p = f.measured;
  const double var = std::max(1e-8, params_.noise_sigma * params_.noise_sigma);
  o.R = var * Eigen::Matrix3d::Identity();
  o.frame = params_.frame;
  // Zero-copy inside the manager: publish a shared pointer.
  topspin::BallObservationPtr msg(new topspin::BallObservation(bridge::toMsg(o, "sim")));
  msg->header.stamp = now;
  observation_pub_.publish(msg);
}

}  // namespace nodelets
}  // namespace topspin

PLUGINLIB_EXPORT_CLASS(topspin::nodelets::BallSimulator, nodelet::Nodelet)

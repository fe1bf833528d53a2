/// @file topspin/SpinEstimation (brand mode): the pan-tilt cameras' images -> brand recognition,
/// the brand's pose in ball coordinates (001 eq 7-16), fusion of the cameras by confidence, spin
/// axis and rate (RANSAC plane, eq 17), re-estimated every frame, restarted after a bounce.
/// Publishes `brand` (BrandObservation, per camera and frame) and `spin` (BallSpin, method
/// BRAND with covariance; when the brand cannot be read it republishes the trajectory estimate
/// from `spin_prior` as METHOD_TRAJECTORY, and publishes nothing when neither exists).
/// Each image enters at its stamp; cameras whose previous images shared a stamp are one instant
/// (fused by confidence), a camera on another trigger phase (staggered heads) is its own.
/// All logic is in core (vision/brand_*.h); this file converts and routes.
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <sstream>
#include <tuple>

#include <cv_bridge/cv_bridge.h>
#include <message_filters/subscriber.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/message_filter.h>
#include <tf2_ros/transform_listener.h>

#include <topspin/BallSpin.h>
#include <topspin/BallState.h>
#include <topspin/BrandObservation.h>

#include "topspin/io/stamp_gate.h"
#include "topspin/ros/converters.h"
#include "topspin/ros/spin_estimation_params.h"
#include "topspin/physics/setup.h"
#include "topspin/vision/brand_pipeline.h"
#include "topspin/vision/brand_spin.h"

namespace topspin {
namespace nodelets {

class SpinEstimation : public nodelet::Nodelet {
 private:
  struct CameraState {
    std::string name;
    ros::Subscriber info_sub;
    /// The images through a tf2 MessageFilter: each is delivered once the transform from its
    /// camera to `frame` at its stamp is in the buffer (a moving head's tf may come after the
    /// image), or dropped (never transformable, or the oldest of more than tf_queue waiting).
    std::unique_ptr<message_filters::Subscriber<sensor_msgs::Image>> image_sub;
    std::unique_ptr<tf2_ros::MessageFilter<sensor_msgs::Image>> image_tf;
    bool have_info = false;
    vision::LongLensIntrinsics K;
    std::unique_ptr<vision::BrandPipeline> brand;  ///< the brand steps (vision/brand_pipeline.h)
  };
  void onInit() override;
  bool readParameters(std::string* error);
  void onInfo(size_t cam, const sensor_msgs::CameraInfo::ConstPtr& msg);
  /// An image whose camera transform is in the buffer (from the tf filter).
  void onImage(size_t cam, const sensor_msgs::Image::ConstPtr& msg);
  /// An image the tf filter dropped: seen for the frame, no brand read from it.
  void onImageWithoutTf(size_t cam, const sensor_msgs::Image::ConstPtr& msg,
                        tf2_ros::FilterFailureReason reason);
  /// Both: the stamp gate, the frame collection, the brand when T_table_cam is given.
  void handleImage(size_t cam, const sensor_msgs::Image::ConstPtr& msg,
                   const Eigen::Isometry3d* T_table_cam);
  void onState(const topspin::BallState::ConstPtr& msg);
  void onPrior(const topspin::BallSpin::ConstPtr& msg);
  void flushFrame();

  bridge::SpinEstimationParams params_;
  vision::BrandPipelineConfig pipe_cfg_;
  vision::BrandSpinConfig spin_cfg_;
  // Before cams_: the cameras' tf filters refer to the buffer and are destroyed first.
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::vector<CameraState> cams_;
  std::unique_ptr<vision::BrandSpinEstimator> estimator_;
  ros::Subscriber state_sub_, prior_sub_;
  ros::Publisher brand_pub_, spin_pub_;
  // The latest ball state and trajectory spin.
  bool have_state_ = false;
  physics::BallState state_;
  bridge::StateInfo state_info_;
  bool have_prior_ = false;
  bridge::Spin prior_;
  // The frame being collected across cameras.
  double frame_t_ = -1.0;
  std::vector<vision::BrandSample> frame_samples_;
  std::vector<bool> frame_seen_;
  /// Per camera: the stamp of its latest image [s] (NaN: none yet). Cameras whose latest
  /// images shared a stamp are triggered together and are awaited for one instant; a camera on
  /// another trigger phase (staggered heads) is its own instant.
  std::vector<double> last_stamp_;
  /// Per camera: its image stream's stamp gate against ros::Time::now() (one gate per camera:
  /// simultaneously triggered cameras share stamps, which is in order for each of them).
  std::vector<io::StampGate> gates_;
  int trajectory_id_ = -1, bounces_ = -1;
  /// Playing surface height in `frame` [m] (from ~setup) and whether the brand track was
  /// restarted for a bounce the state has not reported yet.
  double surface_z_ = 0.0;
  bool restarted_ahead_ = false;
  double restarted_at_ = 0.0;  ///< image time of that restart [s]
  void restartIfBounced(double t);
};

bool SpinEstimation::readParameters(std::string* error) {
  bridge::ParamSet set;
  bridge::declare(&params_, &set);
  *error = set.read(getPrivateNodeHandle());
  if (error->empty()) *error = bridge::checkStampGate(params_.stamps);
  if (!error->empty()) return false;
  std::stringstream ss(params_.cameras);
  std::string name;
  while (std::getline(ss, name, ','))
    if (!name.empty()) cams_.emplace_back(), cams_.back().name = name;
  if (cams_.empty()) {
    *error = "parameter ~cameras: no camera named";
    return false;
  }
  pipe_cfg_ = params_.pipeline;
  spin_cfg_ = bridge::brandSpinConfig(params_);
  try {
    surface_z_ = physics::loadSetup(params_.setup).surface_offset;
  } catch (const std::exception& e) {
    *error = std::string("parameter ~setup: ") + e.what();
    return false;
  }
  *error = pipe_cfg_.validate();
  if (error->empty()) *error = spin_cfg_.validate();
  return error->empty();
}

void SpinEstimation::onInit() {
  std::string error;
  if (!readParameters(&error)) {
    NODELET_FATAL("SpinEstimation: %s", error.c_str());
    throw std::runtime_error(error);
  }
  ros::NodeHandle& nh = getNodeHandle();
  tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_);
  estimator_ = std::make_unique<vision::BrandSpinEstimator>(spin_cfg_);
  brand_pub_ = nh.advertise<topspin::BrandObservation>("brand", 50);
  spin_pub_ = nh.advertise<topspin::BallSpin>("spin", 20);
  frame_seen_.assign(cams_.size(), false);
  last_stamp_.assign(cams_.size(), std::nan(""));
  gates_.assign(cams_.size(), io::StampGate(params_.stamps));
  for (size_t i = 0; i < cams_.size(); ++i) {
    cams_[i].brand = std::make_unique<vision::BrandPipeline>(pipe_cfg_);
    cams_[i].info_sub = nh.subscribe<sensor_msgs::CameraInfo>(
        cams_[i].name + "/camera_info", 2,
        [this, i](const sensor_msgs::CameraInfo::ConstPtr& m) { onInfo(i, m); });
    cams_[i].image_sub = std::make_unique<message_filters::Subscriber<sensor_msgs::Image>>(
        nh, cams_[i].name + "/image_raw", 5);
    // Callbacks through this nodelet's queue (nh), as the other subscriptions.
    cams_[i].image_tf = std::make_unique<tf2_ros::MessageFilter<sensor_msgs::Image>>(
        *cams_[i].image_sub, *tf_buffer_, params_.frame, params_.tf_queue, nh);
    cams_[i].image_tf->registerCallback(
        [this, i](const sensor_msgs::Image::ConstPtr& m) { onImage(i, m); });
    cams_[i].image_tf->registerFailureCallback(
        [this, i](const sensor_msgs::Image::ConstPtr& m, tf2_ros::FilterFailureReason r) {
          onImageWithoutTf(i, m, r);
        });
  }
  state_sub_ = nh.subscribe("state", 50, &SpinEstimation::onState, this);
  prior_sub_ = nh.subscribe("spin_prior", 20, &SpinEstimation::onPrior, this);
  NODELET_INFO("SpinEstimation: brand mode on %zu pan-tilt cameras", cams_.size());
}

void SpinEstimation::onInfo(size_t cam, const sensor_msgs::CameraInfo::ConstPtr& msg) {
  vision::LongLensIntrinsics K;
  K.fx = msg->K[0];
  K.fy = msg->K[4];
  K.cx = msg->K[2];
  K.cy = msg->K[5];
  K.width = static_cast<int>(msg->width);
  K.height = static_cast<int>(msg->height);
  const std::string err = K.validate();
  if (!err.empty()) {
    NODELET_WARN_THROTTLE(2.0, "SpinEstimation: %s/camera_info dropped: %s",
                          cams_[cam].name.c_str(), err.c_str());
    return;
  }
  cams_[cam].K = K;
  cams_[cam].have_info = true;
}

void SpinEstimation::onState(const topspin::BallState::ConstPtr& msg) {
  physics::BallState s;
  estimation::StateCovariance cov;
  bridge::StateInfo info;
  const std::string err = bridge::fromMsg(*msg, &s, &cov, &info);
  if (!err.empty()) {
    NODELET_WARN_THROTTLE(2.0, "SpinEstimation: state dropped: %s", err.c_str());
    return;
  }
  // Restart after a bounce or on a new flight: the spin changes (001 section VI); not again for
  // a bounce already seen coming (restartIfBounced).
  if (info.trajectory_id != trajectory_id_ || info.bounces != bounces_) {
    const bool seen = restarted_ahead_ && info.trajectory_id == trajectory_id_ && info.bounces == bounces_ + 1;
    if (!seen) {
      estimator_->restart();
      for (auto& c : cams_) c.brand->reset();
    }
    restarted_ahead_ = false;
    trajectory_id_ = info.trajectory_id;
    bounces_ = info.bounces;
  } else if (restarted_ahead_ && s.t > restarted_at_ + 0.1) {
    restarted_ahead_ = false;  // no bounce reported within 0.1 s (off the table): forget it
  }
  state_ = s;
  state_info_ = info;
  have_state_ = true;
  if (params_.prior_from_state && info.spin_valid) {
    // The trajectory filter's spin and its covariance block (spin as state).
    prior_ = bridge::Spin();
    prior_.t = s.t;
    prior_.w = s.w;
    prior_.cov = cov.block<3, 3>(estimation::kWx, estimation::kWx);
    prior_.trajectory_id = info.trajectory_id;
    have_prior_ = true;
  }
}

void SpinEstimation::restartIfBounced(double t) {
  // The state may lag the images by a frame: a ball falling through the surface between the
  // state and this image has bounced, and the track of the old spin must not be extended
  // (its estimate would be published as the spin after the bounce).
  if (restarted_ahead_ || !have_state_) return;
  const double dt = t - state_.t;
  if (!(dt > 0.0) || dt > params_.state_timeout || !(state_.v.z() < 0.0)) return;
  const double contact = surface_z_ + params_.pipeline.ball_radius;
  constexpr double kGravity = 9.81;  // [m/s^2]; over a frame, drag and lift are negligible here
  const double z = state_.p.z() + state_.v.z() * dt - 0.5 * kGravity * dt * dt;
  if (state_.p.z() >= contact && z < contact) {
    estimator_->restart();
    restarted_ahead_ = true;
    restarted_at_ = t;
  }
}

void SpinEstimation::onPrior(const topspin::BallSpin::ConstPtr& msg) {
  bridge::Spin s;
  const std::string err = bridge::fromMsg(*msg, &s);
  if (!err.empty() || msg->method == topspin::BallSpin::METHOD_BRAND) {
    if (!err.empty()) NODELET_WARN_THROTTLE(2.0, "SpinEstimation: spin_prior dropped: %s", err.c_str());
    return;  // our own output is no prior
  }
  prior_ = s;
  have_prior_ = true;
}

void SpinEstimation::onImage(size_t cam, const sensor_msgs::Image::ConstPtr& msg) {
  Eigen::Isometry3d T_table_cam;
  try {
    T_table_cam = tf2::transformToEigen(
        tf_buffer_->lookupTransform(params_.frame, msg->header.frame_id, msg->header.stamp));
  } catch (const std::exception& e) {  // not after the filter, unless the buffer was cleared
    NODELET_WARN_THROTTLE(2.0, "SpinEstimation: no tf %s -> %s: %s", params_.frame.c_str(),
                          msg->header.frame_id.c_str(), e.what());
    handleImage(cam, msg, nullptr);
    return;
  }
  handleImage(cam, msg, &T_table_cam);
}

void SpinEstimation::onImageWithoutTf(size_t cam, const sensor_msgs::Image::ConstPtr& msg,
                                      tf2_ros::FilterFailureReason reason) {
  const char* why = reason == tf2_ros::filter_failure_reasons::EmptyFrameID
                        ? "the image has no frame_id"
                    : reason == tf2_ros::filter_failure_reasons::OutTheBack
                        ? "its stamp is older than the tf buffer"
                        : "not there while tf_queue newer images waited";
  NODELET_WARN_THROTTLE(2.0, "SpinEstimation: no tf %s -> %s at the %s image's stamp (%s)",
                        params_.frame.c_str(), msg->header.frame_id.c_str(),
                        cams_[cam].name.c_str(), why);
  handleImage(cam, msg, nullptr);
}

void SpinEstimation::handleImage(size_t cam, const sensor_msgs::Image::ConstPtr& msg,
                                 const Eigen::Isometry3d* T_table_cam) {
  CameraState& c = cams_[cam];
  const double t = bridge::toSec(msg->header.stamp);
  if (!c.have_info) {
    NODELET_WARN_THROTTLE(2.0, "SpinEstimation: no camera_info yet for %s", c.name.c_str());
    return;
  }
  const double now = ros::Time::now().toSec();
  const io::StampGate::Result g = gates_[cam].check(t, now);
  if (!g.accepted()) {
    NODELET_WARN_THROTTLE(2.0, "SpinEstimation: %s image dropped: header.%s", c.name.c_str(),
                          gates_[cam].describe(g, t, now).c_str());
    return;
  }
  if (g.lagging)
    NODELET_WARN_THROTTLE(2.0, "SpinEstimation: %s image %s", c.name.c_str(),
                          gates_[cam].describe(g, t, now).c_str());
  if (g.reset && frame_t_ >= 0 && t < frame_t_ - params_.frame_tolerance) {
    // This camera's stamps went back (a replay, a new clock): the frame being collected and
    // the brand history belong to the old stream.
    NODELET_INFO("SpinEstimation: %s stamps went back from %.6f to %.6f: restarting", c.name.c_str(),
                 frame_t_, t);
    frame_samples_.clear();
    frame_seen_.assign(cams_.size(), false);
    frame_t_ = -1.0;
    last_stamp_.assign(cams_.size(), std::nan(""));
    estimator_ = std::make_unique<vision::BrandSpinEstimator>(spin_cfg_);
  }
  if (frame_t_ >= 0 && t < frame_t_ - params_.frame_tolerance) {
    NODELET_WARN_THROTTLE(2.0, "SpinEstimation: %s image stamp out of order, dropped", c.name.c_str());
    return;
  }
  if (frame_t_ >= 0 && t > frame_t_ + params_.frame_tolerance) flushFrame();
  if (frame_t_ < 0) frame_t_ = t;
  frame_seen_[cam] = true;
  const double prev_stamp = last_stamp_[cam];
  last_stamp_[cam] = t;
  cv_bridge::CvImageConstPtr img;
  try {
    img = cv_bridge::toCvShare(msg, "mono8");
  } catch (const std::exception& e) {
    NODELET_WARN_THROTTLE(2.0, "SpinEstimation: %s image dropped: %s", c.name.c_str(), e.what());
    return;
  }
  if (!have_state_ || std::abs(t - state_.t) > params_.state_timeout) {
    NODELET_WARN_THROTTLE(2.0, "SpinEstimation: no recent ball state for the %s image", c.name.c_str());
  } else {
    if (!T_table_cam) img.reset();  // seen for the frame, no brand without the camera's pose
    if (img) {
      restartIfBounced(t);
      // The ball where the state says (001: the position vision system), refined in the image;
      // the brand and its direction in the ball frame (vision::BrandPipeline).
      const Eigen::Vector3d p = state_.p + state_.v * (t - state_.t);
      const vision::BrandPipelineResult r = c.brand->process(img->image, c.K, *T_table_cam, p);
      if (r.read) {
        frame_samples_.push_back(r.sample);
        bridge::BrandReading o;
        o.t = t;
        o.camera_frame = msg->header.frame_id;
        o.direction = r.sample.dir;
        o.direction_frame = params_.frame;
        o.pixel_u = r.detection.u;
        o.pixel_v = r.detection.v;
        o.ball_u = r.ball.u;
        o.ball_v = r.ball.v;
        o.ball_radius_px = r.ball.radius;
        o.confidence = r.sample.confidence;
        topspin::BrandObservation om = bridge::toMsg(o);
        om.header = msg->header;  // the image's exact stamp and seq
        brand_pub_.publish(om);
      }
    }
  }
  // The instant is complete when every camera triggered with this one has been seen: those
  // whose latest image shared this camera's previous stamp (all of them before any history).
  bool complete = true;
  for (size_t o = 0; o < cams_.size(); ++o)
    if (!frame_seen_[o] && (std::isnan(prev_stamp) ||
                            std::abs(last_stamp_[o] - prev_stamp) <= params_.frame_tolerance))
      complete = false;
  if (complete) flushFrame();
}

void SpinEstimation::flushFrame() {
  if (frame_t_ < 0) return;
  const double t = frame_t_;
  estimator_->addFrame(t, frame_samples_);
  frame_samples_.clear();
  frame_seen_.assign(cams_.size(), false);
  frame_t_ = -1.0;
  const bool prior_ok = have_prior_ && std::abs(t - prior_.t) < params_.prior_timeout &&
                        prior_.trajectory_id == trajectory_id_;
  const std::optional<Eigen::Vector3d> prior =
      prior_ok ? std::optional<Eigen::Vector3d>(prior_.w) : std::nullopt;
  const vision::BrandSpinEstimate est = estimator_->estimate(
      prior, prior_ok ? std::optional<Eigen::Matrix3d>(prior_.cov) : std::nullopt);
  // A trajectory fallback: the trajectory filter's posterior under the spins' population prior
  // instead of its own weak one, widened by a brand candidate it contradicts (fallbackSpin).
  std::optional<Eigen::Vector3d> fallback_w;
  Eigen::Matrix3d fallback_cov = Eigen::Matrix3d::Identity();
  if (prior_ok) std::tie(fallback_w, fallback_cov) = estimator_->fallbackSpin(est, prior_.w, prior_.cov);
  const vision::SpinChoice choice = vision::chooseSpin(est, fallback_w, fallback_cov);
  if (choice.method == vision::SpinMethod::kNone) {
    NODELET_DEBUG("SpinEstimation: no spin at %.4f (%s)", t, choice.note.c_str());
    return;
  }
  bridge::Spin s;
  s.t = t;
  s.w = choice.w;
  s.cov = choice.cov;
  s.method = choice.method == vision::SpinMethod::kBrand ? topspin::BallSpin::METHOD_BRAND
                                                         : topspin::BallSpin::METHOD_TRAJECTORY;
  s.confidence = choice.method == vision::SpinMethod::kBrand ? est.confidence : prior_.confidence;
  s.trajectory_id = trajectory_id_;
  if (choice.method != vision::SpinMethod::kBrand)
    NODELET_DEBUG("SpinEstimation: trajectory spin (%s)", choice.note.c_str());
  spin_pub_.publish(bridge::toMsg(s, params_.frame));
}

}  // namespace nodelets
}  // namespace topspin

PLUGINLIB_EXPORT_CLASS(topspin::nodelets::SpinEstimation, nodelet::Nodelet)

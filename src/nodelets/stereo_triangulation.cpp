/// @file topspin/StereoTriangulation: the position vision of 001 section II. Synchronises the
/// images of the two position cameras (message_filters, exact or approximate by parameter,
/// through image_transport), takes the intrinsics from CameraInfo and the poses from tf2, runs
/// the core vision::StereoPipeline (detection with ROI, undistortion, DLT + Ceres
/// triangulation, covariance, gating) and publishes BallObservation in `table`. Problems
/// (bad image, no CameraInfo, no tf, out of sync, a silent camera, two balls) are throttled
/// warnings naming them; nothing wrong is published. Diagnostics: rate, detection ratio,
/// latency. While someone subscribes to `frame_timing`, each frame's wall times (callback
/// entry, detected, triangulated, observation published) are published there (FrameTiming).
#include <cv_bridge/cv_bridge.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <image_transport/image_transport.h>
#include <image_transport/subscriber_filter.h>
#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/sync_policies/exact_time.h>
#include <message_filters/synchronizer.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <topspin/BallObservation.h>
#include <topspin/FrameTiming.h>

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <pluginlib/class_list_macros.hpp>

#include "topspin/io/stamp_gate.h"
#include "topspin/ros/converters.h"
#include "topspin/ros/stereo_params.h"
#include "topspin/vision/stereo_pipeline.h"

namespace topspin {
namespace nodelets {

class StereoTriangulation : public nodelet::Nodelet {
 private:
  using Image = sensor_msgs::Image;
  using Exact = message_filters::sync_policies::ExactTime<Image, Image>;
  using Approx = message_filters::sync_policies::ApproximateTime<Image, Image>;

  void onInit() override;
  bool readParameters(std::string* error);
  void onImages(const Image::ConstPtr& a, const Image::ConstPtr& b);
  void onInfo(std::size_t i, const sensor_msgs::CameraInfo::ConstPtr& m);
  void onArrival(std::size_t i, const Image::ConstPtr& m);
  void onTimer(const ros::TimerEvent&);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& st);
  /// A throttled warning (2 s per kind of problem, so one problem cannot hide another).
  void problem(const std::string& kind, const std::string& what);

  bridge::StereoParams params_;
  vision::Rig rig_;
  std::unique_ptr<vision::StereoPipeline> pipeline_;
  std::unique_ptr<image_transport::ImageTransport> it_;
  image_transport::SubscriberFilter image_sub_[2];
  std::mutex gate_mutex_;  ///< guards gate_ and the stamp counters below
  io::StampGate gate_[2];  ///< per camera, against ros::Time::now()
  long stamp_future_ = 0, stamp_order_ = 0, stamp_resets_ = 0, lagging_ = 0;
  double max_lag_ = 0.0;   ///< largest image lag since the last diagnostics [s]
  bool gateImage(std::size_t i, const Image::ConstPtr& m);
  ros::Subscriber info_sub_[2];
  std::unique_ptr<message_filters::Synchronizer<Exact>> exact_;
  std::unique_ptr<message_filters::Synchronizer<Approx>> approx_;
  tf2_ros::Buffer tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher pub_, timing_pub_;
  ros::Timer timer_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;

  std::mutex mutex_;
  bool have_info_[2] = {false, false};
  std::string info_error_[2];
  ros::WallTime last_arrival_[2], last_set_;
  ros::Time last_stamp_[2];
  long sets_ = 0, observations_ = 0, window_sets_ = 0, window_obs_ = 0;
  ros::WallTime window_start_;
  std::vector<double> latencies_;  ///< of the observations since the last diagnostics [s]
  std::string last_problem_;
  std::map<std::string, ros::WallTime> last_warned_;
};

bool StereoTriangulation::readParameters(std::string* error) {
  bridge::ParamSet set;
  bridge::declare(&params_, &set);
  *error = set.read(getPrivateNodeHandle());
  if (!error->empty()) return false;
  *error = bridge::checkStampGate(params_.stamps);
  if (!error->empty()) return false;
  gate_[0].setConfig(params_.stamps);
  gate_[1].setConfig(params_.stamps);
  if (params_.cameras_file.empty()) {
    *error = "parameter ~cameras_file: required (config/cameras.yaml)";
    return false;
  }
  try {
    rig_ = vision::loadRig(params_.cameras_file);
  } catch (const std::exception& e) {
    *error = std::string("parameter ~cameras_file: ") + e.what();
    return false;
  }
  if (rig_.cameras.size() != 2) {
    *error = "parameter ~cameras_file: this nodelet synchronises exactly 2 position cameras, "
             "the file has " + std::to_string(rig_.cameras.size());
    return false;
  }
  vision::PipelineParams p = params_.pipeline;
  p.defer_background = true;  // updated after the observation is published (onImages)
  const std::string e = vision::validate(p);
  if (!e.empty()) {
    *error = "parameters: " + e;
    return false;
  }
  pipeline_ = std::make_unique<vision::StereoPipeline>(rig_.cameras, p);
  return true;
}

void StereoTriangulation::onInit() {
  std::string error;
  if (!readParameters(&error)) {
    NODELET_FATAL("StereoTriangulation: %s", error.c_str());
    throw std::runtime_error(error);
  }
  ros::NodeHandle& nh = getNodeHandle();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_, nh);
  pub_ = nh.advertise<topspin::BallObservation>("observation", 50);
  timing_pub_ = nh.advertise<topspin::FrameTiming>("frame_timing", 200);
  it_ = std::make_unique<image_transport::ImageTransport>(nh);
  const auto q = static_cast<uint32_t>(params_.queue_size);
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string name = rig_.cameras[i].name();
    image_sub_[i].subscribe(*it_, name + "/image_raw", q);
    image_sub_[i].registerCallback(
        boost::function<void(const Image::ConstPtr&)>([this, i](const Image::ConstPtr& m) {
          onArrival(i, m);
        }));
    info_sub_[i] = nh.subscribe<sensor_msgs::CameraInfo>(
        name + "/camera_info", 5,
        boost::function<void(const sensor_msgs::CameraInfo::ConstPtr&)>(
            [this, i](const sensor_msgs::CameraInfo::ConstPtr& m) { onInfo(i, m); }));
  }
  if (params_.approximate_sync) {
    approx_ = std::make_unique<message_filters::Synchronizer<Approx>>(Approx(q), image_sub_[0],
                                                                      image_sub_[1]);
    approx_->setMaxIntervalDuration(ros::Duration(params_.max_interval));
    approx_->registerCallback(&StereoTriangulation::onImages, this);
  } else {
    exact_ = std::make_unique<message_filters::Synchronizer<Exact>>(Exact(q), image_sub_[0],
                                                                    image_sub_[1]);
    exact_->registerCallback(&StereoTriangulation::onImages, this);
  }
  updater_ = std::make_unique<diagnostic_updater::Updater>(nh, getPrivateNodeHandle());
  updater_->setHardwareID("position cameras " + rig_.cameras[0].name() + ", " +
                          rig_.cameras[1].name());
  updater_->add("stereo triangulation", this, &StereoTriangulation::diagnose);
  window_start_ = last_set_ = ros::WallTime::now();
  timer_ = nh.createTimer(ros::Duration(0.1), &StereoTriangulation::onTimer, this);
  NODELET_INFO("StereoTriangulation: %s + %s, %s sync, observations in '%s'",
               rig_.cameras[0].name().c_str(), rig_.cameras[1].name().c_str(),
               params_.approximate_sync ? "approximate" : "exact", params_.frame.c_str());
}

void StereoTriangulation::problem(const std::string& kind, const std::string& what) {
  last_problem_ = what;
  const ros::WallTime now = ros::WallTime::now();
  auto it = last_warned_.find(kind);
  if (it != last_warned_.end() && (now - it->second).toSec() < 2.0) return;
  last_warned_[kind] = now;
  NODELET_WARN("StereoTriangulation: %s", what.c_str());
}

void StereoTriangulation::onInfo(std::size_t i, const sensor_msgs::CameraInfo::ConstPtr& m) {
  vision::CameraInfo info;
  const std::string err = bridge::fromMsg(*m, &info);
  std::lock_guard<std::mutex> lock(mutex_);
  info_error_[i] = err;
  if (!err.empty()) {
    have_info_[i] = false;
    problem("camera_info", "dropping " + rig_.cameras[i].name() + "/camera_info: " + err);
    return;
  }
  const vision::Camera& old = pipeline_->cameras()[i];
  const bool changed = !have_info_[i] || info.width != old.width() ||
                       info.height != old.height() || !info.K.isApprox(old.info().K) ||
                       info.D != old.info().D;
  if (changed)
    pipeline_->setCamera(i, vision::Camera(old.name(), old.frameId(), info, old.poseInTable()));
  have_info_[i] = true;
}

void StereoTriangulation::onArrival(std::size_t i, const Image::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  last_arrival_[i] = ros::WallTime::now();
  last_stamp_[i] = m->header.stamp;
}

bool StereoTriangulation::gateImage(std::size_t i, const Image::ConstPtr& m) {
  const double t = m->header.stamp.toSec();
  const double now = ros::Time::now().toSec();
  // Its own lock: the gate must not wait for a frame being processed under mutex_.
  std::lock_guard<std::mutex> lock(gate_mutex_);
  const io::StampGate::Result g = gate_[i].check(t, now);
  const std::string& name = rig_.cameras[i].name();
  if (!g.accepted()) {
    if (g.verdict == io::StampGate::Verdict::kFuture) ++stamp_future_;
    if (g.verdict == io::StampGate::Verdict::kNotAfter) ++stamp_order_;
    NODELET_WARN_THROTTLE(2.0, "StereoTriangulation: dropping %s/image_raw: header.%s",
                          name.c_str(), gate_[i].describe(g, t, now).c_str());
    return false;
  }
  if (g.reset) ++stamp_resets_;
  if (g.lagging) {
    ++lagging_;
    NODELET_WARN_THROTTLE(2.0, "StereoTriangulation: %s/image_raw %s", name.c_str(),
                          gate_[i].describe(g, t, now).c_str());
  }
  max_lag_ = std::max(max_lag_, g.lag);
  return true;
}

void StereoTriangulation::onImages(const Image::ConstPtr& a, const Image::ConstPtr& b) {
  const ros::WallTime entry = ros::WallTime::now();
  std::lock_guard<std::mutex> lock(mutex_);
  last_set_ = ros::WallTime::now();
  ++sets_;
  ++window_sets_;
  const Image::ConstPtr msgs[2] = {a, b};
  // Each camera's stamp gate (issue 20): a future-stamped set is never processed, so it
  // cannot become the pipeline's (and the ROI's) "last" frame.
  for (std::size_t i = 0; i < 2; ++i)
    if (!gateImage(i, msgs[i])) return;
  std::vector<cv::Mat> images(2);
  std::vector<std::string> encodings(2);
  for (std::size_t i = 0; i < 2; ++i) {
    const vision::Camera& cam = pipeline_->cameras()[i];
    if (!have_info_[i]) {
      problem("camera_info", "no valid CameraInfo on " + cam.name() + "/camera_info yet" +
              (info_error_[i].empty() ? "" : " (" + info_error_[i] + ")"));
      return;
    }
    // Pose of the optical frame in the output frame from tf2 (static calibration or the rig).
    const std::string frame = msgs[i]->header.frame_id.empty() ? cam.frameId()
                                                               : msgs[i]->header.frame_id;
    try {
      const geometry_msgs::TransformStamped T =
          tf_buffer_.lookupTransform(params_.frame, frame, ros::Time(0));
      pipeline_->setCameraPose(i, tf2::transformToEigen(T));
    } catch (const tf2::TransformException& e) {
      problem("tf", "no tf " + params_.frame + " -> " + frame + ": " + e.what());
      return;
    }
    encodings[i] = msgs[i]->encoding;
    if (msgs[i]->encoding == "bgr8" || msgs[i]->encoding == "rgb8") {
      try {
        images[i] = cv_bridge::toCvShare(msgs[i], msgs[i]->encoding)->image;
      } catch (const cv_bridge::Exception& e) {
        problem("image", "dropping " + cam.name() + "/image_raw: " + e.what());
        return;
      }
    }
  }
  const double stamp = a->header.stamp.toSec();  // exposure time (the camera's stamp)
  const ros::WallTime before = ros::WallTime::now();
  const vision::FrameResult r = pipeline_->process(stamp, images, encodings);
  // The background update runs when this callback returns: after the observation is out.
  struct Deferred {
    vision::StereoPipeline* pipeline;
    ~Deferred() { pipeline->updateBackgrounds(); }
  } deferred{pipeline_.get()};
  // Profiling (only while subscribed): entry, detected, triangulated, observation published.
  topspin::FrameTimingPtr timing;
  if (timing_pub_.getNumSubscribers() > 0) {
    timing.reset(new topspin::FrameTiming);
    timing->header.stamp = a->header.stamp;
    timing->full_frame_searches = r.full_frame_searches;
    timing->stages = {"stereo_entry", "detected"};
    timing->wall_times = {entry.toSec(), before.toSec() + r.detect_s};
  }
  if (r.status != vision::FrameStatus::kObservation) {
    if (r.status != vision::FrameStatus::kNoBall && r.status != vision::FrameStatus::kLearning) {
      // Throttled per kind of problem: the message up to its first number.
      const std::string what = std::string(vision::toString(r.status)) + ": " + r.message;
      problem(what.substr(0, what.find_first_of("0123456789")), what);
    }
    if (timing) timing_pub_.publish(timing);
    return;
  }
  bridge::Observation o;
  o.t = stamp;
  o.p = r.observation.position;
  o.R = r.observation.covariance;
  o.frame = params_.frame;
  // A shared pointer: the nodelets of the manager get it without serialisation.
  topspin::BallObservationPtr msg(new topspin::BallObservation(bridge::toMsg(o, "stereo")));
  for (int i : r.observation.cameras) {
    msg->pixel_u.push_back(r.observation.pixels[i].x());
    msg->pixel_v.push_back(r.observation.pixels[i].y());
    msg->camera_frames.push_back(pipeline_->cameras()[i].frameId());
  }
  pub_.publish(msg);
  if (timing) {
    timing->stages.push_back("triangulated");
    timing->wall_times.push_back(before.toSec() + r.detect_s + r.triangulate_s);
    timing->stages.push_back("observation_published");
    timing->wall_times.push_back(ros::WallTime::now().toSec());
    timing_pub_.publish(timing);
  }
  ++observations_;
  ++window_obs_;
  latencies_.push_back((ros::Time::now() - a->header.stamp).toSec());
}

void StereoTriangulation::onTimer(const ros::TimerEvent&) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const ros::WallTime now = ros::WallTime::now();
    const double timeout = params_.camera_timeout;
    const bool seen[2] = {!last_arrival_[0].isZero(), !last_arrival_[1].isZero()};
    const double age[2] = {seen[0] ? (now - last_arrival_[0]).toSec() : 1e9,
                           seen[1] ? (now - last_arrival_[1]).toSec() : 1e9};
    for (std::size_t i = 0; i < 2; ++i)
      if (age[1 - i] < timeout && age[i] > timeout)
        problem("silent", "camera " + rig_.cameras[i].name() + " has sent no image for " +
                (seen[i] ? std::to_string(age[i]) + " s" : "ever") + " (" +
                rig_.cameras[i].name() + "/image_raw)");
    if (age[0] < timeout && age[1] < timeout && (now - last_set_).toSec() > timeout)
      problem("sync", "stereo out of sync: both cameras send images but no synchronised pair for " +
              std::to_string((now - last_set_).toSec()) + " s (last stamps " +
              std::to_string(last_stamp_[0].toSec()) + " and " +
              std::to_string(last_stamp_[1].toSec()) + "; " +
              (params_.approximate_sync ? "raise ~max_interval" : "exact sync needs equal stamps; "
                                                                  "see ~approximate_sync") + ")");
  }
  updater_->update();
}

void StereoTriangulation::diagnose(diagnostic_updater::DiagnosticStatusWrapper& st) {
  std::lock_guard<std::mutex> lock(mutex_);
  const double dt = std::max(1e-6, (ros::WallTime::now() - window_start_).toSec());
  std::sort(latencies_.begin(), latencies_.end());
  const double p50 = latencies_.empty() ? 0.0 : latencies_[latencies_.size() / 2];
  const double ratio = window_sets_ ? static_cast<double>(window_obs_) / window_sets_ : 0.0;
  if (window_sets_ == 0)
    st.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no synchronised images");
  else if (!last_problem_.empty())
    st.summary(diagnostic_msgs::DiagnosticStatus::WARN, last_problem_);
  else
    st.summary(diagnostic_msgs::DiagnosticStatus::OK, "triangulating");
  st.add("image set rate [Hz]", window_sets_ / dt);
  st.add("observation rate [Hz]", window_obs_ / dt);
  st.add("detection ratio [-]", ratio);
  st.add("latency p50 [s]", p50);
  st.add("image sets", sets_);
  st.add("observations", observations_);
  std::lock_guard<std::mutex> gate_lock(gate_mutex_);
  st.add("images ahead of the clock, dropped (total)", stamp_future_);
  st.add("images out of order, dropped (total)", stamp_order_);
  st.add("stamp order restarts (total)", stamp_resets_);
  st.add("lagging images (total)", lagging_);
  st.add("max image lag [s]", max_lag_);
  max_lag_ = 0.0;
  window_sets_ = window_obs_ = 0;
  window_start_ = ros::WallTime::now();
  latencies_.clear();
  last_problem_.clear();
}

}  // namespace nodelets
}  // namespace topspin

PLUGINLIB_EXPORT_CLASS(topspin::nodelets::StereoTriangulation, nodelet::Nodelet)

// Test node of test/rostest/stereo_triangulation.test: publishes rendered stereo images of a
// known flight (core sim::SceneRenderer, the default rig) with CameraInfo and tf, and checks
// the observations and the warnings of topspin/StereoTriangulation.
#include <cv_bridge/cv_bridge.h>
#include <gtest/gtest.h>
#include <image_transport/image_transport.h>
#include <opencv2/imgproc.hpp>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <topspin/BallObservation.h>

#include <map>
#include <memory>
#include <mutex>

#include "topspin/ros/camera_frames.h"
#include "topspin/ros/stereo_params.h"
#include "topspin/sim/render.h"

namespace {

using namespace topspin;

struct Harness {
  std::unique_ptr<sim::SceneRenderer> renderer;
  std::vector<sim::RenderedFrame> flight;
  std::vector<std::vector<cv::Mat>> two_balls;
  std::unique_ptr<image_transport::ImageTransport> it;
  image_transport::Publisher image_pub[2];
  ros::Publisher info_pub[2];
  ros::Subscriber obs_sub, log_sub, diag_sub;
  std::map<std::string, std::string> diagnostics;  ///< latest key/values of our status
  tf2_ros::StaticTransformBroadcaster tf;
  std::mutex mutex;
  std::vector<topspin::BallObservation> observations;
  std::vector<std::string> warnings;
  std::map<std::int64_t, Eigen::Vector3d> truth;  ///< by stamp [ns]
  double base = 0.0;
  long k = 0;
  std::string cameras_file;
  bool approximate = false;  ///< the nodelet runs with ~approximate_sync

  void onObs(const topspin::BallObservation::ConstPtr& m) {
    std::lock_guard<std::mutex> l(mutex);
    observations.push_back(*m);
  }
  void onLog(const rosgraph_msgs::Log::ConstPtr& m) {
    if (m->level < rosgraph_msgs::Log::WARN) return;
    std::lock_guard<std::mutex> l(mutex);
    warnings.push_back(m->msg);
  }
  void onDiag(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
    std::lock_guard<std::mutex> l(mutex);
    for (const auto& st : m->status)
      if (st.name.find("stereo triangulation") != std::string::npos)
        for (const auto& kv : st.values) diagnostics[kv.key] = kv.value;
  }
  /// Publishes one set; `mutate` may break it. Returns the stamp.
  ros::Time publish(const std::vector<cv::Mat>& images, const Eigen::Vector3d& p,
                    bool send_info = true, double right_offset = 0.0,
                    const std::vector<std::string>& enc = {"bgr8", "bgr8"}) {
    const ros::Time stamp(base + (k++) / 150.0);
    {
      std::lock_guard<std::mutex> l(mutex);
      truth[static_cast<std::int64_t>(stamp.toNSec())] = p;
    }
    for (int i = 0; i < 2; ++i) {
      const vision::Camera& cam = renderer->cameras()[i];
      std_msgs::Header h;
      h.stamp = i == 1 ? stamp + ros::Duration(right_offset) : stamp;
      h.frame_id = cam.frameId();
      if (send_info) {
        sensor_msgs::CameraInfo info = bridge::toMsg(cam.info(), cam.frameId());
        info.header = h;
        info_pub[i].publish(info);
      }
      image_pub[i].publish(cv_bridge::CvImage(h, enc[i], images[i]).toImageMsg());
    }
    ros::WallDuration(0.02).sleep();
    return stamp;
  }
  void clear() {
    ros::WallDuration(0.4).sleep();  // let the last observations arrive
    std::lock_guard<std::mutex> l(mutex);
    observations.clear();
    warnings.clear();
  }
  std::size_t count() {
    ros::WallDuration(0.4).sleep();
    std::lock_guard<std::mutex> l(mutex);
    return observations.size();
  }
  /// True when a warning containing `needle` arrived on /rosout (waits up to 3 s: the log
  /// travels through the rosout topic and may lag behind on a loaded machine).
  bool warned(const std::string& needle) {
    for (int tries = 0; tries < 30; ++tries) {
      {
        std::lock_guard<std::mutex> l(mutex);
        for (const auto& w : warnings)
          if (w.find(needle) != std::string::npos) return true;
      }
      ros::WallDuration(0.1).sleep();
    }
    return false;
  }
  /// Publishes the whole flight; returns the RMSE of the observations against the truth.
  double flyGood(std::size_t* n) {
    clear();
    for (const auto& f : flight) publish(f.images, f.truth);
    *n = count();
    std::lock_guard<std::mutex> l(mutex);
    double sq = 0.0;
    for (const auto& o : observations) {
      const auto it = truth.find(static_cast<std::int64_t>(o.header.stamp.toNSec()));
      EXPECT_NE(it, truth.end()) << "observation with a stamp that no image set had";
      if (it == truth.end()) continue;
      const Eigen::Vector3d p(o.position.x, o.position.y, o.position.z);
      sq += (p - it->second).squaredNorm();
      EXPECT_EQ(o.header.frame_id, "table");
      EXPECT_EQ(o.pixel_u.size(), 2u);
    }
    return observations.empty() ? 1.0 : std::sqrt(sq / observations.size());
  }
};

Harness* h = nullptr;

TEST(StereoTriangulation, NoCameraInfoAndNoTfGiveWarningsAndNoObservation) {
  h->clear();
  for (int r = 0; r < 15; ++r) h->publish(h->flight[r].images, h->flight[r].truth, false);
  EXPECT_EQ(h->count(), 0u);
  EXPECT_TRUE(h->warned("CameraInfo"));
  h->clear();
  for (int r = 0; r < 15; ++r) h->publish(h->flight[r].images, h->flight[r].truth, true);
  EXPECT_EQ(h->count(), 0u);
  EXPECT_TRUE(h->warned("no tf"));
}

TEST(StereoTriangulation, TriangulatesTheRenderedFlight) {
  std::vector<geometry_msgs::TransformStamped> frames;
  ASSERT_EQ(bridge::loadCameraFrames(h->cameras_file, &frames), "");
  h->tf.sendTransform(frames);
  ros::WallDuration(0.5).sleep();
  std::size_t n = 0;
  const double rmse = h->flyGood(&n);
  EXPECT_GE(n, h->flight.size() - 3);
  EXPECT_LT(rmse, 0.003);
  // Diagnostics report the rate, the detection ratio and the latency.
  double observations = 0.0;
  for (int tries = 0; tries < 40 && observations <= 0.0; ++tries) {
    ros::WallDuration(0.1).sleep();
    std::lock_guard<std::mutex> l(h->mutex);
    if (h->diagnostics.count("observations"))
      observations = std::stod(h->diagnostics["observations"]);
  }
  EXPECT_GT(observations, 0.0);
  std::lock_guard<std::mutex> l(h->mutex);
  for (const char* key : {"image set rate [Hz]", "detection ratio [-]", "latency p50 [s]"})
    EXPECT_TRUE(h->diagnostics.count(key)) << "diagnostics lack " << key;
}

TEST(StereoTriangulation, WrongEncodingAndSizeAreRefusedThenRecovers) {
  h->clear();
  for (std::size_t r = 0; r < 10; ++r) {
    cv::Mat gray;
    cv::cvtColor(h->flight[r].images[1], gray, cv::COLOR_BGR2GRAY);
    h->publish({h->flight[r].images[0], gray}, h->flight[r].truth, true, 0.0, {"bgr8", "mono8"});
  }
  EXPECT_EQ(h->count(), 0u);
  EXPECT_TRUE(h->warned("mono8"));
  h->clear();
  for (std::size_t r = 0; r < 10; ++r) {
    cv::Mat small;
    cv::resize(h->flight[r].images[0], small, cv::Size(320, 240));
    h->publish({small, h->flight[r].images[1]}, h->flight[r].truth);
  }
  EXPECT_EQ(h->count(), 0u);
  EXPECT_TRUE(h->warned("320x240"));
  std::size_t n = 0;
  EXPECT_LT(h->flyGood(&n), 0.003);
  EXPECT_GE(n, h->flight.size() - 3);
}

TEST(StereoTriangulation, TwoBallsGiveNoObservation) {
  h->clear();
  h->k += 30;  // a gap in the stamps: no track, so no region of interest to pick one ball
  for (const auto& images : h->two_balls) h->publish(images, Eigen::Vector3d::Zero());
  EXPECT_EQ(h->count(), 0u);
  EXPECT_TRUE(h->warned("more than one ball"));
}

TEST(StereoTriangulation, OutOfSyncAndAStoppedCameraAreNamed) {
  h->clear();
  for (std::size_t r = 0; r < 30; ++r)
    h->publish(h->flight[r].images, h->flight[r].truth, true, 0.003);
  EXPECT_EQ(h->count(), 0u);
  EXPECT_TRUE(h->warned("out of sync"));
  h->clear();
  // Only the left camera keeps publishing.
  for (std::size_t r = 0; r < 30; ++r) {
    h->image_pub[0].publish(cv_bridge::CvImage(std_msgs::Header(), "bgr8",
                                               h->flight[r % h->flight.size()].images[0])
                                .toImageMsg());
    ros::WallDuration(0.02).sleep();
  }
  EXPECT_EQ(h->count(), 0u);
  EXPECT_TRUE(h->warned("stereo_right has sent no image"));
  std::size_t n = 0;
  EXPECT_LT(h->flyGood(&n), 0.003);
  EXPECT_GE(n, h->flight.size() - 3);
}

TEST(StereoTriangulation, SyncPolicyDecidesAboutStampsOneMillisecondApart) {
  h->k += 30;
  h->clear();
  for (const auto& f : h->flight) h->publish(f.images, f.truth, true, 0.001);
  const std::size_t n = h->count();
  if (h->approximate) {
    EXPECT_GE(n, h->flight.size() - 3) << "1 ms apart is within ~max_interval (2 ms)";
  } else {
    EXPECT_EQ(n, 0u) << "exact sync must not pair different stamps";
  }
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "stereo_check");
  ros::NodeHandle nh, pnh("~");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  Harness harness;
  h = &harness;
  if (!pnh.getParam("cameras_file", harness.cameras_file)) {
    ADD_FAILURE() << "~cameras_file not set";
    return 1;
  }
  pnh.param("approximate", harness.approximate, false);
  harness.renderer =
      std::make_unique<sim::SceneRenderer>(vision::loadRig(harness.cameras_file).cameras);
  const physics::Propagator prop(physics::preset("topspin"));
  physics::BallState s0;
  s0.p = Eigen::Vector3d(1.2, 0.3, 0.3);
  s0.v = Eigen::Vector3d(-6.0, -0.3, 1.2);
  std::mt19937_64 rng(5);
  harness.flight = sim::renderFlight(*harness.renderer, prop, s0, 0.25, 150.0, rng);
  for (int r = 0; r < 10; ++r)
    harness.two_balls.push_back(harness.renderer->render(
        {{Eigen::Vector3d(0.6, 0.3, 0.3)}, {Eigen::Vector3d(-0.5, -0.3, 0.35)}}, rng));
  harness.it = std::make_unique<image_transport::ImageTransport>(nh);
  for (int i = 0; i < 2; ++i) {
    const std::string name = harness.renderer->cameras()[i].name();
    harness.image_pub[i] = harness.it->advertise(name + "/image_raw", 20);
    harness.info_pub[i] = nh.advertise<sensor_msgs::CameraInfo>(name + "/camera_info", 20);
  }
  harness.obs_sub = nh.subscribe("observation", 200, &Harness::onObs, &harness);
  harness.log_sub = nh.subscribe("/rosout", 500, &Harness::onLog, &harness);
  harness.diag_sub = nh.subscribe("/diagnostics", 50, &Harness::onDiag, &harness);
  for (int tries = 0; tries < 200 && (harness.image_pub[0].getNumSubscribers() == 0 ||
                                      harness.image_pub[1].getNumSubscribers() == 0 ||
                                      harness.obs_sub.getNumPublishers() == 0);
       ++tries)
    ros::WallDuration(0.05).sleep();
  harness.base = ros::Time::now().toSec();
  const int rc = RUN_ALL_TESTS();
  spinner.stop();
  return rc;
}
